"""Checkpoint directories on disk: written atomically, found newest first, pruned.

Layout of a checkpoint root::

    ROOT/step-000000012000/      a complete checkpoint at 12000 env steps: its files and MANIFEST.json
    ROOT/.partial-<step>-<pid>/  a checkpoint being written; never read, removed by the next write

Invariants
----------
- A ``step-*`` directory is complete: it gets its name only after every file in it and then
  ``MANIFEST.json`` (each file's size) were written and fsynced, by one ``rename`` that is fsynced in
  ``ROOT`` too. A kill at any moment leaves the previous checkpoints and at most one ``.partial-*``
  directory, never a partial ``step-*`` one.
- A ``step-*`` directory whose files do not match its manifest (a damaged disk, a hand edit) is
  skipped, never loaded, with one warning per process however often the checkpoints are listed.
- Pruning removes old complete checkpoints only after a newer one is complete.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

MANIFEST = "MANIFEST.json"
_STEP_DIR = re.compile(r"step-(\d{12})")


def _fsync_path(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _manifest_matches(directory: Path) -> bool:
    try:
        manifest = json.loads((directory / MANIFEST).read_text())
        return all((directory / name).stat().st_size == size for name, size in manifest["files"].items())
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return False


# The damaged checkpoints this process has warned of (resolved paths).
_WARNED_DAMAGED: set[Path] = set()


def _warn_damaged(path: Path) -> None:
    """Warn once of the damaged checkpoint ``path``: a run lists its checkpoints several times (resume,
    provenance, pruning), and each listing would repeat it."""
    key = path.resolve()
    if key in _WARNED_DAMAGED:
        return
    _WARNED_DAMAGED.add(key)
    # warn_explicit at line 0: no caller's source line is echoed under the message, which says all.
    warnings.warn_explicit(
        f"skipping damaged checkpoint {path} (its files do not match {MANIFEST})",
        UserWarning,
        filename=__file__,
        lineno=0,
        module=__name__,
    )


def list_checkpoints(root: Path, warn_damaged: bool = True) -> list[tuple[int, Path]]:
    """The complete checkpoints under ``root`` as ``(step, path)``, newest first.

    A damaged one is left out, with a warning (once per process) unless not ``warn_damaged``: a bench
    planning its runs leaves the warning to the process that trains the run, so that it is said once.
    """
    found = []
    for path in Path(root).glob("step-*"):
        match = _STEP_DIR.fullmatch(path.name)
        if match is None or not path.is_dir():
            continue
        if not _manifest_matches(path):
            if warn_damaged:
                _warn_damaged(path)
            continue
        found.append((int(match.group(1)), path))
    return sorted(found, reverse=True)


def latest_checkpoint(root: Path, warn_damaged: bool = True) -> Path | None:
    """The newest complete checkpoint under ``root``, or None (``warn_damaged``: :func:`list_checkpoints`'s)."""
    checkpoints = list_checkpoints(root, warn_damaged)
    return checkpoints[0][1] if checkpoints else None


def read_manifest(directory: Path) -> dict[str, Any]:
    """The manifest of a complete checkpoint: ``step``, ``files`` (name: size) and ``metadata``."""
    manifest: dict[str, Any] = json.loads((Path(directory) / MANIFEST).read_text())
    return manifest


def write_checkpoint(
    root: Path,
    step: int,
    write_files: Callable[[Path], None],
    keep: int = 1,
    metadata: dict[str, Any] | None = None,
) -> Path:
    """Write the checkpoint of ``step`` atomically, then keep only the newest ``keep``.

    Parameters
    ----------
    root : Path
        Checkpoint root (created if missing).
    step : int
        Env steps the checkpoint is taken at; its directory is ``step-<12 digits>``.
    write_files : callable
        Called with an empty directory to write the checkpoint's files into (no subdirectories).
    keep : int
        Complete checkpoints to keep (``>= 1``), the new one included.
    metadata : dict, optional
        JSON-serialisable facts stored in the manifest (read back by :func:`read_manifest`).

    Returns
    -------
    Path
        The complete checkpoint directory.
    """
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    for stale in root.glob(".partial-*"):
        shutil.rmtree(stale, ignore_errors=True)
    final = root / f"step-{step:012d}"
    if final.is_dir() and _manifest_matches(final):
        return final  # e.g. a stop requested right after resuming from this very checkpoint
    partial = root / f".partial-{step}-{os.getpid()}"
    partial.mkdir()
    try:
        write_files(partial)
    except BaseException:
        shutil.rmtree(partial, ignore_errors=True)
        raise
    sizes = {}
    for path in sorted(partial.iterdir()):
        _fsync_path(path)
        sizes[path.name] = path.stat().st_size
    with open(partial / MANIFEST, "w") as stream:
        json.dump({"step": step, "files": sizes, "metadata": metadata or {}}, stream)
        stream.flush()
        os.fsync(stream.fileno())
    _fsync_path(partial)
    if final.exists():  # damaged (manifest mismatch): replaced
        shutil.rmtree(final)
    os.rename(partial, final)
    _fsync_path(root)
    for _, old in list_checkpoints(root)[keep:]:
        shutil.rmtree(old, ignore_errors=True)
    return final
