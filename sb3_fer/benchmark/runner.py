"""Run a benchmark grid (env x buffer x seed): incremental ``results.csv``, resumable, parallel, shardable.

The output directory is a :class:`~sb3_fer.benchmark.results_dir.ResultsDir` (its files' columns:
:mod:`sb3_fer.benchmark.schema`): ``results.csv`` (one row per evaluation), ``diagnostics.csv`` (training
scalars), ``runs/<run>.json`` (written when a run finishes, with the ``settings`` that define it: resolved
hyperparameters, n_timesteps, eval_freq, eval_episodes, sb3_fer version) and the checkpoints of unfinished
runs (``DIR/checkpoints/<run>/``, or under ``--checkpoint-dir``; ``sb3_fer.benchmark.execute``).

A run counts as done only when its JSON exists. When the benchmark is resumed, an interrupted run
continues from its newest complete checkpoint, and its rows (of both CSV files) after that step are
dropped; a run with no checkpoint loses its rows and starts again. A finished run or a checkpoint is
reused only if its settings are those asked for now: otherwise the benchmark refuses, naming the
differences, unless told to discard the mismatched runs (which are then redone). Shards (``--shard i/n``)
take every n-th run of the sorted grid; give each machine its own DIR and pass all of them to ``sb3-fer report``.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterable, Sequence
from multiprocessing import get_context
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from sb3_fer.benchmark.ray_executor import RayOptions

from sb3_fer.benchmark.execute import DEFAULT_CHECKPOINT_FREQ, execute_run
from sb3_fer.benchmark.results_dir import ResultsDir
from sb3_fer.benchmark.schema import summary_last_evaluation
from sb3_fer.benchmark.spec import RunSpec
from sb3_fer.checkpoint.callback import TrainingInterrupted
from sb3_fer.checkpoint.signals import on_stop_signals


def plan_runs(
    algo: str,
    envs: Sequence[str],
    buffers: Sequence[str],
    seeds: int | Sequence[int],
    n_timesteps: int,
    eval_freq: int,
    eval_episodes: int = 10,
    conf: str | None = None,
    shard: tuple[int, int] = (0, 1),
    params: Sequence[str] = (),
    critic_probe: bool = False,
) -> list[RunSpec]:
    """The grid, seeds first within each (env, buffer) so that partial results cover every method.

    ``seeds`` is a count ``K`` (seeds ``0 .. K-1``) or the seeds themselves. ``shard = (i, n)`` keeps
    runs ``i, i + n, i + 2n, ...`` of that order.
    """
    index, count = shard
    grid = [
        RunSpec(env, algo, buffer, seed, n_timesteps, eval_freq, eval_episodes, conf, tuple(params), critic_probe)
        for seed in (range(seeds) if isinstance(seeds, int) else seeds)
        for env in envs
        for buffer in buffers
    ]
    return grid[index::count]


def run_benchmark(
    specs: Iterable[RunSpec],
    results: ResultsDir,
    jobs: int = 1,
    discard_mismatched: bool = False,
    checkpoint_freq: int = DEFAULT_CHECKPOINT_FREQ,
    ray: RayOptions | None = None,
    max_runs: int | None = None,
) -> list[dict[str, object]]:
    """Run every spec not finished yet in ``results``: ``jobs`` at a time (one process per run), or as
    Ray tasks with ``ray`` (``sb3_fer.benchmark.ray_executor``). Prints a line as each evaluation and
    each run finishes, whatever ``jobs`` is. With ``max_runs`` only the first ``max_runs`` of them, in
    the specs' order, run (a job whose time limit fits that many); a rerun goes on with the next ones.

    Every spec is resolved first (``RunSpec.resolve``), so that a bad entry stops the benchmark before any
    run trains or the directory is made (``ValueError``). Finished runs made with other settings stop the
    benchmark (``SettingsMismatch``), or are discarded and redone with ``discard_mismatched``. Locally,
    SIGTERM/SIGINT reach every run, which checkpoints and stops (``TrainingInterrupted`` is raised here
    after all of them have). Checkpoints go where ``results`` keeps them (``ResultsDir.checkpoints``).
    The bench holds ``results`` for itself throughout (``ResultsDir.in_use``): another bench on the same
    directory, while this one lives, is refused (``DirectoryInUse``) before it reads or prunes anything.
    """
    runs = [spec.resolve() for spec in specs]
    results.create()
    with results.in_use():  # before the pruning below, which would drop the rows of a live bench's runs
        discarded = results.check_settings(runs, discard_mismatched)
        if discarded:
            print(f"discarded {len(discarded)} finished runs made with other settings", flush=True)
        dropped = results.prune_unfinished()
        if dropped:
            print(f"resuming: dropped {dropped} rows of interrupted runs", flush=True)
        finished = results.finished()
        todo = [run for run in runs if run.spec.run_id not in finished]
        print(f"{len(todo)} runs to do, {len(finished)} already finished in {results.path}", flush=True)
        if max_runs is not None and len(todo) > max_runs:
            todo = todo[:max_runs]
            print(
                f"running the first {max_runs} of them (max runs {max_runs}); a rerun goes on with the rest", flush=True
            )
        if ray is not None:
            from sb3_fer.benchmark.ray_executor import run_on_ray

            # Tasks and child processes get the spec (it pickles whatever the entry holds) and resolve it there.
            return run_on_ray([run.spec for run in todo], results, checkpoint_freq, ray, _print_done)
        if jobs > 1:
            return _run_in_processes([run.spec for run in todo], results, jobs, checkpoint_freq)
        summaries = []
        for run in todo:
            summaries.append(execute_run(run, results, checkpoint_freq))
            _print_done(summaries[-1])
        return summaries


def _child(spec: RunSpec, results: ResultsDir, checkpoint_freq: int) -> None:
    """A child process's whole life: one run; its summary is the run's JSON, its exit code the outcome."""
    try:
        execute_run(spec, results, checkpoint_freq)
    except TrainingInterrupted as stop:
        raise SystemExit(128 + stop.signum) from None


def _run_in_processes(
    todo: list[RunSpec], results: ResultsDir, jobs: int, checkpoint_freq: int
) -> list[dict[str, object]]:
    """``jobs`` runs at a time, each in a fresh spawned process (no state, RNGs or torch threads, leaks
    between runs). SIGTERM/SIGINT are passed on to the running children (each checkpoints and stops)
    and no further run starts; then ``TrainingInterrupted`` is raised."""
    from multiprocessing.connection import wait as wait_for

    context = get_context("spawn")
    pending = list(todo)
    running: dict[Any, Any] = {}  # sentinel -> the SpawnProcess of one run
    summaries: list[dict[str, object]] = []
    failures: list[str] = []

    def forward(signum: int) -> None:
        for process in running.values():
            with contextlib.suppress(ProcessLookupError):
                os.kill(process.pid, signum)

    with on_stop_signals(forward) as received:
        while pending or running:
            while pending and len(running) < jobs and not received:
                spec = pending.pop(0)
                process = context.Process(target=_child, args=(spec, results, checkpoint_freq), name=spec.run_id)
                process.start()
                running[process.sentinel] = process
            if not running:
                break
            for sentinel in wait_for(list(running)):
                process = running.pop(sentinel)
                process.join()
                summary = results.summary(process.name)
                if process.exitcode == 0 and summary is not None:
                    summaries.append(summary)
                    _print_done(summary)
                elif not received:  # a run that failed on its own: the others go on, then we say so
                    failures.append(f"{process.name} (exit code {process.exitcode})")
    if received:
        raise TrainingInterrupted(received[0], results.checkpoints)
    if failures:
        raise RuntimeError(f"{len(failures)} run(s) failed: {', '.join(failures)}; see their output above")
    return summaries


def _print_done(summary: dict[str, object]) -> None:
    """The line that says a run finished (the same with ``--jobs 1``, ``--jobs N`` and Ray).

    It gives the last evaluation, by that name: the report's final return is the mean of the last
    evaluations, which a run alone does not know on the report's common grid.
    """
    last = summary_last_evaluation(summary)
    print(
        f"done {summary['run_id']}: last evaluation {'?' if last is None else f'{last:.1f}'}, "
        f"wall {summary['wall']:.1f}s, {summary['env_steps_per_second']:.1f} env steps/s",
        flush=True,
    )
