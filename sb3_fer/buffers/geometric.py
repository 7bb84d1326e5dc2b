"""Truncated geometric replay (Korniak et al., arXiv 2605.10236, 2026): recency-weighted rows, O(batch).

Invariants
----------
- Over the ``n`` valid rows ranked by recency ``i = 0`` (oldest) ... ``n - 1`` (newest),
  ``P(i) = 2 ** (k i) / sum_j 2 ** (k j)`` with ``k = alpha / buffer_size`` (SB3's ``buffer_size``:
  rows, ``buffer_size // n_envs`` of the constructor's argument): in ages ``a = n - 1 - i``
  (0 = newest), ``P(a)`` is proportional to ``2 ** (-k a)``, a geometric law truncated to ``a < n``.
- The scale is the capacity, not the fill (as the authors' code): the newest row is
  ``2 ** (k (n - 1)) = 2 ** (alpha (n - 1) / buffer_size)`` times as likely as the oldest, which is
  ``2 ** alpha`` up to one row's ``2 ** k`` once the buffer is full.
- A draw is ``floor(X)`` with ``X`` exponential of rate ``k ln 2`` truncated to ``[0, n)``, drawn by
  inverting its CDF: the floor of that continuous law is exactly the discrete one above, so one draw
  costs O(1) (no tree, no rejection, no O(n) probability vector).
- The env column is drawn uniformly and the batch gathered by ``sb3_fer.buffers.gather``, as SB3 does.

The authors' code has an off-by-one (the newest row is never drawn and the oldest gets the next row's
weight too); this module implements the law as written above (docs/algorithm.md, section 8).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from sb3_fer.buffers.sampling import DrawReplayBuffer
from sb3_fer.validation import check_buffer_arguments, check_number

_LN2 = math.log(2.0)


def truncated_geometric_ages(n: int, k: float, size: int, rng: np.random.Generator | None = None) -> np.ndarray:
    """Draw ages ``a`` in ``[0, n)`` with ``P(a)`` proportional to ``2 ** (-k a)``.

    Parameters
    ----------
    n : int
        Number of valid rows (``>= 1``).
    k : float
        Decay per row of age, in doublings (``> 0``): ``alpha / buffer_size``.
    size : int
        Number of draws.
    rng : np.random.Generator, optional
        Source of randomness; defaults to numpy's global state, which SB3's ``set_random_seed`` seeds.

    Returns
    -------
    np.ndarray
        Shape ``(size,)``, dtype int64.
    """
    rate = k * _LN2
    mass = -math.expm1(-rate * n)  # P(X < n) of the untruncated exponential
    draws = (np.random if rng is None else rng).uniform(0.0, mass, size)
    ages = (-np.log1p(-draws) / rate).astype(np.int64)
    # Only float rounding can reach n (when mass rounds to 1.0); no probability mass is moved.
    return np.minimum(ages, n - 1, out=ages)


class TruncatedGeometricReplayBuffer(DrawReplayBuffer):
    """Replay buffer sampling rows with probability proportional to ``2 ** (alpha * i / buffer_size)``.

    ``i`` is a row's recency rank (0 = oldest valid row). Drop-in for SB3's ``ReplayBuffer``:
    ``SAC("MlpPolicy", env, replay_buffer_class=TruncatedGeometricReplayBuffer)``. No priorities, no
    importance weights: every algorithm gets the whole method.

    Parameters
    ----------
    buffer_size, observation_space, action_space, device, n_envs, optimize_memory_usage,
    handle_timeout_termination
        As in ``stable_baselines3.common.buffers.ReplayBuffer``.
    alpha : float
        Doublings of the odds from the oldest to the newest row of a full buffer (default 4, the
        paper's; the authors' configs also use 10).
    n_steps, gamma
        n-step returns (``sb3_fer.buffers.gather.FlatGather``); default 1-step.
    """

    def __init__(self, *args: Any, alpha: float = 4.0, **kwargs: Any) -> None:
        check_buffer_arguments("TruncatedGeometricReplayBuffer", args, kwargs)
        self.alpha = check_number("alpha", alpha, 0.0, low_inclusive=False)
        super().__init__(*args, **kwargs)

    @property
    def k(self) -> float:
        """Doublings per row of age, ``alpha / buffer_size``."""
        return self.alpha / self.buffer_size

    def _draw_ages(self, batch_size: int, n_rows: int, rng: np.random.Generator | None) -> np.ndarray:
        """Ages by the truncated geometric law."""
        return truncated_geometric_ages(n_rows, self.k, batch_size, rng)
