"""Run a benchmark grid (env x buffer x seed): incremental ``results.csv``, resumable, parallel, shardable.

Layout of an output directory::

    DIR/results.csv        one row per evaluation: env, algo, buffer, seed, step, return, wall
    DIR/diagnostics.csv    one row per evaluation and logger scalar: env, algo, buffer, seed, step, name,
                           value (the scalar's mean over the steps since the previous evaluation)
    DIR/runs/<run>.json    written when a run finishes: wall time, env steps per second, final return, and
                           ``settings``: what defines the run (resolved hyperparameters, n_timesteps,
                           eval_freq, eval_episodes, sb3_fer version)

A run counts as done only when its JSON exists; rows (of both CSV files) of runs that were interrupted
are dropped when the benchmark is resumed, and those runs start again from scratch. A finished run is
reused only if its settings are those asked for now: otherwise the benchmark refuses, naming the
differences, unless told to discard the mismatched runs (which are then redone). Shards (``--shard i/n``) take every
n-th run of the sorted grid; give each machine its own DIR and pass all of them to ``sb3-fer report``.
"""

from __future__ import annotations

import csv
import fcntl
import json
import os
import time
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass
from multiprocessing import get_context
from pathlib import Path
from typing import TYPE_CHECKING, cast

if TYPE_CHECKING:
    from sb3_fer.zoo.hyperparams import RunConfig

from sb3_fer.benchmark.provenance import check_finished_settings

RESULT_COLUMNS = ("env", "algo", "buffer", "seed", "step", "return", "wall")
DIAGNOSTIC_COLUMNS = ("env", "algo", "buffer", "seed", "step", "name", "value")
_CSV_COLUMNS = {"results.csv": RESULT_COLUMNS, "diagnostics.csv": DIAGNOSTIC_COLUMNS}


@dataclass(frozen=True)
class RunSpec:
    """One training run of the grid."""

    env: str
    algo: str
    buffer: str
    seed: int
    n_timesteps: int
    eval_freq: int
    eval_episodes: int = 10
    conf: str | None = None
    params: tuple[str, ...] = ()

    @property
    def run_id(self) -> str:
        return f"{self.env}__{self.algo}__{self.buffer}__seed{self.seed}"

    def config(self) -> RunConfig:
        """The run's resolved hyperparameters, by the same path as ``sb3-fer train``."""
        from sb3_fer.zoo.resolve import resolve_config

        return resolve_config(self.algo, self.env, self.conf, self.buffer, self.params, self.n_timesteps)

    def settings(self) -> dict[str, object]:
        """What defines the run's results (the seed and labels aside); JSON-serialisable."""
        from sb3_fer import __version__

        return {
            "hyperparameters": json.loads(json.dumps(self.config().to_dict(), default=repr)),
            "n_timesteps": self.n_timesteps,
            "eval_freq": self.eval_freq,
            "eval_episodes": self.eval_episodes,
            "sb3_fer_version": __version__,
        }


def plan_runs(
    algo: str,
    envs: Sequence[str],
    buffers: Sequence[str],
    seeds: int,
    n_timesteps: int,
    eval_freq: int,
    eval_episodes: int = 10,
    conf: str | None = None,
    shard: tuple[int, int] = (0, 1),
    params: Sequence[str] = (),
) -> list[RunSpec]:
    """The grid, seeds first within each (env, buffer) so that partial results cover every method.

    ``shard = (i, n)`` keeps runs ``i, i + n, i + 2n, ...`` of that order.
    """
    index, count = shard
    grid = [
        RunSpec(env, algo, buffer, seed, n_timesteps, eval_freq, eval_episodes, conf, tuple(params))
        for seed in range(seeds)
        for env in envs
        for buffer in buffers
    ]
    return grid[index::count]


def finished_run_ids(out_dir: Path) -> set[str]:
    """Ids of the runs whose summary JSON exists."""
    return {path.stem for path in (out_dir / "runs").glob("*.json")}


def _row_run_id(row: dict[str, str]) -> str:
    return f"{row['env']}__{row['algo']}__{row['buffer']}__seed{row['seed']}"


def prune_unfinished_rows(out_dir: Path) -> int:
    """Drop the rows of interrupted runs from ``results.csv``; returns how many were dropped.

    ``diagnostics.csv`` is pruned alike (its rows are not counted).
    """
    finished = finished_run_ids(out_dir)
    dropped = {}
    for name, columns in _CSV_COLUMNS.items():
        path = out_dir / name
        if not path.exists():
            continue
        with open(path, newline="") as stream:
            rows = list(csv.DictReader(stream))
        kept = [row for row in rows if _row_run_id(row) in finished]
        tmp = path.with_suffix(".csv.tmp")
        with open(tmp, "w", newline="") as stream:
            writer = csv.DictWriter(stream, fieldnames=columns)
            writer.writeheader()
            writer.writerows(kept)
        os.replace(tmp, path)
        dropped[name] = len(rows) - len(kept)
    return dropped.get("results.csv", 0)


