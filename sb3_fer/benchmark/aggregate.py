"""Aggregates of the benchmark report over envs: normalised scores, IQM and probability of improvement.

Scores are min-max normalised per env over all runs' final returns (or ``--normalize``). An algo's methods are
aggregated over the envs that have every one of them, with seeds resampled within each env (stratified
bootstrap, :mod:`sb3_fer.benchmark.statistics`).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from sb3_fer.benchmark import statistics as st


def aggregate_scores(
    runs: pd.DataFrame,
    envs: list[str],
    methods: list[str],
    common_steps: dict[str, np.ndarray],
    normalize: dict[str, tuple[float, float]],
    baseline: str,
    boot: st.BootstrapKwargs,
    notes: list[str],
) -> tuple[pd.DataFrame, pd.DataFrame, dict[str, list[str]]]:
    """Normalise final returns per env (adds ``score`` to ``runs``) and compute IQM and probability of improvement.

    Parameters
    ----------
    runs : pd.DataFrame
        One row per run with ``env``, ``method`` and ``final``; gains a ``score`` column.
    envs : list of str
        Env ids of the report.
    methods : list of str
        ``algo/buffer`` names in report order.
    common_steps : dict of str to np.ndarray
        Common step grid per env; an env without one is left out.
    normalize : dict of str to (float, float)
        Explicit ``(low, high)`` per env; others use the min and max of their runs' finals.
    baseline : str
        Buffer of the probability-of-improvement baseline within each algo.
    boot : BootstrapKwargs
        Bootstrap options of every interval.
    notes : list of str
        Appended to with what was left out and why.

    Returns
    -------
    normalization, aggregate : pd.DataFrame
        ``(low, high)`` per env, and IQM and P(improvement) with intervals per method.
    aggregate_envs : dict of str to list of str
        Envs aggregated per algo.
    """
    runs["score"] = math.nan
    norm_rows, usable = [], []
    for env in envs:
        finals = runs.loc[runs["env"] == env, "final"]
        if len(common_steps[env]) == 0:
            continue
        low, high = normalize.get(env, (float(finals.min()), float(finals.max())))
        source = "given" if env in normalize else "min/max of run finals"
        norm_rows.append({"env": env, "low": low, "high": high, "source": source})
        if not high > low:
            notes.append(f"{env}: every run has the same final return, so it has no normalised score")
            continue
        runs.loc[finals.index, "score"] = (finals - low) / (high - low)
        usable.append(env)
    rows, aggregate_envs = [], {}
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
            base = f"{algo}/{baseline}"
            poi = st.Estimate(math.nan, math.nan, math.nan)
            if method != base and base in wanted:
                poi = st.improvement_estimate(scores(method), scores(base), **boot)
            if math.isnan(iqm.low):
                notes.append(f"{method}: an aggregated env has a single seed, so IQM/P(improvement) get no interval")
            rows.append(
                {"method": method, "n_envs": len(algo_envs), "n_runs": sum(s.size for s in scores(method))}
                | {"iqm": iqm.value, "iqm_low": iqm.low, "iqm_high": iqm.high, "baseline": base}
                | {"poi": poi.value, "poi_low": poi.low, "poi_high": poi.high}
            )
    return pd.DataFrame(norm_rows), pd.DataFrame(rows), aggregate_envs
