"""Training-diagnostics figures of a benchmark report: the window and the KL beside the learning curve.

``sb3-fer bench`` writes ``diagnostics.csv`` (one row per evaluation and logger scalar, the scalar averaged over
the steps since the previous evaluation), which :func:`sb3_fer.benchmark.schema.load_diagnostics` reads.
:func:`plot_env_diagnostics` draws one env: the seed-mean return on top, then one panel per scalar with the
seed-mean per method and the range over seeds as a band.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, cast

import pandas as pd

if TYPE_CHECKING:
    from matplotlib.figure import Figure

# Panels drawn on a log axis: quantities that span orders of magnitude and are > 0.
_LOG_SCALE = {"fer/kl_mean", "fer/kl_median", "train/ent_coef", "probe/critic_loss_recent", "probe/critic_loss_old"}
_PANELS = ("fer/sigma_over_n", "fer/kl_median", "fer/kl_mean", "fer/kl_clamped_fraction", "fer/log_std_mean",
           "train/ent_coef",
           # bench --critic-probe (sb3_fer.diagnostics.critic_probe), at each evaluation
           "probe/q_bias_relative", "probe/critic_loss_recent", "probe/critic_loss_old", "probe/age",
           "probe/saturation")  # fmt: skip


def plot_env_diagnostics(results: pd.DataFrame, diagnostics: pd.DataFrame, env: str, methods: Sequence[str]) -> Figure:
    """One env's figure: return, then ``fer/sigma_over_n``, the KL statistics, ``log_std`` and ``ent_coef``.

    Parameters
    ----------
    results : pd.DataFrame
        Evaluation rows with a ``method`` column (``algo/buffer``).
    diagnostics : pd.DataFrame
        Rows of ``diagnostics.csv``.
    env : str
        Env id.
    methods : sequence of str
        Methods in legend order.
    """
    from matplotlib import colormaps
    from matplotlib.colors import ListedColormap
    from matplotlib.figure import Figure

    diagnostics = diagnostics[diagnostics["env"] == env].assign(
        method=lambda frame: frame["algo"] + "/" + frame["buffer"]
    )
    panels = ["return", *(key for key in _PANELS if key in set(diagnostics["name"]))]
    # tab10 is a ListedColormap, whose colors are a tuple of RGB triples.
    palette = cast(ListedColormap, colormaps["tab10"])
    colors = cast("Sequence[tuple[float, float, float]]", palette.colors)
    figure = Figure(figsize=(11, 2.6 * ((len(panels) + 1) // 2)), layout="tight")
    axes = figure.subplots((len(panels) + 1) // 2, 2, squeeze=False).ravel()
    env_results = results[results["env"] == env].rename(columns={"return": "value"})
    for axis, panel in zip(axes, panels):
        frame = env_results if panel == "return" else diagnostics[diagnostics["name"] == panel]
        for index, method in enumerate(methods):
            rows = frame[frame["method"] == method]
            if rows.empty:
                continue
            by_step = rows.groupby("step")["value"]
            mean, low, high = by_step.mean(), by_step.min(), by_step.max()
            color = colors[index % len(colors)]
            axis.plot(mean.index, mean.to_numpy(), color=color, lw=1.4, label=method)
            axis.fill_between(mean.index, low.to_numpy(), high.to_numpy(), color=color, alpha=0.15, lw=0)
        if panel in _LOG_SCALE and (frame["value"] > 0).all() and len(frame):
            axis.set_yscale("log")
        axis.set(title=panel if panel != "return" else f"{env}: eval return", xlabel="env steps")
    for axis in axes[len(panels) :]:
        axis.set_visible(False)
    axes[0].legend(fontsize=7)
    figure.suptitle("seed mean per method; band: min-max over seeds (scalars: mean since the previous eval)")
    return figure


def plot_diagnostics(
    results: pd.DataFrame, diagnostics: pd.DataFrame, methods: Sequence[str], out_dir: Path
) -> dict[str, Path]:
    """Write ``diagnostics_<env>.png`` for every env that has diagnostics rows."""
    paths = {}
    for env in sorted(set(diagnostics["env"])):
        paths[env] = Path(out_dir) / f"diagnostics_{re.sub(r'[^A-Za-z0-9._-]+', '_', env)}.png"
        plot_env_diagnostics(results, diagnostics, env, methods).savefig(paths[env], dpi=100)
    return paths
