"""Benchmark harness: ``runner`` (``sb3-fer bench``) writes ``results.csv``; ``sb3-fer report`` reads it.

``schema`` defines the files of a results directory for both sides (columns, run ids, summaries) and loads
the CSV files; ``results_dir`` is the directory itself (paths, lock, rows, summaries, checkpoints, status).
The report side: ``results`` reads what the runs were made with, ``statistics`` (intervals, IQM,
P(improvement)) and ``efficiency`` (AUC, steps to threshold, speed-up) hold the metrics, ``report``
computes the tables, ``plots`` draws the learning curves, ``markdown`` renders ``summary.md`` and
``writer`` writes everything.

The report names below are imported on first use, so ``import sb3_fer.benchmark.runner`` does not pull in
pandas, scipy or matplotlib.
"""

from __future__ import annotations

import importlib
from typing import Any

_REPORT_NAMES = {
    "RESULT_COLUMNS": "schema",
    "ResultsError": "schema",
    "load_results": "schema",
    "Report": "report",
    "ReportConfig": "report_config",
    "build_report": "report",
    "plot_env_curves": "plots",
    "plot_learning_curves": "plots",
    "render_markdown": "markdown",
    "write_report": "writer",
}

__all__ = sorted(_REPORT_NAMES)


def __getattr__(name: str) -> Any:
    if name in _REPORT_NAMES:
        return getattr(importlib.import_module(f"sb3_fer.benchmark.{_REPORT_NAMES[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
