"""A benchmark results directory and the checkpoints of its runs, as one object: :class:`ResultsDir`.

Every side of ``sb3-fer bench`` goes through it: the process that plans a grid (settings check, pruning,
what is left to do), the process or Ray task that trains a run (rows, summary, checkpoint folder),
``bench --status``, and the report's readers (which runs are finished, their summaries). Its columns and
fields are :mod:`sb3_fer.benchmark.schema`'s. Layout of ``DIR``::

    DIR/results.csv         one row per evaluation
    DIR/diagnostics.csv     one row per evaluation and logger scalar
    DIR/runs/<run>.json     the run's summary, written when it finishes
    DIR/.lock               taken for every write of the CSV files
    DIR/.bench.lock         held by the one bench writing DIR (sb3_fer.benchmark.exclusive)
    DIR/checkpoints/<run>/  checkpoints of an unfinished run (sb3_fer.checkpoint), removed when it finishes;
                            with a checkpoint root ``ROOT`` (``--checkpoint-dir``) ``ROOT/<name of DIR>/<run>/``

Invariants
----------
- A run is finished exactly when ``runs/<run>.json`` exists; it is written atomically (a copy, then
  ``os.replace``), so never half of it.
- Every append and every rewrite of the CSV files holds ``DIR/.lock`` (``flock``), and a rewrite
  replaces the file atomically, so rows of parallel runs, local or on a Ray cluster, stay whole and none
  is lost to a concurrent rewrite. ``DIR`` must be on a file system every writer shares with working
  ``flock`` (local disk, NFSv4, Lustre).
- An unfinished run keeps its rows up to its newest complete checkpoint (it resumes from there), and no
  others. A checkpoint holds the run's rows of both CSV files up to its step (``sb3_fer.benchmark.execute``),
  so a fresh clone of ``DIR`` that lost them resumes from the checkpoint alone.
- :meth:`ResultsDir.status` is read-only and lock-free: it may run beside a bench writing ``DIR``, and a
  row being appended (a last line without its newline) is not counted.
"""

from __future__ import annotations

import contextlib
import csv
import json
import os
import shutil
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, TextIO

from sb3_fer.benchmark.exclusive import held_exclusively
from sb3_fer.benchmark.provenance import SettingsMismatch, recorded_settings
from sb3_fer.benchmark.schema import CSV_COLUMNS, RESULTS_CSV, row_run_id, summary_last_evaluation
from sb3_fer.settings import differences as setting_differences
from sb3_fer.settings import flatten

if TYPE_CHECKING:
    from sb3_fer.benchmark.spec import ResolvedRun, RunSpec

RUNS_DIR = "runs"
CHECKPOINTS_DIR = "checkpoints"
FINISHED, RESUMABLE, RESTART, NOT_STARTED = "finished", "resumable", "to restart", "not started"


@dataclass(frozen=True)
class RunStatus:
    """Where one run stands, as a rerun would find it: :data:`FINISHED` (its summary exists), :data:`RESUMABLE`
    (unfinished, with a complete checkpoint at ``resume_step``), :data:`RESTART` (rows up to ``last_step``
    but no checkpoint: a rerun drops them and starts at 0) or :data:`NOT_STARTED`; ``last_evaluation`` is
    the finished run's last mean return."""

    run_id: str
    state: str
    last_step: int | None = None
    resume_step: int | None = None
    last_evaluation: float | None = None


