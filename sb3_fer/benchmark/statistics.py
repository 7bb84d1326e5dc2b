"""Statistics of the benchmark report: bootstrap intervals, IQM and probability of improvement.

One backend, scipy, whatever else is installed, so that a report's numbers do not depend on the
machine. Interval estimates are percentile bootstraps from :func:`scipy.stats.bootstrap` with a fixed
seed. With several samples (one per env) scipy resamples each sample independently, which is the
stratified bootstrap of rliable (Agarwal et al., "Deep RL at the Edge of the Statistical Precipice",
NeurIPS 2021): seeds are resampled within each env, envs are kept. The point estimates are rliable's
formulas, vectorised: IQM is ``scipy.stats.trim_mean`` at 25% of all runs pooled, the probability of
improvement the Mann-Whitney ``U / (n m)`` averaged over envs. ``tests/test_report.py`` checks both
against ``rliable.metrics`` (rliable is a development requirement, not the report's).
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, TypedDict

import numpy as np
from scipy import stats

IQM_TRIM = 0.25
BOOTSTRAP_METHOD = "percentile"
# Bound on resampled elements held at once by scipy.stats.bootstrap (memory only, not the result).
_BATCH_ELEMENTS = 4_000_000


class BootstrapKwargs(TypedDict):
    """Keyword arguments the interval estimates of this module share."""

    n_resamples: int
    confidence: float
    seed: int


def statistics_backend() -> str:
    """Which library computes the aggregate metrics, as one line for the report."""
    return (
        "point estimates: scipy (trim_mean, mannwhitneyu; rliable's formulas); confidence intervals: "
        f"stratified {BOOTSTRAP_METHOD} bootstrap, scipy.stats.bootstrap"
    )


@dataclass(frozen=True)
class Estimate:
    """A point estimate with a bootstrap confidence interval (``nan`` bounds when it cannot be computed)."""

    value: float
    low: float
    high: float


def _rng_keyword() -> str:
    # scipy >= 1.15 names the generator ``rng``; older releases call it ``random_state``.
    return "rng" if "rng" in inspect.signature(stats.bootstrap).parameters else "random_state"


def bootstrap_interval(
    samples: Sequence[np.ndarray],
    statistic: Callable[..., Any],
    *,
    n_resamples: int = 10_000,
    confidence: float = 0.95,
    seed: int = 0,
    axis: int = -1,
) -> tuple[np.ndarray, np.ndarray]:
    """Percentile bootstrap interval; each sample is resampled independently (stratified over samples).

    Parameters
    ----------
    samples : sequence of np.ndarray
        The samples; observations lie along ``axis`` and every sample needs at least two.
    statistic : callable
        ``statistic(*samples, axis=axis)``, vectorised: it reduces ``axis`` and broadcasts over the others.
    n_resamples : int
        Bootstrap replicates.
    confidence : float
        Coverage of the interval, e.g. 0.95.
    seed : int
        Seed of the ``numpy.random.Generator`` that draws the resamples.
    axis : int
        Axis of the observations.

    Returns
    -------
    tuple of np.ndarray
        Lower and upper bounds, shaped like ``statistic``'s output.
    """
    samples = tuple(np.asarray(sample, dtype=float) for sample in samples)
    per_resample = sum(sample.size for sample in samples)
    result = stats.bootstrap(
        samples,
        statistic,
        n_resamples=n_resamples,
        batch=max(1, _BATCH_ELEMENTS // max(1, per_resample)),
        vectorized=True,
        paired=False,
        axis=axis,
        confidence_level=confidence,
        method=BOOTSTRAP_METHOD,
        **{_rng_keyword(): np.random.default_rng(seed)},
    )
    return np.asarray(result.confidence_interval.low), np.asarray(result.confidence_interval.high)


def mean_estimate(
    values: np.ndarray, *, n_resamples: int = 10_000, confidence: float = 0.95, seed: int = 0
) -> Estimate:
    """Mean over seeds with a percentile bootstrap interval (``nan`` bounds for a single seed).

    Parameters
    ----------
    values : np.ndarray
        One value per seed.
    n_resamples, confidence, seed
        See :func:`bootstrap_interval`.

    Returns
    -------
    Estimate
    """
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        return Estimate(math.nan, math.nan, math.nan)
    if values.size < 2:
        return Estimate(float(values.mean()), math.nan, math.nan)
    low, high = bootstrap_interval([values], np.mean, n_resamples=n_resamples, confidence=confidence, seed=seed)
    return Estimate(float(values.mean()), float(low), float(high))


def curve_band(
    curves: np.ndarray, *, n_resamples: int = 10_000, confidence: float = 0.95, seed: int = 0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Seed-mean learning curve and its pointwise bootstrap band.

    Parameters
    ----------
    curves : np.ndarray
        Shape ``(n_seeds, n_steps)``.
    n_resamples, confidence, seed
        See :func:`bootstrap_interval`.

    Returns
    -------
    tuple of np.ndarray
        Mean, lower and upper bound, each of shape ``(n_steps,)``; the bounds are ``nan`` for one seed.
    """
    curves = np.asarray(curves, dtype=float)
    mean = curves.mean(axis=0)
    if curves.shape[0] < 2:
        return mean, np.full_like(mean, np.nan), np.full_like(mean, np.nan)
    low, high = bootstrap_interval([curves], np.mean, n_resamples=n_resamples, confidence=confidence, seed=seed, axis=0)
    return mean, low, high