def append_rows(out_dir: Path, rows: Sequence[dict[str, object]], name: str = "results.csv") -> None:
    """Append rows to ``out_dir/name``; an exclusive lock keeps parallel workers' lines whole."""
    columns = _CSV_COLUMNS[name]
    with open(out_dir / name, "a", newline="") as stream:
        fcntl.flock(stream, fcntl.LOCK_EX)
        try:
            if stream.tell() == 0:
                stream.write(",".join(columns) + "\n")
            csv.writer(stream).writerows([[row[column] for column in columns] for row in rows])
            stream.flush()
        finally:
            fcntl.flock(stream, fcntl.LOCK_UN)


def execute_run(spec: RunSpec, out_dir: str) -> dict[str, object]:
    """Train one run, appending an evaluation row at step 0 and every ``eval_freq`` steps."""
    import torch as th
    from stable_baselines3.common.callbacks import BaseCallback, CallbackList, EvalCallback
    from stable_baselines3.common.evaluation import evaluate_policy

    from sb3_fer.benchmark.training_diagnostics import ScalarAverager
    from sb3_fer.zoo.builder import build_model, make_env_pair

    th.set_num_threads(1)
    out = Path(out_dir)
    config = spec.config()
    env, eval_env = make_env_pair(spec.env, config, spec.seed)
    assert eval_env is not None  # make_env_pair(with_eval=True) returns one
    model = build_model(spec.algo, env, config, seed=spec.seed, device="cpu")
    start = time.perf_counter()

    averager = ScalarAverager()

    def record(step: int, mean_return: float) -> None:
        wall = time.perf_counter() - start
        labels = {**_labels(spec), "step": step}
        append_rows(out, [{**labels, "return": f"{mean_return:.4f}", "wall": f"{wall:.2f}"}])
        diagnostics = [{**labels, "name": key, "value": f"{value:.6g}"} for key, value in averager.pop_means().items()]
        if diagnostics:
            append_rows(out, diagnostics, "diagnostics.csv")
        print(f"[{spec.run_id}] step {step:>8d}  return {mean_return:9.2f}  wall {wall:8.1f}s", flush=True)

    class RecordEvaluation(BaseCallback):
        def _on_step(self) -> bool:
            assert isinstance(self.parent, EvalCallback)  # the callback_after_eval of `evaluation`
            record(self.num_timesteps, float(self.parent.last_mean_reward))
            return True

    # Without return_episode_rewards: the mean and the std of the returns.
    initial, _ = cast(
        "tuple[float, float]",
        evaluate_policy(model, eval_env, n_eval_episodes=spec.eval_episodes, deterministic=True),
    )
    record(0, float(initial))
    evaluation = EvalCallback(
        eval_env,
        n_eval_episodes=spec.eval_episodes,
        eval_freq=max(spec.eval_freq // config.n_envs, 1),
        deterministic=True,
        callback_after_eval=RecordEvaluation(),
        verbose=0,
    )
    learn_start = time.perf_counter()
    model.learn(spec.n_timesteps, callback=CallbackList([averager, evaluation]))
    learn_wall = time.perf_counter() - learn_start
    summary = {
        **asdict(spec),
        "run_id": spec.run_id,
        "wall": time.perf_counter() - start,
        "env_steps_per_second": model.num_timesteps / learn_wall,
        "final_return": float(evaluation.last_mean_reward),
        "settings": spec.settings(),
    }
    (out / "runs").mkdir(exist_ok=True)
    (out / "runs" / f"{spec.run_id}.json").write_text(json.dumps(summary, indent=2))
    return summary


def _labels(spec: RunSpec) -> dict[str, object]:
    return {"env": spec.env, "algo": spec.algo, "buffer": spec.buffer, "seed": spec.seed}


def run_benchmark(
    specs: Iterable[RunSpec], out_dir: Path, jobs: int = 1, discard_mismatched: bool = False
) -> list[dict[str, object]]:
    """Run every spec not finished yet in ``out_dir``, ``jobs`` at a time (one process per run).

    Finished runs made with other settings stop the benchmark (``SettingsMismatch``), or are
    discarded and redone with ``discard_mismatched``.
    """
    specs = list(specs)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "runs").mkdir(exist_ok=True)
    discarded = check_finished_settings(specs, out_dir, discard_mismatched)
    if discarded:
        print(f"discarded {len(discarded)} finished runs made with other settings", flush=True)
    dropped = prune_unfinished_rows(out_dir)
    if dropped:
        print(f"resuming: dropped {dropped} rows of interrupted runs", flush=True)
    finished = finished_run_ids(out_dir)
    todo = [spec for spec in specs if spec.run_id not in finished]
    print(f"{len(todo)} runs to do, {len(finished)} already finished in {out_dir}", flush=True)
    summaries = []
    if jobs <= 1:
        for spec in todo:
            summaries.append(execute_run(spec, str(out_dir)))
        return summaries
    # One fresh process per run: no state (RNGs, torch threads) leaks between runs.
    with ProcessPoolExecutor(max_workers=jobs, mp_context=get_context("spawn"), max_tasks_per_child=1) as pool:
        futures = [pool.submit(execute_run, spec, str(out_dir)) for spec in todo]
        for future in as_completed(futures):
            summaries.append(future.result())
    return summaries
