"""Benchmark report: learning curves, final-return and sample-efficiency tables, rliable-style aggregates.

Input is one or more result directories of ``sb3-fer bench``, each with a ``results.csv`` (one row per
evaluation, columns :data:`RESULT_COLUMNS`). Shards are concatenated and repeated
``(env, algo, buffer, seed, step)`` rows dropped. A *run* is ``(env, algo, buffer, seed)``; a *method* is
``algo/buffer``. Definitions used by every table:

* **Common step grid** of an env: the eval steps present in every run of that env. Methods are compared on
  it only, so a run that stopped early truncates the comparison for its env (the report says which run).
* **Final return** of a run: mean of its returns at the last ``final_evals`` (3) steps of the common grid,
  i.e. of its last 3 evaluations when every run of the env finished.
* **AUC** of a run: trapezoid area under its returns over the common grid divided by the grid's step span
  (last - first step), so it reads as a mean return over training.
* **Threshold** of an env: ``--threshold`` when given, else ``best - (1 - 0.8) * |best|`` where ``best`` is the
  highest seed-mean final return among the env's methods (80% of it for a positive return).
  **Steps to threshold**: first common-grid step at which the method's seed-mean curve is ``>=`` the threshold.
  **Speed-up**: ``steps(algo/uniform) / steps(method)``; a bound (``>`` or ``<``) when only one reached it.
* **Normalised score** of a run: ``(final - low) / (high - low)`` with ``low, high`` the min and max of the
  per-run final returns of all methods of the env, or ``--normalize ENV=LOW:HIGH``.
* **Aggregates**, per algo over the envs that have all its methods: IQM of normalised scores and probability of
  improvement over the same algo's uniform baseline, with stratified percentile bootstrap 95% intervals
  (see :mod:`sb3_fer.benchmark.statistics`). All intervals are percentile bootstraps over seeds.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from sb3_fer.benchmark import statistics as st

if TYPE_CHECKING:
    from matplotlib.figure import Figure

RESULT_COLUMNS = ("env", "algo", "buffer", "seed", "step", "return", "wall")
RUN_KEY = ["env", "algo", "buffer", "seed"]
ROW_KEY = [*RUN_KEY, "step"]
_NUMERIC = ("seed", "step", "return", "wall")


class ResultsError(ValueError):
    """Input that cannot be analysed (missing directory or file, malformed columns or rows)."""


@dataclass
class ReportConfig:
    """Options of a report; see the module docstring for the definitions they enter.

    Attributes
    ----------
    final_evals : int
        Evaluations averaged into a run's final return.
    threshold_fraction : float
        ``f`` of the default threshold ``best - (1 - f) * |best|``.
    thresholds : dict of str to float
        Explicit threshold per env id (overrides the default).
    normalize : dict of str to (float, float)
        Explicit ``(low, high)`` normalisation per env id.
    baseline : str
        Buffer name of the baseline of speed-up and probability of improvement.
    n_resamples : int
        Bootstrap replicates of every interval.
    confidence : float
        Coverage of every interval.
    seed : int
        Seed of the bootstrap generator.
    """

    final_evals: int = 3
    threshold_fraction: float = 0.8
    thresholds: dict[str, float] = field(default_factory=dict)
    normalize: dict[str, tuple[float, float]] = field(default_factory=dict)
    baseline: str = "uniform"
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
    notes: list[str]
    common_steps: dict[str, np.ndarray]


def read_results_csv(path: Path) -> tuple[pd.DataFrame, list[str]]:
    """Read and validate one ``results.csv``; a malformed last row (a write in progress) is dropped with a note.

    Parameters
    ----------
    path : Path
        The CSV file.

    Returns
    -------
    tuple of (pd.DataFrame, list of str)
        Typed rows (columns :data:`RESULT_COLUMNS`) and notes for the report.
    """
    try:
        raw = pd.read_csv(path, dtype=str, keep_default_na=False, skipinitialspace=True)
    except pd.errors.EmptyDataError:
        raise ResultsError(f"{path} is empty (expected the header {','.join(RESULT_COLUMNS)})") from None
    except (pd.errors.ParserError, UnicodeDecodeError) as error:
        raise ResultsError(f"{path}: {str(error).strip().splitlines()[0]}") from None
    columns = [str(column).strip() for column in raw.columns]
    if sorted(columns) != sorted(RESULT_COLUMNS):
        raise ResultsError(f"{path}: columns must be exactly {','.join(RESULT_COLUMNS)}; got {','.join(columns)}")
    raw.columns = columns
    text = raw[list(RESULT_COLUMNS)].apply(lambda column: column.str.strip())
    notes = []
    repeated_header = text.eq(list(RESULT_COLUMNS)).all(axis=1)
    if repeated_header.any():
        notes.append(f"{path}: skipped {int(repeated_header.sum())} repeated header line(s)")
        text = text[~repeated_header]
    numbers = {column: pd.to_numeric(text[column], errors="coerce") for column in _NUMERIC}
    valid = (text[["env", "algo", "buffer"]] != "").all(axis=1)
    for values in numbers.values():
        valid &= np.isfinite(values.to_numpy(dtype=float))
    for column in ("seed", "step"):
        valid &= numbers[column].fillna(0.5) % 1 == 0
    valid &= numbers["step"].fillna(-1) >= 0
    invalid = np.flatnonzero(~valid.to_numpy())
    if invalid.size == 1 and invalid[0] == len(text) - 1:
        notes.append(f"{path}: dropped a malformed last row (still being written?): {','.join(text.iloc[-1])}")
    elif invalid.size:
        first = invalid[0]
        raise ResultsError(f"{path}: malformed data row {first + 1}: {','.join(text.iloc[first])}")
    keep = valid.to_numpy()
    frame = pd.DataFrame({column: text.loc[keep, column] for column in ("env", "algo", "buffer")})
    frame["seed"] = numbers["seed"][keep].astype(np.int64)
    frame["step"] = numbers["step"][keep].astype(np.int64)
    frame["return"] = numbers["return"][keep].astype(float)
    frame["wall"] = numbers["wall"][keep].astype(float)
    return frame.reset_index(drop=True), notes


def load_results(directories: Sequence[str | Path]) -> tuple[pd.DataFrame, list[str]]:
    """Concatenate the ``results.csv`` of every directory and drop repeated ``(env, algo, buffer, seed, step)``.

    Parameters
    ----------
    directories : sequence of path-like
        Result directories (shards of one benchmark or separate benchmarks).

    Returns
    -------
    tuple of (pd.DataFrame, list of str)
        Rows sorted by run and step, and notes (rows read per file, duplicates dropped).
    """
    if not directories:
        raise ResultsError("give at least one result directory")
    frames, notes = [], []
    for order, directory in enumerate(map(Path, directories)):
        if not directory.is_dir():
            raise ResultsError(f"{directory}: {'not a directory' if directory.exists() else 'no such directory'}")
        path = directory / "results.csv"
        if not path.is_file():
            raise ResultsError(f"{directory} has no results.csv")
        frame, file_notes = read_results_csv(path)
        notes += [f"read {len(frame)} rows from {path}", *file_notes]
        frames.append(frame.assign(source=order))
    results = pd.concat(frames, ignore_index=True)
    if results.empty:
        raise ResultsError(f"no evaluation rows in {', '.join(map(str, directories))}")
    duplicated = results.duplicated(ROW_KEY, keep="first")
    if duplicated.any():
        conflicts = int((results.groupby(ROW_KEY)["return"].nunique() > 1).sum())
        note = f"dropped {int(duplicated.sum())} repeated (env, algo, buffer, seed, step) rows"
        if conflicts:
            note += f"; {conflicts} of those keys had different returns, the first (earliest DIR, file order) is kept"
        notes.append(note)
    results = results[~duplicated].drop(columns="source").sort_values(ROW_KEY, kind="stable")
    return results.reset_index(drop=True), notes


def _method_order(methods: Sequence[str], baseline: str) -> list[str]:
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


def build_report(results: pd.DataFrame, config: ReportConfig | None = None, notes: Sequence[str] = ()) -> Report:
    """Compute every table of the report from deduplicated results (see :func:`load_results`).

    Parameters
    ----------
    results : pd.DataFrame
        Rows with columns :data:`RESULT_COLUMNS`, at most one per ``(env, algo, buffer, seed, step)``.
    config : ReportConfig, optional
        Options; defaults to ``ReportConfig()``.
    notes : sequence of str
        Notes from loading, kept at the front of the report's notes.

    Returns
    -------
    Report
    """
    config = config or ReportConfig()
    notes = list(notes)
    if results.empty:
        raise ResultsError("no evaluation rows to report")
    if results.duplicated(ROW_KEY).any():
        raise ResultsError("results repeat (env, algo, buffer, seed, step) rows; read them with load_results")
    results = results.assign(method=results["algo"] + "/" + results["buffer"])
    envs = sorted(results["env"].unique())
    for option, values in (("threshold", config.thresholds), ("normalisation", config.normalize)):
        unknown = sorted(set(values) - set(envs))
        if unknown:
            raise ResultsError(f"{option} given for unknown env {unknown[0]!r} (envs: {', '.join(envs)})")
    methods = _method_order(results["method"], config.baseline)
    boot = {"n_resamples": config.n_resamples, "confidence": config.confidence, "seed": config.seed}

    runs = (
        results.groupby([*RUN_KEY, "method"], sort=False)
        .agg(n_evals=("step", "size"), first_step=("step", "min"), last_step=("step", "max"), wall_s=("wall", "max"))
        .reset_index()
    )
    runs["final"] = math.nan
    runs["auc"] = math.nan
    runs = runs.set_index(RUN_KEY).sort_index()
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
        wide = env_results[env_results["step"].isin(grid)].pivot(index=RUN_KEY, columns="step", values="return")
        wide = wide[grid]
        runs.loc[wide.index, "final"] = wide.iloc[:, -config.final_evals :].mean(axis=1)
        if len(grid) >= 2:
            runs.loc[wide.index, "auc"] = st.normalized_auc(grid, wide.to_numpy())
        else:
            notes.append(f"{env}: a single common step, so no AUC")
        env_runs = runs.loc[env].reset_index()
        finals = {m: env_runs.loc[env_runs["method"] == m, "final"].to_numpy() for m in methods}
        final_means = {m: float(v.mean()) for m, v in finals.items() if v.size}
        best = max(final_means.values())
        threshold = config.thresholds.get(env, st.default_threshold(best, config.threshold_fraction))
        reached: dict[str, int | None] = {}
        method_rows = wide.index.get_level_values("algo") + "/" + wide.index.get_level_values("buffer")
        for method in (m for m in methods if m in final_means):
            estimate = st.mean_estimate(finals[method], **boot)
            final_rows.append(
                {"env": env, "method": method, "n": finals[method].size}
                | {"mean": estimate.value, "low": estimate.low, "high": estimate.high}
            )
            curve = wide[method_rows == method].to_numpy().mean(axis=0)
            reached[method] = st.first_step_reaching(grid, curve, threshold)
        for method in reached:
            aucs = env_runs.loc[env_runs["method"] == method, "auc"].to_numpy()
            estimate = st.mean_estimate(aucs, **boot) if len(grid) >= 2 else st.Estimate(math.nan, math.nan, math.nan)
            baseline = f"{method.split('/', 1)[0]}/{config.baseline}"
            if method == baseline:
                ratio, relation = math.nan, "baseline"
            elif baseline in reached:
                speed_up = st.speed_up(reached[baseline], reached[method], int(grid[-1]))
                ratio, relation = speed_up.ratio, speed_up.relation or "neither reached"
            else:
                ratio, relation = math.nan, "no baseline"
            efficiency_rows.append(
                {"env": env, "method": method, "n": aucs.size, "auc": estimate.value}
                | {"auc_low": estimate.low, "auc_high": estimate.high, "threshold": threshold}
                | {"threshold_source": "given" if env in config.thresholds else f"{config.threshold_fraction:g} rule"}
                | {"steps_to_threshold": reached[method], "speed_up": ratio, "speed_up_relation": relation}
            )
    runs = runs.reset_index()
    normalization, aggregate, aggregate_envs = _aggregate(runs, envs, methods, common_steps, config, notes)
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
        notes=notes,
        common_steps=common_steps,
    )


def _aggregate(
    runs: pd.DataFrame,
    envs: list[str],
    methods: list[str],
    common_steps: dict[str, np.ndarray],
    config: ReportConfig,
    notes: list[str],
) -> tuple[pd.DataFrame, pd.DataFrame, dict[str, list[str]]]:
    """Normalise final returns per env (adds ``score`` to ``runs``) and compute IQM and probability of improvement."""
    runs["score"] = math.nan
    norm_rows, usable = [], []
    for env in envs:
        finals = runs.loc[runs["env"] == env, "final"]
        if len(common_steps[env]) == 0:
            continue
        low, high = config.normalize.get(env, (float(finals.min()), float(finals.max())))
        source = "given" if env in config.normalize else "min/max of run finals"
        norm_rows.append({"env": env, "low": low, "high": high, "source": source})
        if not high > low:
            notes.append(f"{env}: every run has the same final return, so it has no normalised score")
            continue
        runs.loc[finals.index, "score"] = (finals - low) / (high - low)
        usable.append(env)
    rows, aggregate_envs = [], {}
    boot = {"n_resamples": config.n_resamples, "confidence": config.confidence, "seed": config.seed}
    for algo in sorted({method.split("/", 1)[0] for method in methods}):
        # Methods of one algo are compared on the envs that have all of them (usable scores, every buffer).
        algo_methods = [m for m in methods if m.split("/", 1)[0] == algo]
        present = {env: set(runs.loc[runs["env"] == env, "method"]) & set(algo_methods) for env in usable}
        wanted = set().union(*present.values()) if present else set()
        if not wanted:
            continue
        algo_envs = [env for env in usable if present[env] == wanted]
        for env in usable:
            if present[env] and env not in algo_envs:
                notes.append(
                    f"{env}: left out of the {algo} aggregates, it lacks {', '.join(sorted(wanted - present[env]))}"
                )
        if not algo_envs:
            notes.append(f"{algo}: no env has all of {', '.join(sorted(wanted))}, so they have no aggregates")
            continue
        aggregate_envs[algo] = algo_envs

        def scores(method: str, envs: list[str] = algo_envs) -> list[np.ndarray]:
            mask = runs["method"] == method
            return [runs.loc[mask & (runs["env"] == env), "score"].to_numpy() for env in envs]

        for method in (m for m in algo_methods if m in wanted):
            iqm = st.iqm_estimate(scores(method), **boot)
            baseline = f"{algo}/{config.baseline}"
            poi = st.Estimate(math.nan, math.nan, math.nan)
            if method != baseline and baseline in wanted:
                poi = st.improvement_estimate(scores(method), scores(baseline), **boot)
            if math.isnan(iqm.low):
                notes.append(f"{method}: an aggregated env has a single seed, so IQM/P(improvement) get no interval")
            rows.append(
                {"method": method, "n_envs": len(algo_envs), "n_runs": sum(s.size for s in scores(method))}
                | {"iqm": iqm.value, "iqm_low": iqm.low, "iqm_high": iqm.high, "baseline": baseline}
                | {"poi": poi.value, "poi_low": poi.low, "poi_high": poi.high}
            )
    return pd.DataFrame(norm_rows), pd.DataFrame(rows), aggregate_envs


def _figure_names(envs: Sequence[str]) -> dict[str, str]:
    names: dict[str, str] = {}
    for env in envs:
        stem = re.sub(r"[^A-Za-z0-9._-]+", "_", env)
        name, index = f"curves_{stem}.png", 2
        while name in names.values():
            name, index = f"curves_{stem}_{index}.png", index + 1
        names[env] = name
    return names


def plot_env_curves(report: Report, env: str) -> Figure:
    """Figure of one env: seed-mean return per method with its bootstrap band.

    Each method is drawn over the steps all its seeds reached; a dotted line marks the end of the common grid
    (where the tables stop) and a dashed one the threshold. A single seed gets no band; the legend gives n.

    Parameters
    ----------
    report : Report
        The computed report.
    env : str
        Env id.

    Returns
    -------
    matplotlib.figure.Figure
        A figure not registered with pyplot (no backend or global state involved).
    """
    from matplotlib import colormaps
    from matplotlib.figure import Figure

    config, results = report.config, report.results
    methods = _method_order(results["method"], config.baseline)
    colors = colormaps["tab10" if len(methods) <= 10 else "tab20"].colors
    color = {method: colors[index % len(colors)] for index, method in enumerate(methods)}
    figure = Figure(figsize=(7.5, 4.5), layout="tight")
    axis = figure.add_subplot()
    env_results = results[results["env"] == env]
    for method in (m for m in methods if m in set(env_results["method"])):
        wide = env_results[env_results["method"] == method].pivot(index="seed", columns="step", values="return")
        wide = wide.dropna(axis=1)
        if wide.shape[1] == 0:
            continue
        mean, low, high = st.curve_band(
            wide.to_numpy(), n_resamples=config.n_resamples, confidence=config.confidence, seed=config.seed
        )
        steps = wide.columns.to_numpy()
        marker = "o" if len(steps) == 1 else None
        axis.plot(steps, mean, color=color[method], lw=1.6, marker=marker, label=f"{method} (n={wide.shape[0]})")
        if wide.shape[0] > 1:
            axis.fill_between(steps, low, high, color=color[method], alpha=0.2, lw=0)
    grid = report.common_steps.get(env, np.array([]))
    if len(grid) and grid[-1] < env_results["step"].max():
        axis.axvline(grid[-1], color="0.4", ls=":", lw=1, label="end of common grid")
    threshold = report.efficiency.loc[report.efficiency["env"] == env, "threshold"] if len(report.efficiency) else []
    if len(threshold):
        axis.axhline(threshold.iloc[0], color="0.5", ls="--", lw=1, label="threshold")
    axis.set(xlabel="env steps", ylabel="mean eval return", title=f"{env}: mean over seeds, {config.confidence:.0%} CI")
    if axis.get_legend_handles_labels()[0]:
        axis.legend(fontsize=8)
    else:
        axis.text(0.5, 0.5, "no eval step shared by the seeds of any method", transform=axis.transAxes, ha="center")
    return figure


def plot_learning_curves(report: Report, out_dir: Path) -> dict[str, Path]:
    """Write ``curves_<env>.png`` of every env (see :func:`plot_env_curves`) into the existing ``out_dir``.

    Returns
    -------
    dict of str to Path
        The PNG of every env; names are ``curves_<env>.png`` with characters other than ``[A-Za-z0-9._-]``
        replaced by ``_``.
    """
    paths = {}
    for env, name in _figure_names(sorted(report.results["env"].unique())).items():
        paths[env] = Path(out_dir) / name
        plot_env_curves(report, env).savefig(paths[env], dpi=110)
    return paths


def _number(value: object, digits: int = 2) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "—"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return f"{float(value):.{digits}f}"


def _interval(low: float, high: float, digits: int = 2) -> str:
    return "—" if math.isnan(low) else f"[{low:.{digits}f}, {high:.{digits}f}]"


def _speed_up_text(ratio: float, relation: str) -> str:
    if relation in ("=", ">", "<"):
        return str(st.SpeedUp(ratio, relation))
    return relation


def markdown_table(rows: Sequence[dict[str, object]]) -> str:
    """A GitHub markdown table from dicts sharing their keys (the header)."""
    if not rows:
        return "_(none)_\n"
    header = list(rows[0])
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for row in rows:
        lines.append("| " + " | ".join(str(row[key]).replace("|", "\\|") for key in header) + " |")
    return "\n".join(lines) + "\n"


def render_markdown(report: Report, figures: dict[str, Path]) -> str:
    """The ``summary.md`` text: definitions, steps reached, curves, final, efficiency and aggregate tables."""
    config = report.config
    ci = f"{config.confidence:.0%} CI"
    k, fraction = config.final_evals, config.threshold_fraction
    runs_rows = []
    order = {method: index for index, method in enumerate(_method_order(report.runs["method"], config.baseline))}
    groups = report.runs.groupby(["env", "method"])
    for (env, method), group in sorted(groups, key=lambda item: (item[0][0], order[item[0][1]])):
        env_max = report.runs.loc[report.runs["env"] == env, "last_step"].max()
        short = group[group["last_step"] < env_max]
        runs_rows.append(
            {"env": env, "method": method, "n seeds": len(group), "seeds": ", ".join(map(str, sorted(group["seed"])))}
            | {"steps reached (min–max)": f"{group['last_step'].min()}–{group['last_step'].max()}"}
            | {"short runs (seed: steps)": ", ".join(f"{r.seed}: {r.last_step}" for r in short.itertuples()) or "—"}
        )
    grid_rows = [
        {
            "env": r.env,
            "common grid points": r.grid_points,
            "grid steps": "—" if pd.isna(r.first_step) else f"{int(r.first_step)}–{int(r.last_step)}",
        }
        | {"max step reached": r.max_step_reached, "grid limited by": r.limited_by}
        for r in report.grids.itertuples()
    ]
    final_rows = [
        {"env": r.env, "method": r.method, "n": r.n, "final return": _number(r.mean), ci: _interval(r.low, r.high)}
        for r in report.final.itertuples()
    ]
    efficiency_rows = [
        {
            "env": r.env,
            "method": r.method,
            "n": r.n,
            "AUC (mean return)": _number(r.auc),
            ci: _interval(r.auc_low, r.auc_high),
        }
        | {"threshold": f"{r.threshold:.2f} ({r.threshold_source})"}
        | {"steps to threshold": "not reached" if pd.isna(r.steps_to_threshold) else int(r.steps_to_threshold)}
        | {f"speed-up vs {config.baseline}": _speed_up_text(r.speed_up, r.speed_up_relation)}
        for r in report.efficiency.itertuples()
    ]
    norm_rows = [
        {"env": r.env, "low": f"{r.low:.2f}", "high": f"{r.high:.2f}", "source": r.source}
        for r in report.normalization.itertuples()
    ]
    aggregate_rows = [
        {
            "method": r.method,
            "envs": r.n_envs,
            "runs": r.n_runs,
            "IQM": _number(r.iqm, 3),
            ci: _interval(r.iqm_low, r.iqm_high, 3),
        }
        | {f"P(method > {config.baseline})": _number(r.poi, 3), f"{ci} ": _interval(r.poi_low, r.poi_high, 3)}
        for r in report.aggregate.itertuples()
    ]
    parts = [
        "# Benchmark report\n",
        "## Definitions\n",
        "- A run is (env, algo, buffer, seed); a method is algo/buffer. Every interval is a percentile bootstrap "
        f"over seeds ({config.n_resamples} resamples, seed {config.seed}); '—' marks n=1 (no interval).",
        "- Methods are compared only on each env's **common step grid**: the eval steps present in every run of "
        "that env (table below). Curves show each method over the steps all its seeds reached.",
        f"- **Final return** of a run: mean of its returns at the last {k} steps of the common grid "
        f"(its last {k} evaluations when the env's runs all finished); the table gives the mean over seeds.",
        "- **AUC**: trapezoid area under a run's return curve over the common grid divided by the grid's step span, "
        "i.e. a mean return over training; mean over seeds.",
        f"- **Threshold** per env: given with --threshold, else best − (1 − {fraction:g})·|best|, best = highest "
        f"seed-mean final return of the env's methods ({fraction:g} × best for positive returns). **Steps to "
        "threshold**: first common-grid step where the seed-mean curve is ≥ the threshold. **Speed-up**: "
        f"steps(algo/{config.baseline}) / steps(method); '>x' or '<x' is a bound when only one of them reached it.",
        "- **Normalised score**: (final − low) / (high − low) per env, low/high = min/max of per-run final returns "
        "over all methods of the env unless given with --normalize.",
        "- **IQM**: 25% trimmed mean of normalised scores of all runs of all aggregated envs; **P(method > "
        f"{config.baseline})**: Mann-Whitney U/(n·m) per env (ties count ½), averaged over envs, against the same "
        "algo's baseline. Their intervals are stratified bootstraps (seeds resampled within each env; rliable, "
        f"Agarwal et al. 2021). Backend: {st.statistics_backend()}.\n",
        "## Runs and steps reached\n",
        markdown_table(runs_rows),
        markdown_table(grid_rows),
        "## Learning curves\n",
        *[f"![{env}]({path.name})\n" for env, path in figures.items()],
        f"## Final return (mean of last {k} common-grid evals)\n",
        markdown_table(final_rows),
        "## Sample efficiency (common grid)\n",
        markdown_table(efficiency_rows),
        "## Aggregate across envs\n",
        "Each algo's methods are aggregated over the envs that have all of them: "
        + ("; ".join(f"{algo}: {', '.join(envs)}" for algo, envs in report.aggregate_envs.items()) or "none")
        + ".\n",
        markdown_table(norm_rows),
        markdown_table(aggregate_rows),
        "## Notes\n",
        "\n".join(f"- {note}" for note in report.notes) + "\n" if report.notes else "_(none)_\n",
        "Machine-readable tables: runs.csv, final_returns.csv, sample_efficiency.csv, aggregate.csv.\n",
    ]
    return "\n".join(parts)


def write_report(
    directories: Sequence[str | Path], out_dir: str | Path, config: ReportConfig | None = None
) -> tuple[str, Report]:
    """Load, compute, and write ``summary.md``, the PNGs and CSV tables into ``out_dir``.

    Parameters
    ----------
    directories : sequence of path-like
        Result directories with ``results.csv``.
    out_dir : path-like
        Output folder (created).
    config : ReportConfig, optional
        Report options.

    Returns
    -------
    tuple of (str, Report)
        The markdown summary and the computed report.
    """
    results, notes = load_results(directories)
    report = build_report(results, config, notes)
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise ResultsError(f"{out_dir} exists and is not a directory")
    out_dir.mkdir(parents=True, exist_ok=True)
    figures = plot_learning_curves(report, out_dir)
    report.runs.to_csv(out_dir / "runs.csv", index=False)
    report.final.to_csv(out_dir / "final_returns.csv", index=False)
    report.efficiency.to_csv(out_dir / "sample_efficiency.csv", index=False)
    report.aggregate.to_csv(out_dir / "aggregate.csv", index=False)
    markdown = render_markdown(report, figures)
    (out_dir / "summary.md").write_text(markdown, encoding="utf-8")
    return markdown, report
