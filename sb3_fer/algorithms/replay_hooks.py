"""The hooks through which every sb3_fer algorithm's ``train()`` talks to its replay buffer.

Each algorithm's ``train()`` (``sac.py``, ``td3.py``) is SB3's own update loop written out as named
steps; what differs from SB3 goes through the four hooks of :class:`ReplayHooks`, so that with a
buffer that offers nothing extra the loop does exactly what SB3's does (bit for bit; tested):

- ``_start_updates``: anneal PER's ``beta`` (docs/algorithm.md section 7) before a round of gradient steps.
- ``_critic_loss(current_q_values, target_q_values, data)``: SB3's ``sum_i mse(Q_i, y)``, or the
  IS-weighted ``sum_i mean(w (Q_i - y)^2)`` with a prioritized buffer, which also returns the new
  priorities' TD errors ``mean_i |Q_i - y|``; with LAP, its Huber loss and ``max_i |Q_i - y|``.
- ``_after_critic_step(data, td_errors)``: feed those TD errors back (``update_priorities``).
- ``_record_replay``: the buffer's scalars (``per/beta``, ``fer/sigma``, ...) for the logger.

And at construction, ``_setup_model`` hands the algorithm's ``n_steps`` and ``gamma`` to a buffer of
the package (SB3 builds its own ``NStepReplayBuffer`` only when no ``replay_buffer_class`` is given,
and otherwise warns that ``n_steps`` is ignored, which it then is not: that one warning is filtered;
any other buffer that would train 1-step is refused, ``check_n_step_buffer``), and tells a
prioritized buffer that its priorities will be fed back.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Any

import torch as th
import torch.nn.functional as F

from sb3_fer.algorithms.prioritized import (
    anneal_beta,
    is_prioritized,
    lap_critic_loss,
    uses_importance_weights,
    weighted_critic_loss,
)
from sb3_fer.algorithms.window_logging import record_window
from sb3_fer.buffers.gather import FlatGather, check_n_step_buffer
from sb3_fer.validation import check_int

# SB3's warning (the start of its message, and the module that issues it) that _setup_model silences.
_N_STEPS_IGNORED = r"`n_steps=\d+` is ignored because a custom `replay_buffer_class`"
_SB3_OFF_POLICY = r"stable_baselines3\.common\.off_policy_algorithm"


class ReplayHooks:
    """Mixin for SB3 off-policy algorithms; put it before the SB3 class in the bases."""

    replay_buffer: Any
    replay_buffer_class: Any
    replay_buffer_kwargs: dict[str, Any]
    observation_space: Any
    logger: Any
    n_steps: int
    gamma: float
    _current_progress_remaining: float

    def _setup_model(self) -> None:
        n_steps = check_int("n_steps", getattr(self, "n_steps", 1), 1)
        # SB3 would warn and train 1-step (or fail on an assertion, for Dict observations): refuse instead.
        check_n_step_buffer(n_steps, self.replay_buffer_class, self.replay_buffer_kwargs, self.observation_space)
        takes_n_steps = self.replay_buffer_class is not None and issubclass(self.replay_buffer_class, FlatGather)
        if n_steps > 1 and takes_n_steps:
            given = {
                key: self.replay_buffer_kwargs[key] for key in ("n_steps", "gamma") if key in self.replay_buffer_kwargs
            }
            wanted = {"n_steps": n_steps, "gamma": self.gamma}
            if any(given[key] != wanted[key] for key in given):
                raise ValueError(
                    f"replay_buffer_kwargs {given} contradict the algorithm's n_steps={n_steps}, gamma={self.gamma}"
                )
            self.replay_buffer_kwargs = {**self.replay_buffer_kwargs, **wanted}
            with warnings.catch_warnings():
                # SB3 after 2.7.0 warns that n_steps is ignored with a custom replay_buffer_class and asks
                # for the replay_buffer_kwargs given above: it is not ignored, so that one warning goes.
                warnings.filterwarnings("ignore", _N_STEPS_IGNORED, UserWarning, _SB3_OFF_POLICY)
                super()._setup_model()  # type: ignore[misc]
        else:
            super()._setup_model()  # type: ignore[misc]
        if self._prioritized:
            self.replay_buffer.priorities_fed_back = True

    @property
    def _prioritized(self) -> bool:
        return is_prioritized(self.replay_buffer)

    def _start_updates(self) -> None:
        if self._prioritized and uses_importance_weights(self.replay_buffer):
            anneal_beta(self.replay_buffer, self._current_progress_remaining)

    def _critic_loss(
        self,
        current_q_values: Sequence[th.Tensor],
        target_q_values: th.Tensor,
        replay_data: Any,
        loss: str = "mse",
    ) -> tuple[th.Tensor, th.Tensor | None]:
        """TD loss summed over critics, and the TD errors to feed back (None without priorities).

        Parameters
        ----------
        current_q_values : sequence of th.Tensor
            One ``(batch, 1)`` tensor per critic.
        target_q_values : th.Tensor
            Shape ``(batch, 1)``, no gradient.
        replay_data : NamedTuple
            The sampled batch (``weights`` with a prioritized buffer).
        loss : {"mse", "huber"}
            SB3's ``mse_loss`` (SAC, TD3, DDPG) or ``smooth_l1_loss`` (DQN).
        """
        if self._prioritized and not uses_importance_weights(self.replay_buffer):
            return lap_critic_loss(current_q_values, target_q_values, self.replay_buffer.min_priority)
        if self._prioritized:
            return weighted_critic_loss(current_q_values, target_q_values, replay_data.weights, loss)
        loss_fn = F.smooth_l1_loss if loss == "huber" else F.mse_loss
        total = sum(loss_fn(current_q, target_q_values) for current_q in current_q_values)
        assert isinstance(total, th.Tensor)
        return total, None

    def _after_critic_step(self, replay_data: Any, td_errors: th.Tensor | None) -> None:
        if td_errors is not None:
            self.replay_buffer.update_priorities(replay_data.ids, td_errors)

    def _record_replay(self) -> None:
        if self._prioritized and uses_importance_weights(self.replay_buffer):
            self.logger.record("per/beta", self.replay_buffer.beta)
        record_window(self.logger, self.replay_buffer)
