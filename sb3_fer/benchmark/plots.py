"""Learning-curve figures of a benchmark report: one PNG per env with seed-mean returns and bootstrap bands.

:func:`plot_env_curves` builds the figure of one env without pyplot (no backend or global state);
:func:`plot_learning_curves` saves every env's figure as ``curves_<env>.png``. Matplotlib is imported on first
use, so importing this module stays cheap.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, cast

import numpy as np

from sb3_fer.benchmark import statistics as st
from sb3_fer.benchmark.report import method_order

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from sb3_fer.benchmark.report import Report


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
    from matplotlib.colors import ListedColormap
    from matplotlib.figure import Figure

    config, results = report.config, report.results
    methods = method_order(results["method"], config.baseline)
    # tab10 and tab20 are ListedColormaps, whose colors are a tuple of RGB triples.
    palette = cast(ListedColormap, colormaps["tab10" if len(methods) <= 10 else "tab20"])
    colors = cast("Sequence[tuple[float, float, float]]", palette.colors)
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
    if len(report.efficiency):
        threshold = report.efficiency.loc[report.efficiency["env"] == env, "threshold"]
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
