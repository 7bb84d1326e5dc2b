"""What the runs of a report were made with, from their ``runs/<run>.json``: each method's settings, where the
runs of an env ran on different package versions, and each run's ``learning_starts`` with the warnings it calls for.

The CSV files themselves are read by :func:`sb3_fer.benchmark.schema.load_results` and
:func:`sb3_fer.benchmark.schema.load_diagnostics`.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from sb3_fer.benchmark.provenance import recorded_settings, records_settings
from sb3_fer.benchmark.results_dir import ResultsDir
from sb3_fer.benchmark.schema import RUN_KEY, ResultsError, RunLabels, load_results, summary_learning_starts
from sb3_fer.settings import differences as setting_differences

if TYPE_CHECKING:
    import numpy as np
    import pandas as pd


@dataclass(frozen=True)
class MethodSettings:
    """What one method's runs were made with: the first run's flattened settings, and how the others differ.

    ``values`` is None when the runs were written before ``sb3-fer bench`` recorded settings;
    ``conflicts`` is empty unless runs that differ were merged anyway (``--allow-mixed-settings``).
    """

    values: dict[str, object] | None
    conflicts: tuple[str, ...] = ()


def method_settings(
    directories: Sequence[str | Path], buffers: Sequence[str] | None = None, check: bool = True
) -> dict[tuple[str, str, str], MethodSettings]:
    """The settings each method (env, algo, buffer) was run with; refuses to merge runs that differ.

    Reads every ``DIR/runs/*.json`` (:data:`~sb3_fer.benchmark.schema.SUMMARY_FIELDS`) and compares each run's recorded
    settings with the first run of the same method; keys only one of two runs records are not compared.

    Raises
    ------
    ResultsError
        With ``check``: runs of one method differ in a setting, or some record their settings and others
        do not (so they cannot be shown to be the same method: ``fer`` meant the paper's method before
        0.2.0 and the window alone since). The message names the method, both runs and the differences.
    """
    first_run: dict[tuple[str, str, str], tuple[str, dict[str, object], bool]] = {}
    conflicts: dict[tuple[str, str, str], list[str]] = {}
    for directory in map(Path, directories):
        for path, summary in ResultsDir(directory).summaries():
            method = (str(summary.get("env")), str(summary.get("algo")), str(summary.get("buffer")))
            if buffers is not None and method[2] not in buffers:
                continue
            settings, recorded = recorded_settings(summary), records_settings(summary)
            if method not in first_run:
                first_run[method] = (str(path), settings, recorded)
                continue
            reference, reference_settings, reference_recorded = first_run[method]
            if recorded == reference_recorded:
                differences = setting_differences(reference_settings, settings, shared_only=True)
                problem = "were made with different settings"
            else:
                with_settings, without = (path, reference) if recorded else (reference, path)
                differences = [f"{with_settings} records its settings, {without} does not (written before they were)"]
                problem = "cannot be shown to share their settings"
            if not differences:
                continue
            if check:
                raise ResultsError(
                    f"runs of {'/'.join(method[1:])} on {method[0]} {problem}: {path} vs {reference}: "
                    f"{'; '.join(differences[:3])}. Report them separately, or pass --allow-mixed-settings to "
                    "merge them anyway"
                )
            conflicts.setdefault(method, []).extend(differences)
    return {
        method: MethodSettings(settings if recorded else None, tuple(conflicts.get(method, ())))
        for method, (_, settings, recorded) in first_run.items()
    }


def version_notes(directories: Sequence[str | Path], buffers: Sequence[str] | None = None) -> list[str]:
    """One line per env and package whose runs recorded different versions (``runs/<run>.json``'s ``versions``),
    and one per env where some runs record versions and others none.

    Versions are not settings: a report still merges such runs (a MuJoCo release can change the physics
    slightly, and a benchmark grows over machines), but says which runs ran on what, and which cannot say.
    ``buffers`` keeps the runs of those buffers only (the report's ``--buffers``).
    """
    recorded: dict[str, list[dict[str, object] | None]] = {}
    for directory in directories:
        for _, summary in ResultsDir(directory).summaries():
            if buffers is not None and summary.get("buffer") not in buffers:
                continue
            versions = summary.get("versions")
            recorded.setdefault(str(summary.get("env")), []).append(versions if isinstance(versions, dict) else None)
    notes = []
    for env, runs in sorted(recorded.items()):
        with_versions = [versions for versions in runs if versions]
        if with_versions and len(with_versions) < len(runs):
            unknown = len(runs) - len(with_versions)
            notes.append(
                f"{env}: {_runs(unknown)} of {len(runs)} {_record(unknown)} no versions (written before bench "
                "recorded them): their CPU and packages are unknown"
            )
        for package in sorted({package for versions in with_versions for package in versions}):
            what = "CPUs" if package == "cpu" else f"{package} versions"
            counts: dict[str, int] = {}
            for versions in with_versions:
                if package in versions:
                    counts[str(versions[package])] = counts.get(str(versions[package]), 0) + 1
            missing = sum(1 for versions in with_versions if package not in versions)
            listed = ", ".join(f"{version} ({_runs(count)})" for version, count in sorted(counts.items()))
            if len(counts) > 1:
                notes.append(
                    f"{env}: its runs ran on different {what}: {listed}"
                    + (f"; {_runs(missing)} {_record(missing)} none" if missing else "")
                )
            elif missing:
                notes.append(f"{env}: {_runs(missing)} {_record(missing)} no {what} (the others: {listed})")
    return notes


def _runs(count: int) -> str:
    return f"{count} run{'s' if count > 1 else ''}"


def _record(count: int) -> str:
    return "records" if count == 1 else "record"


def run_learning_starts(directories: Sequence[str | Path], runs: Iterable[tuple]) -> dict[RunLabels, int]:
    """The ``learning_starts`` of each of ``runs`` that its summary, or its method's, tells.

    A run without a summary (still in progress) takes the value its method's finished runs agree on: a
    method's runs share their settings unless merged with ``--allow-mixed-settings``. Runs whose value
    nobody records (written before bench recorded it, or with no finished run of their method) are left out.

    Parameters
    ----------
    directories : sequence of path-like
        Result directories, as given to the report.
    runs : iterable of tuple
        The runs of the report, ``(env, algo, buffer, seed)``.
    """
    recorded: dict[RunLabels, int] = {}
    for directory in map(Path, directories):
        for _, summary in ResultsDir(directory).summaries():
            value, seed = summary_learning_starts(summary), summary.get("seed")
            if value is not None and isinstance(seed, int):
                env, algo, buffer = (str(summary.get(key)) for key in RUN_KEY[:3])
                recorded.setdefault(RunLabels(env, algo, buffer, seed), value)
    by_method: dict[tuple[str, str, str], set[int]] = {}
    for key, value in recorded.items():
        by_method.setdefault(key[:3], set()).add(value)
    found = {}
    for labels in runs:
        key = RunLabels(str(labels[0]), str(labels[1]), str(labels[2]), int(labels[3]))
        if key in recorded:
            found[key] = recorded[key]
        elif len(by_method.get(key[:3], ())) == 1:
            (found[key],) = by_method[key[:3]]
    return found


def untrained_warnings(
    runs: pd.DataFrame, common_steps: Mapping[str, np.ndarray], learning_starts: Mapping[RunLabels, int]
) -> list[str]:
    """Say which runs have no evaluation after learning started, and which envs compare untrained policies.

    SB3 takes its first gradient step after ``learning_starts`` steps, so an evaluation at or before it scores
    a policy that never trained (``bench`` evaluates at the last step of every run, so only a run in
    progress, or results of other tools, end there).

    Parameters
    ----------
    runs : pd.DataFrame
        One row per run with ``env``, ``algo``, ``buffer``, ``seed``, ``method`` and ``last_step``.
    common_steps : mapping of str to np.ndarray
        The common step grid of each env.
    learning_starts : mapping of RunLabels to int
        The runs whose ``learning_starts`` is known (:func:`run_learning_starts`); the others are not checked.
    """
    warnings: list[str] = []
    untrained_at_grid_end: dict[str, int] = {}
    for run in runs.itertuples(index=False):
        starts = learning_starts.get(RunLabels(str(run.env), str(run.algo), str(run.buffer), int(run.seed)))
        if starts is None:
            continue
        if run.last_step <= starts:
            warnings.append(
                f"{run.env} {run.method} seed {run.seed} has no evaluation after learning started: its last is "
                f"at step {run.last_step}, at or before learning_starts {starts}, so its returns are the untrained "
                "policy's (a run in progress?)"
            )
        grid = common_steps.get(str(run.env))
        if grid is not None and len(grid) and grid[-1] <= starts:
            untrained_at_grid_end[run.env] = untrained_at_grid_end.get(run.env, 0) + 1
    for env, count in untrained_at_grid_end.items():
        warnings.append(
            f"{env}: its common grid ends at step {common_steps[env][-1]}, at or before learning_starts of {count} "
            f"of its {int((runs['env'] == env).sum())} runs, so their final returns and AUC are the untrained "
            "policies' (--finished-only leaves out runs in progress)"
        )
    return warnings


def load_design(
    directories: Sequence[str | Path], algo: str, buffers: Sequence[str], envs: Sequence[str], seeds: Sequence[int]
) -> pd.DataFrame:
    """The finished runs of one design, every (env, buffer, seed) of it, for a reading that needs them all.

    Reads the directories' finished runs (:func:`~sb3_fer.benchmark.schema.load_results`), refuses runs of one
    method made with different settings (:func:`method_settings`), and keeps ``algo``'s rows of the design.

    Raises
    ------
    ResultsError
        Runs of one method differ in their settings, or some (env, buffer, seed) of the design has no finished
        run; the message names every missing one, as in progress (rows but no ``runs/<run>.json``) or as not
        in these directories (never started, or a name mistyped), so that no reading is made of part of its
        design.
    """
    # Two reads, not one filtered by run id: "finished" is per directory, so a run finished in one
    # directory never takes the rows of an unfinished copy of it in another.
    every, _ = load_results(directories)
    finished, _ = load_results(directories, finished_only=True)
    method_settings(directories, buffers, check=True)

    def runs(frame: pd.DataFrame) -> set[tuple[str, str, int]]:
        ours = frame[frame["algo"] == algo]
        return set(ours[["env", "buffer", "seed"]].drop_duplicates().itertuples(index=False, name=None))

    done, started = runs(finished), runs(every)
    design = list(itertools.product(envs, buffers, seeds))
    in_progress = [f"{e} {b} seed {s}" for e, b, s in design if (e, b, s) in started - done]
    absent = [f"{e} {b} seed {s}" for e, b, s in design if (e, b, s) not in started]
    if in_progress or absent:
        parts = [f"in progress: {'; '.join(in_progress)}"] * bool(in_progress)
        parts += [f"not in these directories: {'; '.join(absent)}"] * bool(absent)
        where = ", ".join(map(str, directories))
        raise ResultsError(
            f"{where}: {len(in_progress) + len(absent)} {algo} runs of the design not finished ({'; '.join(parts)})"
        )
    return finished[
        (finished["algo"] == algo)
        & finished["buffer"].isin(buffers)
        & finished["env"].isin(envs)
        & finished["seed"].isin(seeds)
    ].reset_index(drop=True)
