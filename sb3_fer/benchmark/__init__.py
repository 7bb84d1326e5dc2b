"""Benchmark harness: ``runner`` (``sb3-fer bench``) writes ``results.csv``, ``report`` (``sb3-fer report``) reads it.

The report names below are imported on first use, so ``import sb3_fer.benchmark.runner`` does not pull in
pandas, scipy or matplotlib.
"""

from __future__ import annotations

import importlib
from typing import Any

_REPORT_NAMES = (
    "RESULT_COLUMNS",
    "Report",
    "ReportConfig",
    "ResultsError",
    "build_report",
    "load_results",
    "plot_env_curves",
    "plot_learning_curves",
    "render_markdown",
    "write_report",
)

__all__ = list(_REPORT_NAMES)


def __getattr__(name: str) -> Any:
    if name in _REPORT_NAMES:
        return getattr(importlib.import_module("sb3_fer.benchmark.report"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
