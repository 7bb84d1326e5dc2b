"""Where each run of a grid stands in its results directory, as a rerun of ``sb3-fer bench`` would find it.

A run is *finished* (``runs/<run>.json``), *resumable* (unfinished, with a complete checkpoint: a rerun
continues from its step), *to restart* (evaluation rows but no checkpoint: a rerun drops them and starts
at step 0), or *not started*. A run training right now shows as what a rerun would do with it, so
``sb3-fer bench --status`` may run beside the bench writing the directory. Settings are not compared:
a rerun with other settings than a run's refuses, naming them (``sb3_fer.benchmark.provenance``).

Invariants
----------
- Read-only and lock-free: nothing under the directory is written, ``DIR/.lock`` is not taken, and a
  row being appended (a last line without its newline, or with a non-numeric step) is not counted.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from sb3_fer.benchmark.files import resume_steps
from sb3_fer.benchmark.schema import RESULTS_CSV, read_summary, row_run_id, summary_last_evaluation
from sb3_fer.benchmark.spec import RunSpec

FINISHED, RESUMABLE, RESTART, NOT_STARTED = "finished", "resumable", "to restart", "not started"


@dataclass(frozen=True)
class RunStatus:
    """One run's standing.

    Attributes
    ----------
    run_id : str
        ``<env>__<algo>__<buffer>__seed<k>``.
    state : str
        :data:`FINISHED`, :data:`RESUMABLE`, :data:`RESTART` or :data:`NOT_STARTED`.
    last_step : int or None
        Step of its newest evaluation row, ``None`` without rows.
    resume_step : int or None
        Step of its newest complete checkpoint (resumable runs only).
    last_evaluation : float or None
        The mean return of the run's last evaluation, from its summary (finished runs only).
    """

    run_id: str
    state: str
    last_step: int | None = None
    resume_step: int | None = None
    last_evaluation: float | None = None


def _last_steps(out_dir: Path) -> dict[str, int]:
    """Newest evaluation step per run in ``results.csv``; a line not yet ended (being appended) is left out."""
    path = out_dir / RESULTS_CSV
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


def grid_status(
    specs: Sequence[RunSpec], out_dir: str | Path, checkpoint_freq: int = 1, checkpoint_root: str | Path | None = None
) -> list[RunStatus]:
    """The standing of every run of ``specs`` in ``out_dir``, in grid order.

    Parameters
    ----------
    specs : sequence of RunSpec
        The grid (``sb3_fer.benchmark.runner.plan_runs``).
    out_dir : path-like
        Its results directory; it need not exist.
    checkpoint_freq : int
        The rerun's ``--checkpoint-freq``: at 0 it restores no checkpoint, so a checkpointed run is
        :data:`RESTART` too.
    checkpoint_root : path-like, optional
        The rerun's ``--checkpoint-dir``: its checkpoints are looked for there
        (``sb3_fer.benchmark.schema.checkpoints_root``), and a run with a checkpoint there but no rows in
        ``out_dir`` (a fresh clone) is resumable.

    Returns
    -------
    list of RunStatus
    """
    out = Path(out_dir)
    last = _last_steps(out)
    resume = resume_steps(out, checkpoint_root, warn_damaged=True) if checkpoint_freq > 0 else {}
    statuses = []
    for spec in specs:
        run = spec.run_id
        summary = read_summary(out, run)
        if summary is not None:
            statuses.append(RunStatus(run, FINISHED, last.get(run), None, summary_last_evaluation(summary)))
        elif run in resume:
            statuses.append(RunStatus(run, RESUMABLE, last.get(run), resume[run]))
        elif run in last:
            statuses.append(RunStatus(run, RESTART, last[run]))
        else:
            statuses.append(RunStatus(run, NOT_STARTED))
    return statuses
