"""Per-run measures of the benchmark report: area under the curve, collapse, steps to a threshold, speed-up."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import integrate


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


NO_GAIN_TOLERANCE = 0.01
"""A run whose best evaluation is at most this share of its return range above its first gained nothing."""


def collapse_flags(
    final: np.ndarray, best: np.ndarray, first: np.ndarray, worst: np.ndarray, fraction: float = 0.8
) -> tuple[np.ndarray, np.ndarray]:
    """Which runs collapsed (final ``< best - (1 - fraction) * (best - first)``) and which gained nothing.

    Parameters
    ----------
    final, best, first, worst : np.ndarray
        Per-run final return, best, first (before training) and worst evaluation, shape ``(n_runs,)``.
    fraction : float
        Share of its gain a run must keep.

    Returns
    -------
    collapsed, no_gain : np.ndarray
        Boolean masks, shape ``(n_runs,)``, never both true for a run. A run is *no gain* when its best is at
        most ``NO_GAIN_TOLERANCE`` of its return range (``best - worst``) above its first evaluation: it has
        nothing to give back, however far it falls.
    """
    final, best, first, worst = (np.asarray(a, dtype=float) for a in (final, best, first, worst))
    no_gain = best - first <= NO_GAIN_TOLERANCE * (best - worst)
    collapsed = ~no_gain & (final < best - (1.0 - fraction) * (best - first))
    return collapsed, no_gain


def default_threshold(best_final: float, fraction: float = 0.8) -> float:
    """``best - (1 - fraction) * |best|``: ``fraction * best`` for a positive best return, below it otherwise."""
    return float(best_final - (1.0 - fraction) * abs(best_final))


def first_step_reaching(steps: np.ndarray, curve: np.ndarray, threshold: float) -> int | None:
    """First step whose ``curve`` value is ``>= threshold`` after the curve has been below it, or ``None``.

    A curve that starts at or above the threshold is the untrained policy's score (Ant-v5 standing still),
    which says nothing of learning: the count starts from the curve's first value below the threshold.
    """
    curve = np.asarray(curve)
    below = np.flatnonzero(curve < threshold)
    if not below.size:
        return None
    reached = below[0] + np.flatnonzero(curve[below[0] :] >= threshold)
    return int(np.asarray(steps)[reached[0]]) if reached.size else None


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