def interquartile_mean(*samples: np.ndarray, axis: int = -1) -> np.ndarray:
    """IQM: the 25% trimmed mean of all runs of all envs pooled (rliable's ``aggregate_iqm``), vectorised."""
    return stats.trim_mean(np.concatenate(samples, axis=axis), IQM_TRIM, axis=axis)


def probability_of_improvement(*pairs: np.ndarray, axis: int = -1) -> np.ndarray:
    """Average over envs of ``P(X > Y) = U / (n m)`` (Mann-Whitney ``U`` of X, ties count one half), vectorised.

    Parameters
    ----------
    *pairs : np.ndarray
        ``x_env1, y_env1, x_env2, y_env2, ...``: scores of the method X and of the baseline Y per env.
    axis : int
        Axis of the runs.

    Returns
    -------
    np.ndarray
        Probability that a run of X beats a run of Y on a random env.
    """
    if len(pairs) % 2 or not pairs:
        raise ValueError(f"pairs must be x, y per env (an even, positive count), got {len(pairs)} arrays")
    per_env = []
    for x, y in zip(pairs[::2], pairs[1::2]):
        u = stats.mannwhitneyu(x, y, axis=axis, alternative="greater", method="asymptotic").statistic
        per_env.append(np.asarray(u) / (x.shape[axis] * y.shape[axis]))
    return np.mean(per_env, axis=0)


def _all_resamplable(samples: Sequence[np.ndarray]) -> bool:
    return all(np.asarray(sample).size >= 2 for sample in samples)


def _with_interval(
    value: float, samples: Sequence[np.ndarray], statistic: Any, n_resamples: int, confidence: float, seed: int
) -> Estimate:
    """``value`` with a stratified bootstrap interval of ``statistic``; ``nan`` bounds if a stratum has < 2 runs."""
    if not _all_resamplable(samples):
        return Estimate(value, math.nan, math.nan)
    low, high = bootstrap_interval(samples, statistic, n_resamples=n_resamples, confidence=confidence, seed=seed)
    return Estimate(value, float(low), float(high))


def iqm_estimate(
    scores_per_env: Sequence[np.ndarray], *, n_resamples: int = 10_000, confidence: float = 0.95, seed: int = 0
) -> Estimate:
    """IQM of normalised scores over envs with a stratified bootstrap interval.

    Parameters
    ----------
    scores_per_env : sequence of np.ndarray
        One array of run scores (one per seed) per env; the counts may differ between envs.
    n_resamples, confidence, seed
        See :func:`bootstrap_interval`.

    Returns
    -------
    Estimate
        ``nan`` bounds when an env has fewer than two runs (a stratum that cannot be resampled).
    """
    samples = [np.asarray(scores, dtype=float).ravel() for scores in scores_per_env]
    value = float(interquartile_mean(*samples))
    return _with_interval(value, samples, interquartile_mean, n_resamples, confidence, seed)


def improvement_estimate(
    method_scores: Sequence[np.ndarray],
    baseline_scores: Sequence[np.ndarray],
    *,
    n_resamples: int = 10_000,
    confidence: float = 0.95,
    seed: int = 0,
) -> Estimate:
    """Probability of improvement of a method over a baseline, averaged over envs, with a bootstrap interval.

    Parameters
    ----------
    method_scores, baseline_scores : sequence of np.ndarray
        Per env, the run scores of the method and of the baseline (same env order).
    n_resamples, confidence, seed
        See :func:`bootstrap_interval`; all ``2 * n_envs`` samples are resampled independently.

    Returns
    -------
    Estimate
    """
    if len(method_scores) != len(baseline_scores) or not method_scores:
        raise ValueError("method_scores and baseline_scores need the same, positive number of envs")
    pairs: list[np.ndarray] = []
    for x, y in zip(method_scores, baseline_scores):
        pairs += [np.asarray(x, dtype=float).ravel(), np.asarray(y, dtype=float).ravel()]
    value = float(probability_of_improvement(*pairs))
    return _with_interval(value, pairs, probability_of_improvement, n_resamples, confidence, seed)
