"""Writing a benchmark report to disk: ``summary.md``, ``curves_<env>.png``, ``diagnostics_<env>.png``, CSV tables.

:func:`write_report` chains the steps of ``sb3-fer report``: load and deduplicate the ``results.csv`` files
(:mod:`sb3_fer.benchmark.schema`) and read what the runs were made with (:mod:`sb3_fer.benchmark.results`),
compute the tables (:mod:`sb3_fer.benchmark.report`), draw the curves
(:mod:`sb3_fer.benchmark.plots`) and, where the directories have ``diagnostics.csv``, the training
diagnostics (:mod:`sb3_fer.benchmark.diagnostics_plots`), render the markdown
(:mod:`sb3_fer.benchmark.markdown`) and write them all into one output folder.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from sb3_fer.benchmark.diagnostics_plots import plot_diagnostics
from sb3_fer.benchmark.markdown import render_markdown
from sb3_fer.benchmark.plots import plot_learning_curves
from sb3_fer.benchmark.report import Report, ReportConfig, build_report, method_order
from sb3_fer.benchmark.results import method_settings, run_learning_starts, version_notes
from sb3_fer.benchmark.schema import RUN_KEY, ResultsError, load_diagnostics, load_results


def annealed_beta_notes(diagnostics: pd.DataFrame, max_step: int) -> list[str]:
    """A note for each method whose PER ``beta`` anneals over runs that go past ``max_step``: beta reaches 1
    at a run's own ``n_timesteps``, so such a run cut at ``max_step`` is not a run of ``max_step`` steps."""
    if diagnostics.empty:
        return []
    beta = diagnostics[diagnostics["name"] == "per/beta"]
    return [
        f"{env} {algo}/{buffer}: PER's beta anneals to 1 over each run's whole length, so up to step "
        f"{max_step} it is lower than in runs of {max_step} steps: these are not {max_step}-step runs"
        for (env, algo, buffer), rows in beta.groupby(["env", "algo", "buffer"], sort=True)
        if rows["step"].max() > max_step and rows["value"].nunique() > 1
    ]


def write_report(
    directories: Sequence[str | Path],
    out_dir: str | Path,
    config: ReportConfig | None = None,
    allow_mixed_settings: bool = False,
    buffers: Sequence[str] | None = None,
    finished_only: bool = False,
    max_step: int | None = None,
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
    allow_mixed_settings : bool
        Merge runs of one method made with different settings instead of refusing.
    buffers : sequence of str, optional
        Report only these buffers (or variants); default all.
    finished_only : bool
        Leave out runs still in progress (no ``runs/<run>.json`` yet).
    max_step : int, optional
        Report the evaluations (and training diagnostics) at steps up to ``max_step`` only: the runs as
        they stood at that budget (a 300k grid read at 100k).

    Returns
    -------
    tuple of (str, Report)
        The markdown summary and the computed report, with the files written in ``Report.files``.
    """
    results, notes = load_results(directories, finished_only)
    diagnostics = load_diagnostics(directories)
    if max_step is not None:
        if not (results["step"] <= max_step).any():
            raise ResultsError(f"--max-step {max_step}: no evaluation at or before that step")
        results = results[results["step"] <= max_step].reset_index(drop=True)
        notes.append(f"evaluations up to step {max_step} only (--max-step)")
        notes.extend(annealed_beta_notes(diagnostics, max_step))
    if buffers is not None:
        missing = sorted(set(buffers) - set(results["buffer"]))
        if missing:
            raise ResultsError(f"no runs of buffer {missing[0]!r} in {', '.join(map(str, directories))}")
        results = results[results["buffer"].isin(buffers)].reset_index(drop=True)
        notes.append(f"kept the buffers {', '.join(buffers)}")
    settings = method_settings(directories, buffers, check=not allow_mixed_settings)
    notes.extend(version_notes(directories, buffers))
    run_keys = results[list(RUN_KEY)].drop_duplicates().itertuples(index=False, name=None)
    report = build_report(results, config, notes, run_learning_starts(directories, run_keys))
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise ResultsError(f"{out_dir} exists and is not a directory")
    out_dir.mkdir(parents=True, exist_ok=True)
    figures = plot_learning_curves(report, out_dir)
    report.files.extend(figures.values())
    tables = {
        "runs.csv": report.runs,
        "final_returns.csv": report.final,
        "sample_efficiency.csv": report.efficiency,
        "aggregate.csv": report.aggregate,
        "pairwise.csv": report.pairwise,
    }
    for name, table in tables.items():
        table.to_csv(out_dir / name, index=False)
        report.files.append(out_dir / name)
    markdown = render_markdown(report, figures, settings)
    if max_step is not None and not diagnostics.empty:
        diagnostics = diagnostics[diagnostics["step"] <= max_step]
    methods = method_order(report.results["method"], report.config.baseline)
    diagnostic_figures = plot_diagnostics(report.results, diagnostics, methods, out_dir)
    report.files.extend(diagnostic_figures.values())
    if diagnostic_figures:
        markdown += "\n## Training diagnostics\n\n" + "".join(
            f"![{env} diagnostics]({path.name})\n\n" for env, path in diagnostic_figures.items()
        )
    (out_dir / "summary.md").write_text(markdown, encoding="utf-8")
    report.files.append(out_dir / "summary.md")
    return markdown, report
