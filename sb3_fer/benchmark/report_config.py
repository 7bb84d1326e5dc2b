"""The options of ``sb3-fer report`` (:class:`ReportConfig`), importable without numpy, pandas or scipy, so that
the command line refuses a bad value before it loads them (seconds); the definitions they enter are in
:mod:`sb3_fer.benchmark.report`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass
class ReportConfig:
    """Options of a report; :mod:`sb3_fer.benchmark.report` defines what they enter.

    Attributes
    ----------
    final_evals : int
        Evaluations averaged into a run's final return, and into each candidate for its collapse peak.
    collapse_fraction : float
        ``f`` of the collapse criterion: final return below ``peak - (1 - f) * (peak - first)``.
    threshold_fraction : float
        ``f`` of the default threshold ``best - (1 - f) * |best|``.
    thresholds : dict of str to float
        Explicit threshold per env id (overrides the default).
    normalize : dict of str to (float, float)
        Explicit ``(low, high)`` normalisation per env id.
    baseline : str
        Buffer name of the baseline of speed-up and probability of improvement.
    require_baseline : bool
        Refuse results without runs of ``baseline`` (a baseline asked for by name), instead of
        reporting "no baseline" (a report of methods none of which is the default baseline).
    n_resamples : int
        Bootstrap replicates of every interval.
    confidence : float
        Coverage of every interval.
    seed : int
        Seed of the bootstrap generator.
    """

    final_evals: int = 3
    collapse_fraction: float = 0.8
    threshold_fraction: float = 0.8
    thresholds: dict[str, float] = field(default_factory=dict)
    normalize: dict[str, tuple[float, float]] = field(default_factory=dict)
    baseline: str = "uniform"
    require_baseline: bool = False
    n_resamples: int = 10_000
    confidence: float = 0.95
    seed: int = 0

    def __post_init__(self) -> None:
        if self.final_evals < 1:
            raise ValueError(f"final_evals must be >= 1, got {self.final_evals}")
        if not 0.0 < self.threshold_fraction <= 1.0:
            raise ValueError(f"threshold_fraction must be in (0, 1], got {self.threshold_fraction}")
        if self.n_resamples < 100:
            raise ValueError(f"n_resamples must be >= 100, got {self.n_resamples}")
        if not 0.0 < self.confidence < 1.0:
            raise ValueError(f"confidence must be in (0, 1), got {self.confidence}")
        for env, value in self.thresholds.items():
            if not math.isfinite(value):
                raise ValueError(f"threshold of {env} must be finite, got {value}")
        for env, (low, high) in self.normalize.items():
            if not (math.isfinite(low) and math.isfinite(high) and low < high):
                raise ValueError(f"normalisation of {env} needs finite LOW < HIGH, got {low}:{high}")
