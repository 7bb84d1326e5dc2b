"""Run a benchmark grid on Ray: one task per run, one CPU each (and GPUs when asked), retried if its worker dies.

Each task runs ``execute_run``, the function a local ``--jobs`` process runs, so a Ray grid writes
the same ``results.csv``, ``diagnostics.csv`` and ``runs/*.json`` as a local one. A task whose
worker or node dies is retried by Ray (``max_retries``) and resumes from the run's newest checkpoint,
after dropping the rows its cut attempt wrote past it: the grid ends with the results it would have
had uninterrupted.

Requirements: Ray (``pip install 'sb3-fer[ray]'``); sb3-fer, at the same version, importable on every
node; and the output directory on a file system all nodes share (``sb3_fer.benchmark.results_dir``).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from sb3_fer.benchmark.execute import execute_run
from sb3_fer.benchmark.results_dir import ResultsDir
from sb3_fer.checkpoint import TrainingInterrupted

if TYPE_CHECKING:
    from sb3_fer.benchmark.spec import RunSpec

TASK_NAME = "sb3_fer_bench"  # Ray titles a worker running a task "ray::<name>" (ps, the dashboard)

# How the driver prints the workers' lines, so that they read as a local bench's: Ray's dedup drops
# words with digits before comparing lines, so every run's "[<run>] step N return R" line is one
# pattern and all but one run's are held back ("[repeated 2x across cluster]"); its "(<task> pid=...)"
# prefix, coloured, repeats the run id each line starts with. Read when Ray is imported; a value the
# user set wins.
DRIVER_LOG_ENV = {"RAY_DEDUP_LOGS": "0", "RAY_COLOR_PREFIX": "0", "RAY_DISABLE_WORKER_LOG_PREFIX": "1"}


@dataclass(frozen=True)
class RayOptions:
    """Where and how to run.

    Parameters
    ----------
    address : str or None
        ``None``: ``ray.init()``'s default (``RAY_ADDRESS`` if set, else a new local instance);
        ``"auto"``: the cluster this machine belongs to (``ray start``); or ``"host:port"`` / ``"ray://host:port"``.
    gpus_per_run : float
        GPUs each run asks Ray for; with more than 0 a run trains on ``cuda``.
    max_retries : int
        Times Ray reruns a task whose worker died (each rerun resumes from its checkpoint).
    """

    address: str | None = None
    gpus_per_run: float = 0.0
    max_retries: int = 3


def run_on_ray(
    todo: Sequence[RunSpec],
    results: ResultsDir,
    checkpoint_freq: int,
    options: RayOptions,
    on_done: Callable[[dict[str, object]], None],
) -> list[dict[str, object]]:
    """Run ``todo`` as Ray tasks; ``on_done(summary)`` as each finishes. Returns the summaries.

    Raises
    ------
    ModuleNotFoundError
        Ray is not installed (``name="ray"``: the command line names the ``ray`` extra).
    RuntimeError
        Some run failed for good (after its retries); the others ran to their end first.
    """
    for name, value in DRIVER_LOG_ENV.items():
        os.environ.setdefault(name, value)
    try:
        import ray
    except ImportError:
        raise ModuleNotFoundError("--ray needs Ray: pip install 'sb3-fer[ray]'", name="ray") from None

    if not ray.is_initialized():
        ray.init(address=options.address, log_to_driver=True)
    task: Any = ray.remote(execute_run)
    # Workers may not share the driver's working directory: give them absolute paths.
    root = results.checkpoint_root
    on_workers = ResultsDir(results.path.absolute(), None if root is None else root.absolute())
    device = "cuda" if options.gpus_per_run > 0 else "cpu"
    pending = {
        task.options(
            name=f"{TASK_NAME}:{spec.run_id}",
            num_cpus=1,
            num_gpus=options.gpus_per_run,
            max_retries=options.max_retries,
            # A worker stopped by a signal (drain, preemption) checkpointed: run it again. Any other
            # exception is a bug or a bad setting, not a lost worker.
            retry_exceptions=[TrainingInterrupted],
        ).remote(spec, on_workers, checkpoint_freq, device): spec
        for spec in todo
    }
    summaries, failures = [], []
    while pending:
        (ref,), _ = ray.wait(list(pending), num_returns=1)
        spec = pending.pop(ref)
        try:
            summary = ray.get(ref)
        except ray.exceptions.RayError as e:  # failed for good, after its retries
            failures.append(f"{spec.run_id}: {e}")
            continue
        summaries.append(summary)
        on_done(summary)
    if failures:
        raise RuntimeError(f"{len(failures)} run(s) failed on Ray: {failures[0]}")
    return summaries
