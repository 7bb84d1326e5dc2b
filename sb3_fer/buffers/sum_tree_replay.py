"""An SB3 replay buffer whose transitions are drawn from a sum tree: the storage PER, LAP and CUER share.

Invariants
----------
- One sum-tree leaf per stored transition: leaf ``row * n_envs + env``, i.e. the C-order flattening
  of SB3's ``(buffer_size, n_envs)`` storage, so a batch is gathered with one ``take`` per array.
- A leaf is non-empty (priority ``> 0``) exactly when its transition can be sampled: rows not yet
  written and, with ``optimize_memory_usage``, the row at ``pos`` of a full buffer have priority 0.
- A new transition gets ``max_priority`` (1.0 to begin with; the subclass's rule may raise it).
- Every write or invalidation of a row increments its *version*. The ``ids`` handed out with a
  batch are ``version * (buffer_size * n_envs) + leaf``, so a later update can tell a transition from
  the one that has since replaced it in the same slot.

What a priority means, and how it changes after a draw, is the subclass's: ``PERReplayBuffer`` (TD
errors fed back), ``LAPReplayBuffer`` (floored TD errors), ``CUERReplayBuffer`` (decay per draw).
"""

from __future__ import annotations

import warnings
from typing import Any, NamedTuple

import numpy as np
import torch as th

from sb3_fer.buffers.gather import to_tensor
from sb3_fer.buffers.sampling import DrawReplayBuffer, Fields
from sb3_fer.buffers.sum_tree import SumTree
from sb3_fer.validation import check_number

TINY_PRIORITY = np.finfo(np.float64).tiny
"""Smallest priority stored: keeps a valid transition's leaf non-empty even if its priority underflows,
since an empty leaf means "cannot be sampled"."""


class PrioritizedReplayBufferSamples(NamedTuple):
    """SB3's ``ReplayBufferSamples`` plus the importance-sampling weights and the ids to update.

    ``weights`` has shape ``(batch, 1)`` (float32, on the buffer's device; all ones for buffers without
    IS weights). ``ids`` has shape ``(batch,)`` (numpy int64): opaque transition ids to hand back to
    ``update_priorities``; the leaf (``row * n_envs + env``) is ``ids % (buffer_size * n_envs)``, and
    equals ``ids`` until a slot is first overwritten. ``indices`` is its name of 0.2 (deprecated).
    """

    observations: th.Tensor
    actions: th.Tensor
    next_observations: th.Tensor
    dones: th.Tensor
    rewards: th.Tensor
    discounts: th.Tensor | None
    weights: th.Tensor
    ids: np.ndarray

    @property
    def indices(self) -> np.ndarray:
        """Deprecated name of :attr:`ids` (0.2): they are ids, not row indices."""
        warnings.warn(
            "PrioritizedReplayBufferSamples.indices is now .ids (ids version * capacity + leaf, not row "
            "indices); .indices will be removed in 0.4",
            DeprecationWarning,
            stacklevel=2,
        )
        return self.ids


