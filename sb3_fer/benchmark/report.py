"""Benchmark report tables: steps reached, final return, sample efficiency and rliable-style aggregates.

:func:`build_report` turns deduplicated evaluation rows (see :func:`sb3_fer.benchmark.schema.load_results`) into
the tables of a :class:`Report`; :mod:`sb3_fer.benchmark.plots` draws its curves,
:mod:`sb3_fer.benchmark.markdown` renders it and :func:`sb3_fer.benchmark.writer.write_report` writes it out.
A *run* is ``(env, algo, buffer, seed)``; a *method* is ``algo/buffer``. Definitions used by every table:

* **Common step grid** of an env: the eval steps present in every run of that env. Methods are compared on
  it only, so a run that stopped early truncates the comparison for its env (the report says which run).
* **Final return** of a run: mean of its returns at the last ``final_evals`` (3) steps of the common grid,
  i.e. of its last 3 evaluations when every run of the env finished.
* **Collapse**: a run collapses when its final return has given back more than ``1 - f`` of what it gained
  (``f = collapse_fraction``, 0.8): final ``< peak - (1 - f) * (peak - first)``, with ``peak`` its best mean of
  ``final_evals`` (3) consecutive evaluations on the grid and ``first`` its first evaluation (before training).
  The peak is smoothed as the final return is, so a run still rising (its last 3 evaluations its best 3) is never
  flagged and one high evaluation counts a third; a run that peaked and fell back is. (Until issue
  #24 the peak was the single best evaluation, which flagged rising runs: 17.6, 33.9, 59.7 has a final 37.1
  below 59.7 - 0.2 (59.7 - 17.6).) With a first return of 0 this is "below 0.8x its peak"; measuring against
  the gain keeps it meaningful for negative returns. A run whose peak is no more than
  ``efficiency.NO_GAIN_TOLERANCE`` (1%) of its return range (max - min over the grid) above its first
  evaluation gained nothing it could give back (Ant-v5's untrained policy, standing still, scores ~980, and
  its evaluations until learning starts differ by a few points): it is counted as *no gain*, not as collapsed.
  The no-gain test takes the same peak, so that the collapse floor never lies above the peak.
* **AUC** of a run: trapezoid area under its returns over the common grid divided by the grid's step span
  (last - first step), so it reads as a mean return over training.
* **Threshold** of an env: ``--threshold`` when given, else ``best - (1 - 0.8) * |best|`` where ``best`` is the
  highest seed-mean final return among the env's methods (80% of it for a positive return).
  **Steps to threshold**: first common-grid step at which the method's seed-mean curve is ``>=`` the threshold,
  counted from the curve's first value below it (a curve that starts above it is the untrained policy's score).
  **Speed-up**: ``steps(algo/uniform) / steps(method)``; a bound (``>`` or ``<``) when only one reached it. Its
  interval resamples each side's seeds apart and counts a resampled curve that does not reach the threshold
  as reaching it at the grid's last step (``efficiency.speed_up_interval``), so it never overstates a speed-up.
* **Normalised score** of a run: ``(final - low) / (high - low)`` with ``low, high`` the min and max of the
  per-run final returns of all methods of the env, or ``--normalize ENV=LOW:HIGH``.
* **Aggregates**, per algo over the envs that have all its methods: IQM of normalised scores and probability of
  improvement over the same algo's uniform baseline, with stratified percentile bootstrap 95% intervals
  (see :mod:`sb3_fer.benchmark.aggregate` and :mod:`sb3_fer.benchmark.statistics`). All intervals are
  percentile bootstraps over seeds.
* **Per-env comparison** with the baseline: seed pairs won and one-sided Mann-Whitney p-values
  (:mod:`sb3_fer.benchmark.pairwise`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from sb3_fer.benchmark import efficiency as eff
from sb3_fer.benchmark import statistics as st
from sb3_fer.benchmark.aggregate import aggregate_scores
from sb3_fer.benchmark.pairwise import pairwise_table
from sb3_fer.benchmark.report_config import ReportConfig
from sb3_fer.benchmark.results import untrained_warnings
from sb3_fer.benchmark.schema import ROW_KEY, RUN_KEY, ResultsError, RunLabels


@dataclass
class Report:
    """Everything the report shows; each table is a DataFrame with one row per (env, method) or method."""

    config: ReportConfig
    results: pd.DataFrame
    runs: pd.DataFrame
    grids: pd.DataFrame
    final: pd.DataFrame
    efficiency: pd.DataFrame
    normalization: pd.DataFrame
    aggregate: pd.DataFrame
    aggregate_envs: dict[str, list[str]]
    pairwise: pd.DataFrame
    """Per env, seed pairs each method wins against its algo's baseline (:mod:`sb3_fer.benchmark.pairwise`)."""
    notes: list[str]
    common_steps: dict[str, np.ndarray]
    warnings: list[str] = field(default_factory=list)
    """What makes some of the numbers meaningless (runs that never evaluated a trained policy), said first."""
    files: list[Path] = field(default_factory=list)
    """Every file :func:`sb3_fer.benchmark.writer.write_report` wrote, in the order written (none before)."""

    def versus_baseline(self, methods: Sequence[str] | None = None, envs: Sequence[str] | None = None) -> pd.DataFrame:
        """Per (env, method) but the baselines: ``pairs_won`` of ``pairs`` (final return) and ``auc_ratio``, the
        method's mean AUC (``auc``) over its algo's baseline's (``baseline_auc``), as pre-registered readings use.

        With ``methods`` and ``envs``, every one of those (env, method) must have a row with finite counts and a
        ratio to a positive baseline AUC (a ratio to a negative mean return reads backwards); ResultsError names
        each that has not, with the report's notes on the grid, so that no reading rests on part of its design.
        """
        columns = ["env", "method", "pairs_won", "pairs", "auc", "baseline_auc", "auc_ratio"]
        if self.pairwise.empty or self.efficiency.empty:
            table = pd.DataFrame(columns=columns)
        else:
            auc = self.efficiency.set_index(["env", "method"])["auc"]
            table = self.pairwise.copy()
            table["auc"] = [auc.get(key, math.nan) for key in zip(table["env"], table["method"])]
            table["baseline_auc"] = [auc.get(key, math.nan) for key in zip(table["env"], table["baseline"])]
            table["auc_ratio"] = table["auc"] / table["baseline_auc"]
            table = table[columns].reset_index(drop=True)
        if methods is not None and envs is not None:
            rows = table.set_index(["env", "method"])
            unusable = []
            for env, method in ((e, m) for e in envs for m in methods):
                if (env, method) not in rows.index:
                    unusable.append(f"{env} {method}: not compared")
                    continue
                row = rows.loc[(env, method)]
                if not (np.isfinite(row["pairs_won"]) and np.isfinite(row["auc_ratio"]) and row["baseline_auc"] > 0):
                    unusable.append(f"{env} {method}: pairs {row['pairs_won']}, baseline AUC {row['baseline_auc']}")
            if unusable:
                raise ResultsError("; ".join(unusable) + (f" ({'; '.join(self.notes)})" if self.notes else ""))
        return table


