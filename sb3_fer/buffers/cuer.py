"""CUER, corrected uniform experience replay (Yenicesu et al., arXiv 2406.09030, 2024): decay per draw.

Invariants (beyond ``SumTreeReplayBuffer``'s: leaf layout, empty leaves, row versions)
--------------------------------------------------------------------------------------
- A new transition enters at priority 1, the highest any transition holds.
- Each time a transition is drawn its priority is multiplied by ``(psi - 1) / psi``, at ``sample()``:
  a transition drawn ``k`` times has priority ``((psi - 1) / psi) ** k`` (floored at the smallest
  positive float, so that it stays drawable). Drawn twice in one batch, it decays twice.
- Draws are proportional to the priorities, stratified over the mass, as PER's; no IS weights, no TD
  errors: the buffer updates itself, so stock SB3 algorithms get the whole method.
- ``psi`` defaults to the batch size of each ``sample()`` call: the number of draws a transition gets
  over its stay in a full buffer at one gradient step per env step with one env. After that many draws
  its priority is ``(1 - 1/psi) ** psi``, about ``1/e`` of a new one's.

The paper's rule, as its secondary descriptions give it (the text itself was not available): a new
transition's priority is ``batch_size / Psi`` and each draw multiplies it by ``(Psi - 1) / Psi``. Read
with ``Psi`` the sum of priorities or the number of stored transitions, new transitions would enter
*below* old ones and the old would be drawn more than under uniform replay, the opposite of the
method's aim; with ``Psi`` a constant, both rules hold and the initial ``batch_size / Psi`` cancels in
``P(i) = p_i / sum_j p_j``. docs/algorithm.md section 10 has this choice and its measurement.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import VecNormalize

from sb3_fer.buffers.sum_tree_replay import TINY_PRIORITY, PrioritizedReplayBufferSamples, SumTreeReplayBuffer
from sb3_fer.validation import check_buffer_arguments, check_number


def cuer_decay(batch_size: int, psi: float | None) -> float:
    """The factor ``(psi - 1) / psi`` a draw multiplies a priority by; ``psi`` None is ``batch_size``.

    ``psi`` itself is checked (``> 1``) where it is set; only the default can reach 0.
    """
    size = float(batch_size) if psi is None else psi
    if size <= 1.0:
        raise ValueError(
            f"CUERReplayBuffer with psi=None decays by (batch_size - 1) / batch_size, which is 0 for "
            f"batch_size={batch_size}: pass psi > 1"
        )
    return (size - 1.0) / size


class CUERReplayBuffer(SumTreeReplayBuffer):
    """Replay buffer whose transitions lose priority each time they are drawn, so that draws even out.

    Drop-in for any SB3 off-policy algorithm (stock or sb3_fer): the decay happens in ``sample()`` and
    needs nothing fed back. The batch is a ``PrioritizedReplayBufferSamples`` with ``weights`` all ones.

    Parameters
    ----------
    buffer_size, observation_space, action_space, device, n_envs, optimize_memory_usage,
    handle_timeout_termination
        As in ``stable_baselines3.common.buffers.ReplayBuffer``.
    psi : float, optional
        ``> 1``: each draw multiplies a transition's priority by ``(psi - 1) / psi``. Default: the batch
        size of each ``sample()`` call, the draws per transition at one gradient step per env step and
        one env; otherwise pass ``batch_size * gradient_steps / (train_freq * n_envs)``.
    n_steps, gamma
        n-step returns (``sb3_fer.buffers.gather.FlatGather``); default 1-step.
    """

    def __init__(self, *args: Any, psi: float | None = None, **kwargs: Any) -> None:
        check_buffer_arguments("CUERReplayBuffer", args, kwargs)
        self.psi = psi
        self._batch_size: int | None = None
        super().__init__(*args, **kwargs)

    @property
    def psi(self) -> float | None:
        """Draws over which a priority falls to ``(1 - 1/psi) ** psi``: the value given, else the batch size
        of the latest ``sample()`` (None before the first)."""
        if self._psi is not None:
            return self._psi
        # getattr: buffers pickled before the batch size was kept (checkpoints, saved replay buffers) lack it.
        batch_size = getattr(self, "_batch_size", None)
        return None if batch_size is None else float(batch_size)

    @psi.setter
    def psi(self, value: float | None) -> None:
        """``None``: the batch size of each ``sample()`` call."""
        self._psi = None if value is None else check_number("psi", value, 1.0, low_inclusive=False)

    def _decay(self, batch_size: int) -> float:
        """``cuer_decay`` for a batch of ``batch_size``, which becomes ``psi``'s value when none was given."""
        factor = cuer_decay(batch_size, self._psi)
        self._batch_size = batch_size
        return factor

    def decay_drawn(self, leaves: np.ndarray, batch_size: int) -> None:
        """Multiply the priority of each drawn leaf by ``(psi - 1) / psi``, once per occurrence.

        Parameters
        ----------
        leaves : np.ndarray
            Shape ``(batch_size,)``: the leaves one batch drew (a leaf may repeat).
        batch_size : int
            The batch's size, which is ``psi`` when ``psi`` is None.
        """
        self.tree.scale(leaves, self._decay(batch_size), floor=TINY_PRIORITY)

    def sample(  # type: ignore[override]
        self, batch_size: int, env: VecNormalize | None = None
    ) -> PrioritizedReplayBufferSamples:
        """Draw ``batch_size`` transitions proportionally to their priorities, then decay the drawn ones.

        Parameters
        ----------
        batch_size : int
            Number of transitions; also ``psi`` when ``psi`` is None.
        env : VecNormalize, optional
            Normalises observations and rewards at sample time, as in SB3.

        Returns
        -------
        PrioritizedReplayBufferSamples
            The batch, drawn with the priorities held before this call; ``weights`` all ones.
        """
        return super().sample(batch_size, env)

    def _draw(self, batch_size: int, n_rows: int, rng: np.random.Generator | None) -> np.ndarray:
        """The tree's draw, then the decay of each drawn leaf (once per occurrence)."""
        factor = self._decay(batch_size)  # refuse a batch it cannot decay before drawing it
        leaves = super()._draw(batch_size, n_rows, rng)
        self.tree._scale(leaves, factor, TINY_PRIORITY)  # decay_drawn without its checks: the tree drew them
        return leaves
