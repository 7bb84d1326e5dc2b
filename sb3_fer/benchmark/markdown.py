"""Markdown rendering of a benchmark report: ``summary.md`` with definitions, tables, curves and notes.

:func:`render_markdown` formats the tables of a :class:`~sb3_fer.benchmark.report.Report` (numbers, bootstrap
intervals and speed-ups as text, '—' where a value or interval is missing) and links the curve PNGs;
:func:`markdown_table` is the GitHub table writer it uses.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, SupportsFloat

import numpy as np
import pandas as pd

from sb3_fer.benchmark import efficiency as eff
from sb3_fer.benchmark import statistics as st
from sb3_fer.benchmark.efficiency import NO_GAIN_TOLERANCE
from sb3_fer.benchmark.report import method_order

if TYPE_CHECKING:
    from sb3_fer.benchmark.report import Report
    from sb3_fer.benchmark.results import MethodSettings


def _number(value: SupportsFloat | None, digits: int = 2) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "—"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return f"{float(value):.{digits}f}"


def _interval(low: float, high: float, digits: int = 2) -> str:
    return "—" if math.isnan(low) else f"[{low:.{digits}f}, {high:.{digits}f}]"


def _speed_up_text(ratio: float, relation: str) -> str:
    if relation in ("=", ">", "<"):
        return str(eff.SpeedUp(ratio, relation))
    return relation


def _collapsed_text(collapsed: int, no_gain: int, n: int) -> str:
    return f"{collapsed}/{n}" + (f" ({no_gain} no gain)" if no_gain else "")


def markdown_table(rows: Sequence[dict[str, object]]) -> str:
    """A GitHub markdown table from dicts sharing their keys (the header)."""
    if not rows:
        return "_(none)_\n"
    header = list(rows[0])
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for row in rows:
        lines.append("| " + " | ".join(str(row[key]).replace("|", "\\|") for key in header) + " |")
    return "\n".join(lines) + "\n"


# Shown for every method even when all of an env's methods agree on them: what a buffer name meant, and
# the command-line overrides that make a method differ from its name (shown when any run had some).
_ALWAYS_SHOWN = ("hyperparameters.replay_buffer_kwargs", "params")
_SETTINGS_LEGEND = (
    "What each method's runs recorded (`runs/*.json`): its sb3_fer version, its buffer arguments, its `-params` "
    "overrides (`params`, when any run had some) and the settings in which the env's methods differ; '—': not "
    "set (for hyperparameters: its version's "
    "default). A buffer name can mean different methods in different versions (`fer` is the paper's method "
    "before 0.2.0, the window alone since).\n"
)


def settings_tables(settings: Mapping[tuple[str, str, str], MethodSettings], baseline: str) -> str:
    """One table per env: each method's sb3_fer version, buffer arguments and the settings its methods differ in.

    ``settings`` comes from :func:`sb3_fer.benchmark.results.method_settings`. A buffer name's meaning can
    change between versions (``fer`` is the paper's method before 0.2.0 and the window alone since), so
    the table shows what each method ran; runs merged despite differing settings are named.
    """
    parts = []
    for env in sorted({method[0] for method in settings}):
        methods = {f"{algo}/{buffer}": settings[(e, algo, buffer)] for e, algo, buffer in settings if e == env}
        recorded = [entry.values for entry in methods.values() if entry.values is not None]
        keys = sorted(
            key
            for key in {key for values in recorded for key in values} - {"sb3_fer_version"}
            if key in _ALWAYS_SHOWN or len({repr(values.get(key)) for values in recorded}) > 1
        )
        merged = any(entry.conflicts for entry in methods.values())
        rows = []
        for method in method_order(list(methods), baseline):
            entry = methods[method]
            values = entry.values or {}
            version = "not recorded (older run)" if entry.values is None else values.get("sb3_fer_version", "—")
            row: dict[str, object] = {"env": env, "method": method, "sb3_fer": version}
            row |= {key.removeprefix("hyperparameters."): values.get(key, "—") for key in keys}
            if merged:
                row["merged despite"] = "; ".join(entry.conflicts) or "—"
            rows.append(row)
        parts.append(markdown_table(rows))
    return "\n".join(parts)


def render_markdown(
    report: Report,
    figures: dict[str, Path],
    settings: Mapping[tuple[str, str, str], MethodSettings] | None = None,
) -> str:
    """The ``summary.md`` text: definitions, steps reached, settings, curves, final, efficiency and aggregate tables.

    ``settings`` (from :func:`sb3_fer.benchmark.results.method_settings`) adds the table of what each
    method ran with; without it the section is left out.
    """
    config = report.config
    ci = f"{config.confidence:.0%} CI"
    k, fraction = config.final_evals, config.threshold_fraction
    runs_rows = []
    order = {method: index for index, method in enumerate(method_order(report.runs["method"], config.baseline))}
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
        | {"per-seed finals": r.per_seed, "collapsed runs": _collapsed_text(r.collapsed, r.no_gain, r.n)}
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
        | {f"{ci} ": _interval(r.speed_up_low, r.speed_up_high)}
        for r in report.efficiency.itertuples()
    ]
    pairwise_rows = [
        {"env": r.env, "method": r.method, "seed pairs won": f"{r.pairs_won:g} / {r.pairs}", "P": _number(r.P, 3)}
        | {f"p (above {config.baseline})": _number(r.p_above, 3), f"p (below {config.baseline})": _number(r.p_below, 3)}
        | {"test": r.test}
        for r in report.pairwise.itertuples()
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
        *(
            ["## Warnings\n", "\n".join(f"- **{warning}**" for warning in report.warnings) + "\n"]
            if report.warnings
            else []
        ),
        "## Definitions\n",
        "- A run is (env, algo, buffer, seed); a method is algo/buffer. Every interval is a percentile bootstrap "
        f"over seeds ({config.n_resamples} resamples, seed {config.seed}); '—' marks n=1 (no interval).",
        "- Methods are compared only on each env's **common step grid**: the eval steps present in every run of "
        "that env (table below). Curves show each method over the steps all its seeds reached.",
        f"- **Collapse**: a run collapses when its final return gives back more than "
        f"{1 - config.collapse_fraction:.0%} of its gain: final < peak − (1 − {config.collapse_fraction:g}) × "
        f"(peak − first), peak = its best mean of {k} consecutive evaluations (smoothed as the final return is, so "
        "a run still rising is not flagged), first = its evaluation before training. A run whose peak "
        f"is within {NO_GAIN_TOLERANCE:.0%} of its return range (max − min) of its first evaluation gained nothing "
        "to give back: it is counted as 'no gain', not collapsed.\n"
        f"- **Final return** of a run: mean of its returns at the last {k} steps of the common grid "
        f"(its last {k} evaluations when the env's runs all finished); the table gives the mean over seeds.",
        "- **AUC**: trapezoid area under a run's return curve over the common grid divided by the grid's step span, "
        "i.e. a mean return over training; mean over seeds.",
        f"- **Threshold** per env: given with --threshold, else best − (1 − {fraction:g})·|best|, best = highest "
        f"seed-mean final return of the env's methods ({fraction:g} × best for positive returns). **Steps to "
        "threshold**: first common-grid step where the seed-mean curve is ≥ the threshold, counted from its first "
        "value below it (a curve that starts above it is the untrained policy's score). **Speed-up**: "
        f"steps(algo/{config.baseline}) / steps(method); '>x' or '<x' is a bound when only one of them reached it. "
        "Its interval resamples each method's seeds apart and counts a resampled mean curve that does not reach "
        "the threshold as reaching it at the grid's last step, so it understates, never overstates, a speed-up "
        "or slow-down that the budget cuts off.",
        "- **Normalised score**: (final − low) / (high − low) per env, low/high = min/max of per-run final returns "
        "over all methods of the env unless given with --normalize.",
        "- **IQM**: 25% trimmed mean of normalised scores of all runs of all aggregated envs; **P(method > "
        f"{config.baseline})**: Mann-Whitney U/(n·m) per env (ties count ½), averaged over envs, against the same "
        "algo's baseline. Their intervals are stratified bootstraps (seeds resampled within each env; rliable, "
        f"Agarwal et al. 2021). Backend: {st.statistics_backend()}.\n",
        "## Runs and steps reached\n",
        markdown_table(runs_rows),
        markdown_table(grid_rows),
        *(
            ["## Settings of each method\n", _SETTINGS_LEGEND, settings_tables(settings, config.baseline)]
            if settings
            else []
        ),
        "## Learning curves\n",
        *[f"![{env}]({path.name})\n" for env, path in figures.items()],
        f"## Final return (mean of last {k} common-grid evals)\n",
        markdown_table(final_rows),
        "## Sample efficiency (common grid)\n",
        markdown_table(efficiency_rows),
        f"## Per-env comparison with {config.baseline} (final return)\n",
        f"Seed pairs (method seed, {config.baseline} seed) the method wins on its env (ties count ½), P = won / "
        "pairs, and the one-sided Mann-Whitney p-values of 'method above' and 'method below' the baseline "
        "(exact, ties included, up to 200,000 splits of the pooled finals). n seeds against m allow p = "
        "1 / C(n + m, n) at best: 0.05 for 3 against 3.\n",
        markdown_table(pairwise_rows) if pairwise_rows else "_(no method has a baseline on its env)_\n",
        "## Aggregate across envs\n",
        "Each algo's methods are aggregated over the envs that have all of them: "
        + ("; ".join(f"{algo}: {', '.join(envs)}" for algo, envs in report.aggregate_envs.items()) or "none")
        + ".\n",
        markdown_table(norm_rows),
        markdown_table(aggregate_rows),
        "## Notes\n",
        "\n".join(f"- {note}" for note in report.notes) + "\n" if report.notes else "_(none)_\n",
        "Machine-readable tables: runs.csv, final_returns.csv, sample_efficiency.csv, pairwise.csv, aggregate.csv.\n",
    ]
    return "\n".join(parts)