def method_order(methods: Sequence[str], baseline: str) -> list[str]:
    """Distinct methods sorted by algo, the baseline buffer first within each algo, then by buffer."""

    def key(method: str) -> tuple[str, bool, str]:
        algo, buffer = method.split("/", 1)
        return algo, buffer != baseline, buffer

    return sorted(set(methods), key=key)


def _grid_row(env: str, env_runs: pd.DataFrame, grid: np.ndarray) -> dict:
    max_reached = int(env_runs["last_step"].max())
    short = env_runs[env_runs["last_step"] < max_reached]
    shortest = short[short["last_step"] == short["last_step"].min()] if len(short) else short
    limited_by = ", ".join(f"{row.method} seed {row.seed} ({row.last_step})" for row in shortest.itertuples())
    return {
        "env": env,
        "grid_points": len(grid),
        "first_step": int(grid[0]) if len(grid) else math.nan,
        "last_step": int(grid[-1]) if len(grid) else math.nan,
        "max_step_reached": max_reached,
        "limited_by": limited_by or "—",
    }


def build_report(
    results: pd.DataFrame,
    config: ReportConfig | None = None,
    notes: Sequence[str] = (),
    learning_starts: Mapping[RunLabels, int] | None = None,
) -> Report:
    """Compute every table of the report from deduplicated results (see :func:`load_results`).

    Parameters
    ----------
    results : pd.DataFrame
        Rows with columns :data:`RESULT_COLUMNS`, at most one per ``(env, algo, buffer, seed, step)``.
    config : ReportConfig, optional
        Options; defaults to ``ReportConfig()``.
    notes : sequence of str
        Notes from loading, kept at the front of the report's notes.
    learning_starts : mapping of RunLabels to int, optional
        The runs' ``learning_starts`` where known (``sb3_fer.benchmark.results.run_learning_starts``): a run
        with no evaluation after it gets a warning.

    Returns
    -------
    Report
    """
    config = config or ReportConfig()
    notes = list(notes)
    if results.empty:
        raise ResultsError("no evaluation rows to report")
    if results.duplicated(list(ROW_KEY)).any():
        raise ResultsError("results repeat (env, algo, buffer, seed, step) rows; read them with load_results")
    results = results.assign(method=results["algo"] + "/" + results["buffer"])
    envs = sorted(results["env"].unique())
    for option, values in (("threshold", config.thresholds), ("normalisation", config.normalize)):
        unknown = sorted(set(values) - set(envs))
        if unknown:
            raise ResultsError(f"{option} given for unknown env {unknown[0]!r} (envs: {', '.join(envs)})")
    if config.require_baseline and config.baseline not in set(results["buffer"]):
        raise ResultsError(
            f"baseline {config.baseline!r} has no runs here (buffers: {', '.join(sorted(set(results['buffer'])))})"
        )
    methods = method_order(results["method"], config.baseline)
    boot: st.BootstrapKwargs = {"n_resamples": config.n_resamples, "confidence": config.confidence, "seed": config.seed}

    runs = (
        results.groupby([*RUN_KEY, "method"], sort=False)
        .agg(n_evals=("step", "size"), first_step=("step", "min"), last_step=("step", "max"), wall_s=("wall", "max"))
        .reset_index()
    )
    runs["final"] = math.nan
    runs["best"] = math.nan
    runs["peak"] = math.nan
    runs["first"] = math.nan
    runs["worst"] = math.nan
    runs["auc"] = math.nan
    runs = runs.set_index(list(RUN_KEY)).sort_index()
    grid_rows, final_rows, efficiency_rows, common_steps = [], [], [], {}
    for env in envs:
        env_results = results[results["env"] == env]
        env_runs = runs.loc[env].reset_index()
        counts = env_results.groupby("step").size()
        grid = np.sort(counts.index[counts == len(env_runs)].to_numpy())
        common_steps[env] = grid
        grid_rows.append(_grid_row(env, env_runs.assign(env=env), grid))
        if len(grid) == 0:
            notes.append(f"{env}: no eval step is shared by all runs; its methods are not compared")
            continue
        if len(grid) < config.final_evals:
            notes.append(f"{env}: the common grid has {len(grid)} steps; final return averages all of them")
        wide = env_results[env_results["step"].isin(grid)].pivot(index=list(RUN_KEY), columns="step", values="return")
        wide = wide[grid]
        means = eff.window_means(wide.to_numpy(), config.final_evals)
        runs.loc[wide.index, "final"] = means[:, -1]
        runs.loc[wide.index, "best"] = wide.max(axis=1)
        runs.loc[wide.index, "peak"] = means.max(axis=1)
        runs.loc[wide.index, "first"] = wide.iloc[:, 0]
        runs.loc[wide.index, "worst"] = wide.min(axis=1)
        if len(grid) >= 2:
            runs.loc[wide.index, "auc"] = eff.normalized_auc(grid, wide.to_numpy())
        else:
            notes.append(f"{env}: a single common step, so no AUC")
        env_runs = runs.loc[env].reset_index()
        finals = {m: env_runs.loc[env_runs["method"] == m, "final"].to_numpy() for m in methods}
        final_means = {m: float(v.mean()) for m, v in finals.items() if v.size}
        best = max(final_means.values())
        threshold = config.thresholds.get(env, eff.default_threshold(best, config.threshold_fraction))
        reached: dict[str, int | None] = {}
        method_curves: dict[str, np.ndarray] = {}
        method_rows = wide.index.get_level_values("algo") + "/" + wide.index.get_level_values("buffer")
        for method in (m for m in methods if m in final_means):
            estimate = st.mean_estimate(finals[method], **boot)
            method_runs = env_runs[env_runs["method"] == method].sort_values("seed")
            # wide is sorted by seed within a method, as method_runs is.
            collapsed, no_gain = eff.collapse_flags(
                wide[method_rows == method].to_numpy(), config.final_evals, config.collapse_fraction
            )
            final_rows.append(
                {"env": env, "method": method, "n": finals[method].size}
                | {"mean": estimate.value, "low": estimate.low, "high": estimate.high}
                | {"per_seed": ", ".join(f"{value:.1f}" for value in method_runs["final"])}
                | {"collapsed": int(collapsed.sum()), "no_gain": int(no_gain.sum())}
            )
            method_curves[method] = wide[method_rows == method].to_numpy()
            curve = method_curves[method].mean(axis=0)
            reached[method] = eff.first_step_reaching(grid, curve, threshold)
            if curve[0] >= threshold:
                notes.append(
                    f"{env}: {method}'s curve starts at {curve[0]:.2f}, at or above the threshold {threshold:.2f} "
                    "before training; its steps to threshold count from its first evaluation below the threshold"
                )
        for method in reached:
            aucs = env_runs.loc[env_runs["method"] == method, "auc"].to_numpy()
            estimate = st.mean_estimate(aucs, **boot) if len(grid) >= 2 else st.Estimate(math.nan, math.nan, math.nan)
            baseline = f"{method.split('/', 1)[0]}/{config.baseline}"
            interval = (math.nan, math.nan)
            if method == baseline:
                ratio, relation = math.nan, "baseline"
            elif baseline in reached:
                speed_up = eff.speed_up(reached[baseline], reached[method], int(grid[-1]))
                ratio, relation = speed_up.ratio, speed_up.relation or "neither reached"
                if speed_up.relation:  # neither reaching it says nothing of speed: no interval either
                    interval = eff.speed_up_interval(
                        grid, method_curves[baseline], method_curves[method], threshold, **boot
                    )
            else:
                ratio, relation = math.nan, "no baseline"
            efficiency_rows.append(
                {"env": env, "method": method, "n": aucs.size, "auc": estimate.value}
                | {"auc_low": estimate.low, "auc_high": estimate.high, "threshold": threshold}
                | {"threshold_source": "given" if env in config.thresholds else f"{config.threshold_fraction:g} rule"}
                | {"steps_to_threshold": reached[method], "speed_up": ratio, "speed_up_relation": relation}
                | {"speed_up_low": interval[0], "speed_up_high": interval[1]}
            )
    runs = runs.reset_index()
    normalization, aggregate, aggregate_envs = aggregate_scores(
        runs, envs, methods, common_steps, config.normalize, config.baseline, boot, notes
    )
    return Report(
        config=config,
        results=results,
        runs=runs,
        grids=pd.DataFrame(grid_rows),
        final=pd.DataFrame(final_rows),
        efficiency=pd.DataFrame(efficiency_rows).astype({"steps_to_threshold": "Int64"})
        if efficiency_rows
        else pd.DataFrame(),
        normalization=normalization,
        aggregate=aggregate,
        aggregate_envs=aggregate_envs,
        pairwise=pairwise_table(runs, methods, config.baseline),
        notes=notes,
        common_steps=common_steps,
        warnings=untrained_warnings(runs, common_steps, learning_starts or {}),
    )