@dataclass(frozen=True)
class ResultsDir:
    """The results directory ``path`` and, with ``checkpoint_root``, where its runs' checkpoints live
    instead of ``path/checkpoints``. Picklable: spawned runs and Ray tasks receive it."""

    path: Path
    checkpoint_root: Path | None = None

    def __init__(self, path: str | Path, checkpoint_root: str | Path | None = None) -> None:
        object.__setattr__(self, "path", Path(path))
        object.__setattr__(self, "checkpoint_root", None if checkpoint_root is None else Path(checkpoint_root))

    # -- where things are -----------------------------------------------------------------------------------

    @property
    def checkpoints(self) -> Path:
        """The folder of the runs' checkpoint folders: ``DIR/checkpoints`` or ``ROOT/<name of DIR>``."""
        if self.checkpoint_root is None:
            return self.path / CHECKPOINTS_DIR
        return self.checkpoint_root / self.path.resolve().name

    def checkpoint_dir(self, run: str) -> Path:
        """Where the run ``run`` (an id) keeps its checkpoints while unfinished."""
        return self.checkpoints / run

    def summary_path(self, run: str) -> Path:
        """Where the run ``run`` has its summary once finished."""
        return self.path / RUNS_DIR / f"{run}.json"

    def create(self) -> None:
        (self.path / RUNS_DIR).mkdir(parents=True, exist_ok=True)

    def in_use(self) -> contextlib.AbstractContextManager[None]:
        """Hold the directory, and a checkpoint folder outside it, for one bench (``DirectoryInUse`` if
        another holds either)."""
        folders = [("results directory", self.path)]
        if self.checkpoint_root is not None:
            folders.append(("checkpoint folder", self.checkpoints))
        return held_exclusively(folders)

    # -- summaries ------------------------------------------------------------------------------------------

    def finished(self) -> set[str]:
        """Ids of the runs whose summary exists."""
        return {path.stem for path in (self.path / RUNS_DIR).glob("*.json")}

    def summary(self, run: str) -> dict[str, object] | None:
        """The summary of a finished run, or None."""
        path = self.summary_path(run)
        return json.loads(path.read_text()) if path.is_file() else None

    def summaries(self) -> Iterator[tuple[Path, dict[str, object]]]:
        """Every summary, with its path, in path order."""
        for path in sorted((self.path / RUNS_DIR).glob("*.json")):
            yield path, json.loads(path.read_text())

    def write_summary(self, run: str, summary: dict[str, object]) -> None:
        """Write ``runs/<run>.json`` atomically: the run is finished from then on."""
        path = self.summary_path(run)
        path.parent.mkdir(exist_ok=True)
        tmp = path.parent / f".{path.name}.tmp{os.getpid()}"
        tmp.write_text(json.dumps(summary, indent=2))
        os.replace(tmp, path)

    # -- rows -----------------------------------------------------------------------------------------------

    @contextlib.contextmanager
    def locked(self) -> Iterator[None]:
        """Hold ``DIR/.lock`` for a read-modify-write of the CSV files."""
        import fcntl  # POSIX only, and only the writers need it: the report reads on any system

        with open(self.path / ".lock", "a") as stream:
            fcntl.flock(stream, fcntl.LOCK_EX)
            try:
                yield
            finally:
                fcntl.flock(stream, fcntl.LOCK_UN)

    def append(self, rows: Sequence[dict[str, object]], name: str = RESULTS_CSV) -> None:
        """Append rows to ``results.csv`` or ``diagnostics.csv``, under the lock."""
        columns = CSV_COLUMNS[name]
        with self.locked(), open(self.path / name, "a", newline="") as stream:
            if stream.tell() == 0:
                _write_header(stream, columns)
            csv.writer(stream).writerows([[row[column] for column in columns] for row in rows])
            stream.flush()

    def prune_unfinished(self) -> int:
        """Drop the rows of interrupted runs after their newest checkpoint (all of them without one), in both
        CSV files; returns how many ``results.csv`` rows were dropped."""
        finished, resume = self.finished(), self.resume_steps()

        def keep(row: dict[str, str]) -> bool:
            run = row_run_id(row)
            return run in finished or (run in resume and int(row["step"]) <= resume[run])

        return self._rewrite(keep)

    def prune_run(self, run: str, through_step: int) -> int:
        """Drop the rows of ``run`` after ``through_step`` (all of them for ``-1``), others untouched.

        What a run does once it knows where it starts, while other runs may be writing: a cut attempt's
        rows past that point (a Ray task retried after its worker died) must not stay beside the rows it
        writes again.
        """
        return self._rewrite(lambda row: row_run_id(row) != run or int(row["step"]) <= through_step)

    def _rewrite(self, keep: Callable[[dict[str, str]], bool]) -> int:
        dropped = {}
        with self.locked():
            for name, columns in CSV_COLUMNS.items():
                path = self.path / name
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

    # -- checkpoints ----------------------------------------------------------------------------------------

    def resume_steps(self, warn_damaged: bool = False) -> dict[str, int]:
        """Unfinished runs with a complete checkpoint, and the step each resumes from.

        A damaged checkpoint is skipped without a warning unless ``warn_damaged``: the process that trains
        the run (a child, a Ray worker) warns when it looks for one to resume.
        """
        from sb3_fer.checkpoint import list_checkpoints

        finished = self.finished()
        steps = {}
        for run_dir in sorted(self.checkpoints.glob("*")):
            checkpoints = list_checkpoints(run_dir, warn_damaged)
            if checkpoints and run_dir.name not in finished:
                steps[run_dir.name] = checkpoints[0][0]
        return steps

    def checkpoint_settings(self, run: str) -> dict[str, object] | None:
        """The settings the newest complete checkpoint of ``run`` records (``{}`` if none), or None without one."""
        from sb3_fer.checkpoint import latest_checkpoint, read_manifest

        # A damaged checkpoint is said by the process that trains the run, once (store.list_checkpoints).
        path = latest_checkpoint(self.checkpoint_dir(run), warn_damaged=False)
        if path is None:
            return None
        settings = read_manifest(path)["metadata"].get("settings")
        return settings if isinstance(settings, dict) else {}

    # -- settings and status --------------------------------------------------------------------------------

    def check_settings(self, runs: Iterable[ResolvedRun], discard: bool = False) -> list[str]:
        """Compare the finished and the checkpointed runs with ``runs``; returns the ids of mismatched ones.

        Raises
        ------
        SettingsMismatch
            Some finished or checkpointed run was made with other settings, and ``discard`` is False. With
            ``discard``, their summaries and checkpoints are deleted instead, so that the next resume drops
            their rows and redoes them.
        """
        mismatched: dict[str, list[str]] = {}
        for run in runs:
            run_id, wanted = run.spec.run_id, flatten(run.settings)
            summary = self.summary(run_id)
            if summary is not None:
                differences = setting_differences(recorded_settings(summary), wanted, shared_only=True)
            elif (checkpointed := self.checkpoint_settings(run_id)) is not None:
                # A checkpoint records every setting, and resuming needs all of them equal (not only shared keys).
                differences = setting_differences(checkpointed, wanted)
            else:
                continue
            if differences:
                mismatched[run_id] = differences
        if mismatched and not discard:
            first, differences = next(iter(mismatched.items()))
            raise SettingsMismatch(
                f"{len(mismatched)} finished or checkpointed run(s) of {self.path} were made with other settings, "
                f"e.g. {first}: {'; '.join(differences)}. Write to another -o, or pass --discard-mismatched to "
                "delete and redo them"
            )
        for run_id in mismatched:
            self.summary_path(run_id).unlink(missing_ok=True)
            shutil.rmtree(self.checkpoint_dir(run_id), ignore_errors=True)
        return list(mismatched)

    def status(self, specs: Sequence[RunSpec], checkpoint_freq: int = 1) -> list[RunStatus]:
        """Where every run of ``specs`` stands, in grid order (``DIR`` need not exist). At
        ``checkpoint_freq`` 0 a rerun restores no checkpoint, so a checkpointed run is :data:`RESTART` too.
        Settings are not compared: a rerun with other settings refuses, naming them."""
        last = self._last_steps()
        resume = self.resume_steps(warn_damaged=True) if checkpoint_freq > 0 else {}
        statuses = []
        for spec in specs:
            run = spec.run_id
            summary = self.summary(run)
            if summary is not None:
                statuses.append(RunStatus(run, FINISHED, last.get(run), None, summary_last_evaluation(summary)))
            elif run in resume:
                statuses.append(RunStatus(run, RESUMABLE, last.get(run), resume[run]))
            elif run in last:
                statuses.append(RunStatus(run, RESTART, last[run]))
            else:
                statuses.append(RunStatus(run, NOT_STARTED))
        return statuses

    def _last_steps(self) -> dict[str, int]:
        """Newest evaluation step per run in ``results.csv``; a line not yet ended (being appended) is left out."""
        path = self.path / RESULTS_CSV
        if not path.exists():
            return {}
        lines = path.read_text().splitlines(keepends=True)
        if lines and not lines[-1].endswith("\n"):
            lines.pop()
        last: dict[str, int] = {}
        for row in csv.DictReader(lines):
            step = row.get("step") or ""
            if not step.isdigit():
                continue  # a malformed row
            run = row_run_id(row)
            last[run] = max(int(step), last.get(run, 0))
        return last


def _write_header(stream: TextIO, columns: Sequence[str]) -> None:
    # "\n" where csv.writer ends rows with "\r\n": every file written so far has this header.
    stream.write(",".join(columns) + "\n")
