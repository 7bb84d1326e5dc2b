"""Per-run measures of the benchmark report: area under the curve, collapse, steps to a threshold, speed-up."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy import integrate

from sb3_fer.benchmark.statistics import bootstrap_interval


def normalized_auc(steps: np.ndarray, returns: np.ndarray) -> np.ndarray:
    """Trapezoid area under ``returns`` over ``steps`` divided by the step span: a mean return over the span.

    Parameters
    ----------
    steps : np.ndarray
        Increasing eval steps, shape ``(n_steps,)``, at least two.
    returns : np.ndarray
        Shape ``(..., n_steps)``.

    Returns
    -------
    np.ndarray
        Shape ``returns.shape[:-1]``.
    """
    steps = np.asarray(steps, dtype=float)
    if steps.size < 2 or np.any(np.diff(steps) <= 0):
        raise ValueError(f"normalized_auc needs at least two increasing steps, got {steps.tolist()}")
    return integrate.trapezoid(np.asarray(returns, dtype=float), steps, axis=-1) / (steps[-1] - steps[0])


def window_means(returns: np.ndarray, window: int) -> np.ndarray:
    """Means of every ``window`` consecutive evaluations of each run (of all of them when there are fewer).

    Parameters
    ----------
    returns : np.ndarray
        Shape ``(..., n_steps)``, evaluations in step order.
    window : int
        Evaluations per mean, at least 1.

    Returns
    -------
    np.ndarray
        Shape ``(..., n_steps - window + 1)``; the last entry is the run's final return.
    """
    returns = np.asarray(returns, dtype=float)
    if window < 1:
        raise ValueError(f"window must be >= 1, got {window}")
    return sliding_window_view(returns, min(window, returns.shape[-1]), axis=-1).mean(axis=-1)


NO_GAIN_TOLERANCE = 0.01
"""A run whose peak is at most this share of its return range above its first evaluation gained nothing."""


def collapse_flags(returns: np.ndarray, window: int = 3, fraction: float = 0.8) -> tuple[np.ndarray, np.ndarray]:
    """Which runs collapsed (final ``< peak - (1 - fraction) * (peak - first)``) and which gained nothing.

    ``final`` is the mean of a run's last ``window`` evaluations and ``peak`` its best mean of ``window``
    consecutive ones: both are smoothed alike, so a run that is still rising, whose last window is its best,
    is never flagged, while one that peaked and fell back still is.

    Parameters
    ----------
    returns : np.ndarray
        Per-run evaluations on the common step grid, shape ``(n_runs, n_steps)``; the first is before training.
    window : int
        Evaluations averaged into the final return and into every candidate for the peak.
    fraction : float
        Share of its gain (``peak - first``) a run must keep.

    Returns
    -------
    collapsed, no_gain : np.ndarray
        Boolean masks, shape ``(n_runs,)``, never both true for a run. A run is *no gain* when its peak is at
        most ``NO_GAIN_TOLERANCE`` of its return range (max - min of its evaluations) above its first
        evaluation: it has nothing to give back, however far it falls.
    """
    returns = np.asarray(returns, dtype=float)
    means = window_means(returns, window)
    final, peak, first = means[:, -1], means.max(axis=1), returns[:, 0]
    no_gain = peak - first <= NO_GAIN_TOLERANCE * (returns.max(axis=1) - returns.min(axis=1))
    collapsed = ~no_gain & (final < peak - (1.0 - fraction) * (peak - first))
    return collapsed, no_gain


def default_threshold(best_final: float, fraction: float = 0.8) -> float:
    """``best - (1 - fraction) * |best|``: ``fraction * best`` for a positive best return, below it otherwise."""
    return float(best_final - (1.0 - fraction) * abs(best_final))


def first_step_reaching(steps: np.ndarray, curve: np.ndarray, threshold: float) -> int | None:
    """First step whose ``curve`` value is ``>= threshold`` after the curve has been below it, or ``None``.

    A curve that starts at or above the threshold is the untrained policy's score (Ant-v5 standing still),
    which says nothing of learning: the count starts from the curve's first value below the threshold.
    """
    reached = steps_reaching(steps, np.asarray(curve, dtype=float), threshold, censor=math.nan)
    return None if math.isnan(reached) else int(reached)


def steps_reaching(steps: np.ndarray, curves: np.ndarray, threshold: float, censor: float) -> np.ndarray:
    """:func:`first_step_reaching` of many curves at once, ``censor`` where a curve never reaches it.

    Parameters
    ----------
    steps : np.ndarray
        Shape ``(n_steps,)``.
    curves : np.ndarray
        Shape ``(n_steps, ...)``: curves along the first axis.
    threshold, censor : float
        The threshold, and the value given to a curve that does not reach it.

    Returns
    -------
    np.ndarray
        Shape ``curves.shape[1:]``, float.
    """
    if curves.shape[0] == 0:
        return np.full(curves.shape[1:], censor, dtype=float)
    has_been_below = np.logical_or.accumulate(curves < threshold, axis=0)
    reached = has_been_below & (curves >= threshold)
    first = np.asarray(steps, dtype=float)[np.argmax(reached, axis=0)]
    return np.where(reached.any(axis=0), first, censor)


def speed_up_interval(
    steps: np.ndarray,
    baseline_runs: np.ndarray,
    method_runs: np.ndarray,
    threshold: float,
    *,
    n_resamples: int = 10_000,
    confidence: float = 0.95,
    seed: int = 0,
) -> tuple[float, float]:
    """Percentile bootstrap interval of the speed-up ``steps(baseline) / steps(method)`` over seeds.

    Each resample draws the seeds of the baseline and of the method apart (with replacement), averages
    each side's curves and compares the two mean curves, as the point estimate does. A resampled mean
    curve that never reaches the threshold counts as reaching it at the last step, the bound the
    point estimate gives (so a resample in which neither reaches it gives 1): the interval understates
    speed-ups and slow-downs that the budget cuts off, never overstates them.

    Parameters
    ----------
    steps : np.ndarray
        Shape ``(n_steps,)``, the common grid.
    baseline_runs, method_runs : np.ndarray
        Shapes ``(n_baseline_seeds, n_steps)`` and ``(n_method_seeds, n_steps)``.
    threshold : float
        The env's threshold.
    n_resamples, confidence, seed
        See :func:`sb3_fer.benchmark.statistics.bootstrap_interval`.

    Returns
    -------
    tuple of float
        Lower and upper bounds; ``nan`` when either side has fewer than two seeds or the grid fewer
        than two steps.
    """
    if len(baseline_runs) < 2 or len(method_runs) < 2 or len(steps) < 2:
        return math.nan, math.nan
    last = float(np.asarray(steps)[-1])

    def ratio(baseline: np.ndarray, method: np.ndarray, axis: int = -1) -> np.ndarray:
        # Resampled as (n_steps, resamples, seeds): the seeds are averaged, the steps scanned.
        baseline_steps = steps_reaching(steps, baseline.mean(axis=axis), threshold, last)
        return baseline_steps / steps_reaching(steps, method.mean(axis=axis), threshold, last)

    low, high = bootstrap_interval(
        [np.asarray(baseline_runs, dtype=float).T, np.asarray(method_runs, dtype=float).T],
        ratio,
        n_resamples=n_resamples,
        confidence=confidence,
        seed=seed,
    )
    return float(low), float(high)


@dataclass(frozen=True)
class SpeedUp:
    """``steps_baseline / steps_method``; ``relation`` is ``"="``, ``">"`` or ``"<"`` (a bound) or ``""`` (none)."""

    ratio: float
    relation: str

    def __str__(self) -> str:
        if not self.relation:
            return "—"
        text = "inf" if math.isinf(self.ratio) else f"{self.ratio:.2f}"
        return text if self.relation == "=" else f"{self.relation}{text}"


def speed_up(baseline_steps: int | None, method_steps: int | None, last_step: int) -> SpeedUp:
    """Speed-up of a method over the baseline in steps to the threshold.

    Parameters
    ----------
    baseline_steps, method_steps : int or None
        First step at the threshold, ``None`` when not reached by ``last_step``.
    last_step : int
        Last step of the compared grid; a curve that did not reach the threshold would need more than this.

    Returns
    -------
    SpeedUp
        Exact when both reached it, a bound when one did, no value when neither did.
    """
    if baseline_steps == 0:
        return SpeedUp(1.0 if method_steps == 0 else 0.0, "=")
    if method_steps == 0:
        return SpeedUp(math.inf, "=")
    if baseline_steps is not None and method_steps is not None:
        return SpeedUp(baseline_steps / method_steps, "=")
    if method_steps is not None:
        return SpeedUp(last_step / method_steps, ">")
    if baseline_steps is not None:
        return SpeedUp(baseline_steps / last_step, "<")
    return SpeedUp(math.nan, "")
