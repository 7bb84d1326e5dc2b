"""Writing the files of a benchmark directory, which several processes write at once: ``results.csv``,
``diagnostics.csv`` and ``runs/<run>.json`` (their columns and fields: :mod:`sb3_fer.benchmark.schema`).

Invariants
----------
- Every append and every rewrite of the CSV files holds ``DIR/.lock`` (``flock``), and a rewrite
  replaces the file atomically (write a copy, then ``os.replace``), so rows of parallel runs, local
  or on a Ray cluster, stay whole and none is lost to a concurrent rewrite. The directory must be on a
  file system every writer shares with working ``flock`` (local disk, NFSv4, Lustre).
- A run is finished exactly when ``runs/<run>.json`` exists. An unfinished run keeps its rows up to
  its newest complete checkpoint (it resumes from there), and no others.
"""

from __future__ import annotations

import contextlib
import csv
import fcntl
import json
import os
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import TextIO

from sb3_fer.benchmark.schema import (
    CSV_COLUMNS,
    RESULTS_CSV,
    checkpoints_root,
    finished_run_ids,
    row_run_id,
    summary_path,
)


@contextlib.contextmanager
def locked(out_dir: Path) -> Iterator[None]:
    """Hold the directory's lock (``DIR/.lock``) for a read-modify-write of its CSV files."""
    with open(Path(out_dir) / ".lock", "a") as stream:
        fcntl.flock(stream, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(stream, fcntl.LOCK_UN)


def resume_steps(
    out_dir: Path, checkpoint_root: str | Path | None = None, warn_damaged: bool = False
) -> dict[str, int]:
    """Unfinished runs with a complete checkpoint (in ``checkpoint_root``, if given), and the step each resumes from.

    A damaged checkpoint is skipped without a warning unless ``warn_damaged``: the process that trains
    the run (a child, a Ray worker) warns when it looks for one to resume.
    """
    from sb3_fer.checkpoint import list_checkpoints

    finished = finished_run_ids(out_dir)
    steps = {}
    for run_dir in sorted(checkpoints_root(out_dir, checkpoint_root).glob("*")):
        checkpoints = list_checkpoints(run_dir, warn_damaged)
        if checkpoints and run_dir.name not in finished:
            steps[run_dir.name] = checkpoints[0][0]
    return steps


def _keeps(row: dict[str, str], finished: set[str], resume: dict[str, int]) -> bool:
    run_id = row_run_id(row)
    return run_id in finished or (run_id in resume and int(row["step"]) <= resume[run_id])


def prune_unfinished_rows(out_dir: Path, checkpoint_root: str | Path | None = None) -> int:
    """Drop the rows of interrupted runs from ``results.csv``; returns how many were dropped.

    Rows up to a run's newest checkpoint are kept (the run resumes from there, ``resume_steps``).
    ``diagnostics.csv`` is pruned alike (its rows are not counted).
    """
    finished = finished_run_ids(out_dir)
    resume = resume_steps(out_dir, checkpoint_root)
    return _rewrite(out_dir, lambda row: _keeps(row, finished, resume))


def prune_run_rows(out_dir: Path, run_id: str, through_step: int) -> int:
    """Drop the rows of run ``run_id`` after ``through_step`` (all of them for ``-1``), others untouched.

    What a run does once it knows where it starts (0 or its checkpoint's step), while other runs of the
    directory may be writing: a cut attempt's rows past that point (a Ray task retried after its
    worker died) must not stay beside the rows it writes again.
    """
    return _rewrite(out_dir, lambda row: row_run_id(row) != run_id or int(row["step"]) <= through_step)


def _rewrite(out_dir: Path, keep: Callable[[dict[str, str]], bool]) -> int:
    """Keep the rows of both CSV files for which ``keep`` holds, atomically, under the lock; returns how
    many ``results.csv`` rows were dropped."""
    dropped = {}
    with locked(out_dir):
        for name, columns in CSV_COLUMNS.items():
            path = out_dir / name
            if not path.exists():
                continue
            with open(path, newline="") as stream:
                rows = list(csv.DictReader(stream))
            kept = [row for row in rows if keep(row)]
            if len(kept) == len(rows):
                continue
            tmp = path.with_suffix(f".csv.tmp{os.getpid()}")
            with open(tmp, "w", newline="") as stream:
                _write_header(stream, columns)
                csv.writer(stream).writerows([[row[column] for column in columns] for row in kept])
            os.replace(tmp, path)
            dropped[name] = len(rows) - len(kept)
    return dropped.get(RESULTS_CSV, 0)


def write_summary(out_dir: Path, run_id: str, summary: dict[str, object]) -> None:
    """Write ``runs/<run>.json`` atomically: a run is finished exactly when it exists, so never half of it."""
    path = summary_path(out_dir, run_id)
    path.parent.mkdir(exist_ok=True)
    tmp = path.parent / f".{path.name}.tmp{os.getpid()}"
    tmp.write_text(json.dumps(summary, indent=2))
    os.replace(tmp, path)


def _write_header(stream: TextIO, columns: Sequence[str]) -> None:
    # "\n" where csv.writer ends rows with "\r\n": every file written so far has this header.
    stream.write(",".join(columns) + "\n")


def append_rows(out_dir: Path, rows: Sequence[dict[str, object]], name: str = RESULTS_CSV) -> None:
    """Append rows to ``out_dir/name`` (``results.csv`` or ``diagnostics.csv``), under the directory's lock."""
    columns = CSV_COLUMNS[name]
    with locked(out_dir), open(out_dir / name, "a", newline="") as stream:
        if stream.tell() == 0:
            _write_header(stream, columns)
        csv.writer(stream).writerows([[row[column] for column in columns] for row in rows])
        stream.flush()
