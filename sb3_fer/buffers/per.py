"""Proportional prioritized experience replay (Schaul et al. 2016), the PER baseline (docs/algorithm.md section 7).

Invariants (beyond ``SumTreeReplayBuffer``'s: leaf layout, empty leaves, row versions)
--------------------------------------------------------------------------------------
- Priorities are ``(|delta| + eps) ** alpha``; a new transition gets ``max_priority``, the largest
  priority given so far (1.0 to begin with).
- ``update_priorities`` checks each id's row version and skips the update of a transition
  overwritten (or invalidated) since it was sampled, so a late update never clobbers the newer
  transition in the same slot.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import numba
import numpy as np
import torch as th
from stable_baselines3.common.vec_env import VecNormalize

from sb3_fer.buffers.sampling import Fields, caller_stacklevel
from sb3_fer.buffers.sum_tree_replay import TINY_PRIORITY, PrioritizedReplayBufferSamples, SumTreeReplayBuffer
from sb3_fer.validation import check_buffer_arguments, check_number

__all__ = ["PERReplayBuffer", "PrioritizedReplayBufferSamples"]


class PERReplayBuffer(SumTreeReplayBuffer):
    """SB3 replay buffer with proportional prioritized sampling and importance-sampling weights.

    Use it with ``sb3_fer.SAC``, ``TD3``, ``DDPG`` or ``DQN``, which weight the critic loss by
    ``weights``, call ``update_priorities`` and anneal ``beta`` to 1. Stock SB3 algorithms accept it
    but do neither; the buffer warns at its first ``sample()``, at the line that sampled it, naming
    the sb3_fer algorithms, unless ``priorities_fed_back`` was set (the sb3_fer algorithms set it; so
    may a custom loop).

    Parameters
    ----------
    buffer_size, observation_space, action_space, device, n_envs, optimize_memory_usage,
    handle_timeout_termination
        As in ``stable_baselines3.common.buffers.ReplayBuffer``.
    alpha : float
        Priority exponent, ``>= 0`` (0 is uniform sampling). Default 0.6.
    beta0 : float
        Initial importance-sampling exponent, in ``[0, 1]``. Default 0.4.
    eps : float
        Added to ``|delta|`` so no transition gets priority 0, ``> 0``. Default 1e-6.
    n_steps, gamma
        n-step returns (``sb3_fer.buffers.gather.FlatGather``); the priorities are then the n-step TD
        errors the algorithm feeds back. Default 1-step.

    Attributes
    ----------
    beta : float
        Current importance-sampling exponent (starts at ``beta0``); algorithms anneal it to 1.
    max_priority : float
        Largest priority given so far; the priority of new transitions.
    priorities_fed_back : bool
        Whether whoever samples the buffer will call ``update_priorities``; set by the sb3_fer
        algorithms (and by the first ``update_priorities``). False makes the first ``sample()`` warn.
    """

    priorities_fed_back: bool = False
    uses_importance_weights = True  # the algorithms weight the loss by ``weights`` and anneal ``beta``
    td_floor = 0.0  # priorities are computed from max(|td_error|, td_floor); LAP raises it to 1

    def __init__(self, *args: Any, alpha: float = 0.6, beta0: float = 0.4, eps: float = 1e-6, **kwargs: Any) -> None:
        check_buffer_arguments("PERReplayBuffer", args, kwargs)
        self.alpha = check_number("alpha", alpha, 0.0)
        self.beta0 = check_number("beta0", beta0, 0.0, 1.0)
        self.eps = check_number("eps", eps, 0.0, low_inclusive=False)
        super().__init__(*args, **kwargs)
        self.beta = self.beta0
        self._warned = False

    @property
    def beta(self) -> float:
        """Importance-sampling exponent; values above 1 (an annealing schedule overshooting) are taken as 1."""
        return self._beta

    @beta.setter
    def beta(self, value: float) -> None:
        self._beta = min(check_number("beta", value, 0.0), 1.0)

    def sample(  # type: ignore[override]
        self, batch_size: int, env: VecNormalize | None = None
    ) -> PrioritizedReplayBufferSamples:
        """Draw ``batch_size`` transitions with probability ``p_i / sum_j p_j``, stratified over the mass.

        Parameters
        ----------
        batch_size : int
            Number of transitions.
        env : VecNormalize, optional
            Normalises observations and rewards at sample time, as in SB3.

        Returns
        -------
        PrioritizedReplayBufferSamples
            The batch; ``weights[i] = (N * P(i)) ** -beta / max_j (N * P(j)) ** -beta`` over the ``N``
            valid transitions, which is ``(p_i / p_min) ** -beta``.
        """
        return super().sample(batch_size, env)

    def _batch(self, indices: np.ndarray, fields: Fields) -> PrioritizedReplayBufferSamples:
        """The batch with the IS weights of the drawn leaves ``indices`` and their ids."""
        if not self.priorities_fed_back and not self._warned:
            self._warned = True
            weighted = " and weight the loss by the IS weights" if self.uses_importance_weights else ""
            # The warning's file and line are those of the code that samples (for a stock algorithm,
            # its train()), which is what to replace.
            warnings.warn(
                f"{type(self).__name__} is sampled, but nothing has called its update_priorities(): this is not "
                f"prioritized replay. Train with sb3_fer.SAC, TD3, DDPG or DQN, which feed the TD errors back"
                f"{weighted}; a custom loop calls update_priorities() itself (or sets priorities_fed_back = True).",
                UserWarning,
                stacklevel=caller_stacklevel(),
            )
        # With beta 0 (LAP's) every weight is 1 whatever p_min is.
        p_min = self.tree.min if self._beta > 0.0 else 1.0
        priorities = self._drawn_priorities  # those the draw of these indices was proportional to
        assert priorities is not None and priorities.shape == indices.shape  # set by _draw
        weights, ids = _weights_and_ids(
            indices,
            priorities,
            p_min,
            self._beta,
            self._row_version,
            self.tree.capacity,
            self.n_envs,
        )
        return self._prioritized(fields, weights, ids)

    def update_priorities(self, ids: np.ndarray | th.Tensor, td_errors: np.ndarray | th.Tensor) -> None:
        """Set the priorities of sampled transitions to ``(|td_error| + eps) ** alpha``.

        Parameters
        ----------
        ids : np.ndarray or th.Tensor
            Shape ``(n,)``: ``ids`` of a batch returned by ``sample``. An id may repeat; its last
            occurrence wins. Ids of transitions overwritten (or invalidated) since they were sampled
            are skipped, so a late update never clobbers the newer transition in the same slot.
        td_errors : np.ndarray or th.Tensor
            ``n`` TD errors (any shape with ``n`` elements), signed or absolute, finite.
        """
        td = td_errors.detach().cpu().numpy() if isinstance(td_errors, th.Tensor) else np.asarray(td_errors)
        ids = ids.detach().cpu().numpy() if isinstance(ids, th.Tensor) else np.asarray(ids)
        td = td.astype(np.float64, copy=False).reshape(-1)
        ids = ids.reshape(-1)
        if td.shape != ids.shape:
            raise ValueError(f"td_errors has {td.size} elements but ids has {ids.size}")
        if ids.size and ids.dtype.kind not in "iu":
            raise ValueError("ids must be the non-negative integer ids returned by sample()")
        # The finiteness and sign checks run inside the kernel's one pass; nothing is written before them.
        leaves, priorities, max_priority, n_not_finite, negative_id = _fresh_priorities(
            ids.astype(np.int64, copy=False),
            td,
            self.td_floor,
            self.eps,
            self.alpha,
            self.tree.capacity,
            self.n_envs,
            self._row_version,
        )
        if n_not_finite:
            raise ValueError(f"td_errors must be finite; got {n_not_finite} NaN or inf values")
        if negative_id:
            raise ValueError("ids must be the non-negative integer ids returned by sample()")
        self.priorities_fed_back = True
        if not math.isfinite(max_priority):
            raise ValueError(f"td_errors too large: (|td_error| + eps) ** {self.alpha} overflows")
        if leaves.size == 0:
            return
        self.max_priority = max(self.max_priority, max_priority)
        self.tree._write(leaves, priorities)


@numba.njit(cache=True, nogil=True)
def _weights_and_ids(
    leaves: np.ndarray,
    priorities: np.ndarray,
    p_min: float,
    beta: float,
    row_version: np.ndarray,
    capacity: int,
    n_envs: int,
) -> tuple[np.ndarray, np.ndarray]:
    """IS weights ``(p_i / p_min) ** -beta`` (the N and the total mass cancel in the normalisation) as a
    float32 ``(n, 1)`` column, and the ids ``version * capacity + leaf`` that ``update_priorities`` checks."""
    weights = np.empty((leaves.shape[0], 1), dtype=np.float32)
    ids = np.empty(leaves.shape[0], dtype=np.int64)
    for i in range(leaves.shape[0]):
        # x ** -0.0 is 1 for every x: skip the pow (LAP's weights, 256 of them per batch).
        weights[i, 0] = 1.0 if beta == 0.0 else (priorities[i] / p_min) ** -beta
        ids[i] = row_version[leaves[i] // n_envs] * capacity + leaves[i]
    return weights, ids


@numba.njit(cache=True, nogil=True)
def _fresh_priorities(
    ids: np.ndarray,
    td: np.ndarray,
    floor: float,
    eps: float,
    alpha: float,
    capacity: int,
    n_envs: int,
    row_version: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, float, int, bool]:
    """Leaves and priorities ``max((max(|td|, floor) + eps) ** alpha, TINY_PRIORITY)`` of the ids whose slot still holds
    the sampled transition (its row's version unchanged), in order, and the largest priority (inf on
    overflow); then the number of non-finite ``td`` and whether an id is negative (either voids the
    rest: the caller raises)."""
    n_not_finite, negative_id = 0, False
    for i in range(td.shape[0]):
        n_not_finite += not np.isfinite(td[i])
        negative_id |= ids[i] < 0
    if n_not_finite or negative_id:
        return ids[:0], td[:0], 0.0, n_not_finite, negative_id
    leaves = np.empty(ids.shape[0], dtype=np.int64)
    priorities = np.empty(ids.shape[0], dtype=np.float64)
    count, largest = 0, 0.0
    for i in range(ids.shape[0]):
        version, leaf = ids[i] // capacity, ids[i] % capacity
        if row_version[leaf // n_envs] != version:
            continue  # overwritten or invalidated since it was sampled: the update is stale
        priority = max((max(abs(td[i]), floor) + eps) ** alpha, TINY_PRIORITY)
        leaves[count], priorities[count] = leaf, priority
        largest = max(largest, priority)
        count += 1
    return leaves[:count], priorities[:count], largest, 0, False
