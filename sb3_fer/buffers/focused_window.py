"""The half-normal sampling window of Focused Experience Replay (paper Section IV, eq. 14-17).

Invariants
----------
- Ages are counted back from the newest row: age 0 is the newest valid row, age ``n - 1`` the oldest.
- A draw is ``k = floor(|Z| * sigma)`` with ``Z ~ N(0, 1)``, truncated (renormalised, never clipped)
  to ``0 <= k < n``. It is drawn by inverting the CDF of the truncated half-normal, so one draw costs
  O(1) for every ``sigma`` (no rejection loop, no O(n) probability vector).
- ``sigma = beta1 * n + beta2`` (Section IV-B) with ``beta2 = beta1 * n * (ratio - 1)`` and
  ``ratio = clip(D_mid / D_KL, *ratio_bounds)`` (eq. 17, docs/algorithm.md section 4). Before any KL is reported,
  or with ``d_kl_mid=None``, ``beta2 = 0``. ``sigma`` is therefore always finite and positive.
"""

from __future__ import annotations

import math
from typing import cast

import numpy as np
from scipy.special import erfinv

from sb3_fer.validation import check_int, check_number

_SQRT2 = math.sqrt(2.0)

# The window's defaults, defined here once: FocusedWindow and both FER buffers' signatures read them.
DEFAULT_BETA1 = 1.0 / 3.0  # the paper's general sizing
DEFAULT_D_KL_MID: float | str | None = None  # eq. 17 off, the package's default since 0.2.0 (the paper's: 1.0)
DEFAULT_RATIO_BOUNDS = (1.0 / 3.0, 3.0)
DEFAULT_KL_SMOOTHING = 0.05
DEFAULT_KL_WINDOW = 1000


def truncated_half_normal_ages(n: int, sigma: float, size: int, rng: np.random.Generator | None = None) -> np.ndarray:
    """Draw ages ``floor(|Z| * sigma)`` conditioned on ``< n``.

    Parameters
    ----------
    n : int
        Number of valid rows (``>= 1``).
    sigma : float
        Standard deviation of the half-normal window, in rows (``> 0``).
    size : int
        Number of draws.
    rng : np.random.Generator, optional
        Source of randomness; defaults to numpy's global state, which SB3's ``set_random_seed`` seeds.

    Returns
    -------
    np.ndarray
        Shape ``(size,)``, dtype int64, values in ``[0, n)``.
    """
    scale = sigma * _SQRT2
    # P(|Z| sigma < n) = erf(n / (sigma sqrt 2)): draw uniformly below it, then invert the CDF.
    mass = math.erf(n / scale)
    draws = (np.random if rng is None else rng).uniform(0.0, mass, size)
    draws = erfinv(draws, out=draws)
    draws *= scale
    ages = draws.astype(np.int64)
    # Only float rounding can reach n (when mass rounds to 1.0); no probability mass is moved.
    return np.minimum(ages, n - 1, out=ages)


class FocusedWindow:
    """Standard deviation of the FER window, with the optional KL-driven local adjustment.

    With ``d_kl_mid="auto"`` the median of the recent KLs is taken once per report, not per ``sigma``
    read (every ``sample()`` and the logged scalars read it).

    Parameters
    ----------
    beta1 : float
        General sizing factor (``> 0``; the paper uses 1/3).
    d_kl_mid : float or "auto" or None
        ``D_KL,mid`` of eq. 17. A float fixes it; ``"auto"`` uses the running median of the last
        ``kl_window`` reported batch KLs; ``None`` (the default) disables the local adjustment (``beta2 = 0``).
    ratio_bounds : tuple of float
        ``(ratio_min, ratio_max)`` clipping ``D_mid / D_KL`` so that sigma stays finite and positive.
    kl_smoothing : float
        EMA coefficient in ``(0, 1]`` applied to reported batch KLs before use.
    kl_window : int
        Number of recent batch KLs the ``"auto"`` median is taken over.
    """

    # A class attribute, so that a window pickled before the cache existed loads with it (empty).
    _median_kl: float | None = None

    def __init__(
        self,
        beta1: float = DEFAULT_BETA1,
        d_kl_mid: float | str | None = DEFAULT_D_KL_MID,
        ratio_bounds: tuple[float, float] = DEFAULT_RATIO_BOUNDS,
        kl_smoothing: float = DEFAULT_KL_SMOOTHING,
        kl_window: int = DEFAULT_KL_WINDOW,
    ) -> None:
        self.beta1 = check_number("beta1", beta1, 0.0, low_inclusive=False)
        if d_kl_mid is not None and d_kl_mid != "auto":
            d_kl_mid = check_number("d_kl_mid", d_kl_mid, 0.0, low_inclusive=False)
        self.d_kl_mid = d_kl_mid
        try:
            low, high = (float(bound) for bound in ratio_bounds)
        except (TypeError, ValueError):
            raise ValueError(f"ratio_bounds must be a pair (ratio_min, ratio_max), got {ratio_bounds!r}") from None
        if not (0.0 < low <= 1.0 <= high < math.inf):
            raise ValueError(f"ratio_bounds must satisfy 0 < ratio_min <= 1 <= ratio_max < inf, got {ratio_bounds!r}")
        self.ratio_bounds = (low, high)
        self.kl_smoothing = check_number("kl_smoothing", kl_smoothing, 0.0, 1.0, low_inclusive=False)
        self.kl_window = check_int("kl_window", kl_window, 1)
        self.kl: float | None = None  # smoothed batch KL, None until the first report
        self._recent_kls = np.empty(self.kl_window, dtype=np.float64)
        self._n_reports = 0

    @property
    def adjusts_locally(self) -> bool:
        """Whether eq. 17 is active (a ``D_mid`` is set and a KL has been reported)."""
        return self.d_kl_mid is not None and self.kl is not None

    @property
    def kl_mid(self) -> float | None:
        """The ``D_KL,mid`` in use: the fixed value, the running median, or None."""
        if self.d_kl_mid is None or self._n_reports == 0:
            return None
        if self.d_kl_mid == "auto":
            if self._median_kl is None:  # emptied by each report
                self._median_kl = float(np.median(self._recent_kls[: min(self._n_reports, self.kl_window)]))
            return self._median_kl
        return cast(float, self.d_kl_mid)  # neither None nor "auto": __init__ made it a float

    def report_kl(self, batch_kl: float) -> None:
        """Record the mean ``KL(pi_current || pi_old)`` of one sampled batch."""
        batch_kl = check_number("batch_kl", batch_kl, 0.0)
        self._recent_kls[self._n_reports % self.kl_window] = batch_kl
        self._n_reports += 1
        self._median_kl = None
        self.kl = batch_kl if self.kl is None else self.kl + self.kl_smoothing * (batch_kl - self.kl)

    def ratio(self) -> float:
        """``clip(D_mid / D_KL, ratio_min, ratio_max)``; 1 while the local adjustment is off."""
        if not self.adjusts_locally:
            return 1.0
        low, high = self.ratio_bounds
        kl_mid = self.kl_mid
        assert kl_mid is not None and self.kl is not None
        if self.kl <= 0.0:
            return high
        return min(max(kl_mid / self.kl, low), high)

    def sigma(self, n_rows: int) -> float:
        """``beta1 * N + beta2`` in rows, for ``N = n_rows`` valid rows."""
        return self.beta1 * n_rows * self.ratio()

    def beta2(self, n_rows: int) -> float:
        """The local offset of eq. 17, ``beta1 * N * (ratio - 1)``."""
        return self.beta1 * n_rows * (self.ratio() - 1.0)
