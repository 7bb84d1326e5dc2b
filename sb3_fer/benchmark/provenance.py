"""Provenance of benchmark runs: the settings a run's JSON records, and the versions it ran on.

A finished run of ``sb3-fer bench`` records ``settings`` (``ResolvedRun.settings``: resolved hyperparameters,
``n_timesteps``, ``eval_freq``, ``eval_episodes``, sb3_fer version). ``ResultsDir.check_settings``
(``sb3_fer.benchmark.results_dir``) compares them with what a rerun asks for, and
``sb3_fer.benchmark.results.method_settings`` across the runs of one method that a report merges. Runs
written before settings were recorded give what they have; keys only one side records are not compared.
A run also records the versions it ran on (``package_versions``): not compared, but a report notes where
they differ (``sb3_fer.benchmark.results.version_notes``).
"""

from __future__ import annotations

import platform
from importlib import metadata
from pathlib import Path

from sb3_fer.settings import flatten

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