class SumTreeReplayBuffer(DrawReplayBuffer):
    """SB3 replay buffer that keeps one priority per transition in a ``SumTree`` and draws by it.

    ``sample()`` (``sb3_fer.buffers.sampling``) draws leaves proportionally to their priority; a
    subclass sets what a priority is, what a draw does to it (CUER) and the batch's weights (PER).

    Parameters
    ----------
    buffer_size, observation_space, action_space, device, n_envs, optimize_memory_usage,
    handle_timeout_termination
        As in ``stable_baselines3.common.buffers.ReplayBuffer``.
    n_steps, gamma
        n-step returns (``sb3_fer.buffers.gather.FlatGather``); default 1-step.

    Attributes
    ----------
    tree : SumTree
        ``buffer_size * n_envs`` leaves, laid out as the invariants say.
    max_priority : float
        The priority of new transitions.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.max_priority = 1.0
        self.tree = SumTree(self.buffer_size * self.n_envs)
        # -1: never written; the first write makes it 0, so ids equal leaves until a slot is reused.
        self._row_version = np.full(self.buffer_size, -1, dtype=np.int64)
        self._env_offsets = np.arange(self.n_envs, dtype=np.int64)

    def _row_leaves(self, row: int) -> np.ndarray:
        return row * self.n_envs + self._env_offsets

    def add(
        self,
        obs: np.ndarray,
        next_obs: np.ndarray,
        action: np.ndarray,
        reward: np.ndarray,
        done: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        row = self.pos
        super().add(obs, next_obs, action, reward, done, infos)
        self._row_version[row] += 1
        leaves = self._row_leaves(row)
        priorities = np.full(self.n_envs, self.max_priority)
        if self.optimize_memory_usage and self.full:
            # SB3 just wrote next_obs over the observation of row `pos`, which is now invalid; with a
            # one-row buffer that is `row` itself, and the later write (priority 0) wins.
            invalid = self.pos
            self._row_version[invalid] += 1
            leaves = np.concatenate([leaves, self._row_leaves(invalid)])
            priorities = np.concatenate([priorities, np.zeros(self.n_envs)])
        self.tree._write(leaves, priorities)

    def reset(self) -> None:
        """Empty the buffer; ids handed out before are stale from now on."""
        super().reset()
        self.tree.clear()
        self._row_version += 1
        self.max_priority = 1.0

    def reset_priorities(self, priority: float | None = None) -> None:
        """Give every valid transition the same priority; ids handed out before become stale.

        For storage written without ``add()`` (e.g. a dataset copied into the arrays, then ``pos`` and
        ``full`` set by hand): it rebuilds the trees from ``pos`` and ``full``.

        Parameters
        ----------
        priority : float, optional
            The priority (``> 0``); defaults to ``max_priority``.
        """
        if priority is not None:
            priority = check_number("priority", priority, 0.0, low_inclusive=False)
        priority = self.max_priority if priority is None else priority
        self.max_priority = max(self.max_priority, priority)
        row_priority = np.zeros(self.buffer_size)
        if self.full:
            row_priority[:] = priority
            if self.optimize_memory_usage:
                row_priority[self.pos] = 0.0
        else:
            row_priority[: self.pos] = priority
        self._row_version += 1
        self.tree.build(np.repeat(row_priority, self.n_envs))

    # The priorities of the leaves the latest _draw returned, as the tree held them then: sample()'s _batch
    # reads them (PER's weights) instead of looking the leaves up again. A class default, for old pickles.
    _drawn_priorities: np.ndarray | None = None

    def _draw(self, batch_size: int, n_rows: int, rng: np.random.Generator | None) -> np.ndarray:
        """``batch_size`` leaves (flat indices) drawn with probability ``p_i / sum_j p_j``, stratified."""
        try:
            leaves, self._drawn_priorities = self.tree.stratified_sample(
                batch_size, None if rng is None else rng.random(batch_size)
            )
        except ValueError as error:
            if self.tree.total > 0.0:
                raise
            raise ValueError(
                f"{type(self).__name__} holds transitions but no priorities: call reset_priorities() after "
                "writing the storage arrays without add()"
            ) from error
        return leaves

    def ids_of(self, leaves: np.ndarray) -> np.ndarray:
        """The ids ``version * capacity + leaf`` of drawn leaves, as a batch's ``ids`` holds them: what
        ``update_priorities`` takes (a custom loop that draws leaves itself, the diagnostics)."""
        return self._row_version[leaves // self.n_envs] * self.tree.capacity + leaves

    def _batch(self, indices: np.ndarray, fields: Fields) -> PrioritizedReplayBufferSamples:
        """The batch with ``weights`` all ones and the drawn leaves' ids (PER overrides the weights)."""
        return self._prioritized(fields, np.ones((indices.shape[0], 1), dtype=np.float32), self.ids_of(indices))

    def _prioritized(self, fields: Fields, weights: np.ndarray, ids: np.ndarray) -> PrioritizedReplayBufferSamples:
        return PrioritizedReplayBufferSamples(*fields, weights=to_tensor(self, weights), ids=ids)
