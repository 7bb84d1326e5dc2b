"""Provenance of benchmark runs: the settings a run's JSON records, and the check that reuses only equal ones.

A finished run of ``sb3-fer bench`` records ``settings`` (``ResolvedRun.settings``: resolved hyperparameters,
``n_timesteps``, ``eval_freq``, ``eval_episodes``, sb3_fer version). ``check_finished_settings`` compares
them with what a rerun asks for, and ``sb3_fer.benchmark.results.method_settings`` across the
runs of one method that a report merges. Runs written before settings were recorded give what they
have; keys only one side records are not compared. It also records the versions it ran on
(``package_versions``): not compared, but a report notes where they differ
(``sb3_fer.benchmark.results.version_notes``).
"""

from __future__ import annotations

import json
import platform
import shutil
from collections.abc import Iterable
from importlib import metadata
from pathlib import Path
from typing import TYPE_CHECKING

from sb3_fer.benchmark.schema import checkpoint_dir, summary_path
from sb3_fer.settings import differences as setting_differences
from sb3_fer.settings import flatten

if TYPE_CHECKING:
    from sb3_fer.benchmark.spec import ResolvedRun


RECORDED_DISTRIBUTIONS = ("torch", "stable-baselines3", "gymnasium", "mujoco", "numpy", "highway-env", "ale-py")
"""What a run's results may depend on beside its settings; those not installed are left out."""


def cpu_model() -> str:
    """The processor's model name (Linux's ``/proc/cpuinfo``, else ``platform.processor()``), or ``"unknown"``.

    Recorded because the CPU decides a run bit for bit: the same code, seed and packages gave Hopper-v5
    SAC returns of 218.6 on an Intel Xeon and 204.2 on an AMD EPYC after 5000 updates (torch picks
    its float kernels by instruction set), while two MuJoCo releases on one machine gave equal rows.
    """
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            if key.strip() == "model name" and value.strip():
                return value.strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def package_versions() -> dict[str, str]:
    """``{"python": ..., "cpu": ..., distribution: version}`` for the :data:`RECORDED_DISTRIBUTIONS` installed."""
    versions = {"python": platform.python_version(), "cpu": cpu_model()}
    for name in RECORDED_DISTRIBUTIONS:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return versions


class SettingsMismatch(ValueError):
    """Finished runs in the output directory were made with other settings than the ones asked for."""


def records_settings(summary: dict[str, object]) -> bool:
    """Whether a run's JSON records its settings (every run written since ``sb3-fer bench`` does)."""
    return isinstance(summary.get("settings"), dict)


def recorded_settings(summary: dict[str, object]) -> dict[str, object]:
    """The settings a run's JSON records, flattened. Runs written before settings were recorded give
    what they have (``n_timesteps``, ``eval_freq``, ``eval_episodes``). A run given ``-params`` overrides
    also gives them as ``params`` (one string), so that a report can say which runs left the package's
    hyperparameters."""
    settings = summary.get("settings")
    if isinstance(settings, dict):
        flat = flatten(settings)
    else:
        flat = {key: summary[key] for key in ("n_timesteps", "eval_freq", "eval_episodes") if key in summary}
    params = summary.get("params")
    if isinstance(params, list) and params:
        flat["params"] = " ".join(map(str, params))
    return flat


def _checkpoint_settings(out_dir: Path, run_id: str, checkpoint_root: str | Path | None) -> dict[str, object] | None:
    from sb3_fer.checkpoint import latest_checkpoint, read_manifest

    # A damaged checkpoint is said by the process that trains the run, once (store.list_checkpoints).
    path = latest_checkpoint(checkpoint_dir(out_dir, run_id, checkpoint_root), warn_damaged=False)
    if path is None:
        return None
    settings = read_manifest(path)["metadata"].get("settings")
    return settings if isinstance(settings, dict) else {}


def check_finished_settings(
    runs: Iterable[ResolvedRun], out_dir: Path, discard: bool = False, checkpoint_root: str | Path | None = None
) -> list[str]:
    """Compare the finished runs and the checkpoints of ``out_dir`` (kept in ``checkpoint_root``, if
    given) with ``runs``; returns the ids of mismatched runs.

    Raises
    ------
    SettingsMismatch
        Some finished or checkpointed run was made with other settings, and ``discard`` is False. With
        ``discard``, their summaries and checkpoints are deleted instead, so that the next resume drops
        their rows and redoes them.
    """
    mismatched: dict[str, list[str]] = {}
    for run in runs:
        run_id = run.spec.run_id
        path = summary_path(out_dir, run_id)
        wanted = flatten(run.settings)
        if path.is_file():
            differences = setting_differences(recorded_settings(json.loads(path.read_text())), wanted, shared_only=True)
        elif (checkpointed := _checkpoint_settings(out_dir, run_id, checkpoint_root)) is not None:
            # A checkpoint records every setting, and resuming needs all of them equal (not only shared keys).
            differences = setting_differences(checkpointed, wanted)
        else:
            continue
        if differences:
            mismatched[run_id] = differences
    if mismatched and not discard:
        first, differences = next(iter(mismatched.items()))
        raise SettingsMismatch(
            f"{len(mismatched)} finished or checkpointed run(s) of {out_dir} were made with other settings, "
            f"e.g. {first}: {'; '.join(differences)}. Write to another -o, or pass --discard-mismatched to "
            "delete and redo them"
        )
    for run_id in mismatched:
        summary_path(out_dir, run_id).unlink(missing_ok=True)
        shutil.rmtree(checkpoint_dir(out_dir, run_id, checkpoint_root), ignore_errors=True)
    return list(mismatched)
