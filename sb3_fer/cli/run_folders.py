"""rl_zoo3's run layout for ``sb3-fer train``: where a run's files live, and which unfinished run resumes.

A run is ``<log>/<algo>/<env>_<n>/`` (rl_zoo3's numbering), holding ``<env>.zip`` once finished and
``checkpoints/`` while not; ``config.yml``, ``args.yml`` and ``vecnormalize.pkl`` are in ``<env>_<n>/<env>/``,
the only place ``rl_zoo3.enjoy`` reads them. A command resumes the newest run of its own flags that has a
checkpoint and no final model.

With ``--checkpoint-dir CKPT``, a run's checkpoints are ``CKPT/<algo>/<env>_<n>/`` instead, beside a copy
of its ``args.yml``: a rerun finds the run there even when ``<log>`` was lost, and writes its folder anew.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path
from typing import Any

import yaml


def env_name(env_id: str) -> str:
    """The env id as rl_zoo3 names files and folders after it (``ALE/Pong-v5`` -> ``ALE-Pong-v5``)."""
    return env_id.replace("/", "-")


def params_dir(run_dir: Path, env_id: str) -> Path:
    """Where a run keeps config.yml, args.yml and vecnormalize.pkl: ``<run>/<env>/``, as rl_zoo3 does.

    rl_zoo3's ``enjoy`` and ``--trained-agent`` read them only there: with vecnormalize.pkl elsewhere,
    enjoy replays a ``normalize: true`` model on raw observations without a word.
    """
    return run_dir / env_name(env_id)


def numbered_runs(root: Path, env_id: str) -> list[tuple[int, Path]]:
    """The run folders ``root/<env>_<n>`` (rl_zoo3's numbering) as ``(n, path)``, newest first."""
    name = env_name(env_id)
    pattern = re.compile(rf"{re.escape(name)}_(\d+)")
    return sorted(
        ((int(m.group(1)), p) for p in root.glob(f"{name}_*") if (m := pattern.fullmatch(p.name))), reverse=True
    )


def new_run_dir(root: Path, env_id: str, checkpoint_root: Path | None = None) -> Path:
    """``root/<env>_<n>`` with ``n`` one more than the largest existing one (rl_zoo3's numbering), in
    ``root`` and in ``checkpoint_root`` (whose folders may outlive ``root``'s)."""
    name = env_name(env_id)
    taken = [n for folder in (root, checkpoint_root) if folder is not None for n, _ in numbered_runs(folder, env_id)]
    number = max(taken, default=0) + 1
    root.mkdir(parents=True, exist_ok=True)
    while True:  # another `train` may take the same number between our glob and mkdir
        try:
            (root / f"{name}_{number}").mkdir()
            return root / f"{name}_{number}"
        except FileExistsError:
            number += 1


def run_checkpoints(run_dir: Path, checkpoint_root: Path | None = None) -> Path:
    """Where the run ``run_dir`` keeps its checkpoints: ``<run>/checkpoints``, or ``checkpoint_root/<run name>``."""
    return run_dir / "checkpoints" if checkpoint_root is None else checkpoint_root / run_dir.name


# Flags that do not change what a run computes: a rerun that differs only in them still resumes it.
_NOT_SETTINGS = ("func", "checkpoint_freq", "checkpoint_dir", "no_progress_bar", "verbose")


def run_settings(args: argparse.Namespace) -> dict[str, Any]:
    """The flags of a ``train`` command as args.yml records them (JSON/YAML-safe).

    ``env_kwargs`` is always None (``train`` has no ``--env-kwargs``): ``rl_zoo3.enjoy`` reads the key
    from args.yml and fails without it.
    """
    settings = {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items() if k != "func"}
    return {**settings, "env_kwargs": None}


def find_unfinished_run(
    root: Path,
    env_id: str,
    settings: dict[str, Any],
    config: dict[str, Any] | None = None,
    checkpoint_root: Path | None = None,
) -> Path | None:
    """The newest ``root/<env>_<n>`` run of the same flags that has a checkpoint and no final model.

    The flags are those its ``<env>/args.yml`` records (or, with ``checkpoint_root``, the copy beside its
    checkpoints: the run folder need not exist). With ``config`` (the resolved hyperparameters,
    JSON-like), a run whose checkpoint was made with another (the hyperparameter file changed since) is
    passed over: it cannot resume. So is, with a note, a run in the layout of sb3-fer 0.2.0 and before
    (args.yml in the run folder itself).
    """
    from sb3_fer.checkpoint import latest_checkpoint, read_manifest

    name = env_name(env_id)
    wanted = {k: v for k, v in settings.items() if k not in _NOT_SETTINGS}
    folders = root if checkpoint_root is None else checkpoint_root
    for _, folder in numbered_runs(folders, env_id):
        run_dir = root / folder.name
        checkpoints = run_checkpoints(run_dir, checkpoint_root)
        checkpoint = latest_checkpoint(checkpoints)
        if (run_dir / f"{name}.zip").exists() or checkpoint is None:
            continue
        args_file = params_dir(run_dir, env_id) / "args.yml"
        if checkpoint_root is not None and not args_file.exists():
            args_file = checkpoints / "args.yml"
        if not args_file.exists() and (run_dir / "args.yml").exists():
            print(
                f"sb3-fer train: not resuming {run_dir}: it has the run-folder layout of sb3-fer 0.2.0 "
                f"(args.yml in it, not in {name}/)",
                file=sys.stderr,
            )
            continue
        try:
            recorded = yaml.safe_load(args_file.read_text()) or {}
        except (OSError, yaml.YAMLError):
            continue
        if {k: v for k, v in recorded.items() if k not in _NOT_SETTINGS} != wanted:
            continue
        if config is not None and read_manifest(checkpoint)["metadata"].get("settings") != config:
            print(f"sb3-fer train: not resuming {run_dir}: its checkpoint has other hyperparameters", file=sys.stderr)
            continue
        return run_dir
    return None
