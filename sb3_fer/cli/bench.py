"""``sb3-fer bench``: train every (env, buffer, seed) of a grid and record evaluations in ``results.csv``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from sb3_fer.cli.common import (
    add_algo_argument,
    add_checkpoint_dir_argument,
    add_checkpoint_freq_argument,
    add_conf_argument,
    add_env_argument,
    add_eval_episodes_argument,
    add_n_timesteps_argument,
    add_params_argument,
    check_buffer_names,
    check_output_dir,
)
from sb3_fer.cli.errors import UserError

if TYPE_CHECKING:
    from sb3_fer.benchmark.results_dir import ResultsDir, RunStatus
    from sb3_fer.benchmark.spec import RunSpec


def _shard(text: str) -> tuple[int, int]:
    index, sep, count = text.partition("/")
    try:
        shard = int(index), int(count)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--shard must look like i/n, got {text!r}") from None
    if not sep or not (0 <= shard[0] < shard[1]):
        raise argparse.ArgumentTypeError(f"--shard i/n needs 0 <= i < n, got {text!r}")
    return shard


# Flags that define the runs, their defaults, and the grid file's key for each.
_GRID_FLAGS = {
    "algo": ("--algo", "sac"),
    "env": ("--env", None),
    "buffers": ("--buffers", ["uniform", "per", "fer"]),
    "seeds": ("--seeds", 3),
    "n_timesteps": ("-n", None),
    "eval_freq": ("--eval-freq", 5000),
    "eval_episodes": ("--eval-episodes", 10),
    "conf": ("-conf", None),
    "hyperparams": ("-params", []),
    "output": ("-o", None),
}


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "bench",
        help="benchmark buffers side by side (results.csv, resumable, local or on Ray)",
        description="Train every (env, buffer, seed), evaluating the deterministic policy every E steps "
        "(10 episodes, separate eval env). Resumes a half-done DIR: finished runs are not redone, cut runs "
        "continue from their newest checkpoint. The grid comes from the flags or from a --grid file.",
    )
    parser.add_argument(
        "--grid",
        type=Path,
        metavar="FILE",
        help="a grid file (benchmarks/grids/*.yml) instead of "
        "--algo/--env/--buffers/--seeds/-n/--eval-freq/--eval-episodes/-conf/-params/--critic-probe; "
        "-o overrides its output",
    )
    add_algo_argument(parser, required=False, shown_default="sac")
    add_env_argument(parser, several=True)
    parser.add_argument(
        "--buffers",
        nargs="+",
        metavar="NAME",
        help="buffers or SAC-FER variants (fer-paper, fer-window, ...; see docs) to compare (default uniform per fer)",
    )
    parser.add_argument("--seeds", type=int, help="seeds 0..K-1 (default 3)")
    add_n_timesteps_argument(parser, "env steps per run")
    parser.add_argument("--eval-freq", type=int, help="env steps between evaluations (default 5000)")
    add_eval_episodes_argument(parser, default=None, shown_default=10)  # None: --grid may give it
    add_conf_argument(parser, dest="conf")
    add_params_argument(parser, default=None)
    parser.add_argument(
        "--discard-mismatched",
        action="store_true",
        help="delete and redo finished runs in -o made with other settings (default: refuse to resume)",
    )
    parser.add_argument("-o", "--output", type=Path, help="results directory")
    parser.add_argument("--jobs", type=int, default=1, help="parallel processes (default 1)")
    parser.add_argument(
        "--ray",
        nargs="?",
        const="",
        metavar="ADDRESS",
        help="run each run as a Ray task (pip install 'sb3-fer[ray]'): no ADDRESS starts a local Ray (or uses "
        "RAY_ADDRESS), 'auto' joins the cluster of `ray start`, or host:port",
    )
    parser.add_argument("--gpus-per-run", type=float, default=0.0, metavar="G", help="with --ray: GPUs per run (0)")
    add_checkpoint_freq_argument(
        parser, "into DIR/checkpoints/, so that a rerun resumes a cut run exactly; 0 turns checkpoints off"
    )
    add_checkpoint_dir_argument(parser, "CKPT/<name of -o>/<run>/, each holding the run's rows so far")
    parser.add_argument("--shard", type=_shard, default=(0, 1), help="run only shard i of n (0-based), e.g. 0/2")
    parser.add_argument(
        "--max-runs",
        type=int,
        metavar="K",
        help="start at most K of the runs not finished yet, in grid order, then exit: for a job whose time limit "
        "fits K runs (rerun for the next ones)",
    )
    parser.add_argument(
        "--critic-probe",
        action="store_true",
        help="TD3/DDPG: at every evaluation also write probe/* rows to diagnostics.csv (Q over-estimation against "
        "Monte-Carlo returns, TD error on the newest and oldest rows, sampled age, action saturation); "
        "changes nothing the run learns",
    )
    parser.add_argument(
        "--status",
        action="store_true",
        help="print where each run of the grid stands in DIR (finished, resumable from a checkpoint, to restart, "
        "not started) and exit without training; safe beside a bench writing DIR",
    )
    parser.set_defaults(func=run)


def _status_detail(status: RunStatus) -> str:
    from sb3_fer.benchmark.results_dir import FINISHED, RESUMABLE

    if status.state == FINISHED:
        return "" if status.last_evaluation is None else f"last evaluation {status.last_evaluation:.1f}"
    if status.state == RESUMABLE:
        redone = (
            f"; its evaluations after it, to {status.last_step}, are redone"
            if status.last_step is not None and status.resume_step is not None and status.last_step > status.resume_step
            else ""
        )
        return f"resumes at step {status.resume_step}{redone}"
    return "" if status.last_step is None else f"evaluated to {status.last_step}; a rerun starts it at step 0"


def print_status(specs: Sequence[RunSpec], results: ResultsDir, checkpoint_freq: int) -> None:
    """One line per run of the grid, then the counts (``ResultsDir.status``)."""
    from sb3_fer.benchmark.results_dir import RESUMABLE

    statuses = results.status(specs, checkpoint_freq)
    width = max((len(status.run_id) for status in statuses), default=0)
    for status in statuses:
        print(f"{status.run_id:<{width}}  {status.state:<11}  {_status_detail(status)}".rstrip())
    counts = {state: sum(s.state == state for s in statuses) for state in dict.fromkeys(s.state for s in statuses)}
    print(f"{results.path}: {len(statuses)} runs; " + ", ".join(f"{n} {state}" for state, n in counts.items()))
    if RESUMABLE in counts:
        print(f"checkpoints in {results.checkpoints}")


def resolve_grid_flags(args: argparse.Namespace) -> None:
    """Fill the run-defining flags from ``--grid`` (refusing them beside it) or from their defaults."""
    from sb3_fer.benchmark.grid import load_grid

    if args.grid is not None:
        given = [
            flag for name, (flag, _) in _GRID_FLAGS.items() if name != "output" and getattr(args, name) is not None
        ] + ["--critic-probe"] * args.critic_probe
        if given:
            raise UserError(f"--grid {args.grid} defines the runs: drop {', '.join(given)}")
        try:
            grid = load_grid(args.grid)
        except ValueError as error:
            raise UserError(str(error)) from None
        args.algo, args.env, args.buffers, args.seeds = grid.algo, list(grid.envs), list(grid.buffers), grid.seeds
        args.n_timesteps, args.eval_freq, args.eval_episodes = grid.n_timesteps, grid.eval_freq, grid.eval_episodes
        args.conf, args.hyperparams, args.critic_probe = grid.conf, list(grid.params), grid.critic_probe
        if args.output is None:
            args.output = Path(grid.output)
        return
    for name, (flag, default) in _GRID_FLAGS.items():
        if getattr(args, name) is None:
            if default is None and name != "conf":
                raise UserError(f"{flag} is required (or give a --grid file)")
            setattr(args, name, default)
    if args.algo not in ("sac", "td3", "ddpg", "dqn"):
        raise UserError(f"--algo must be one of sac, td3, ddpg, dqn, got {args.algo!r}")


def run(args: argparse.Namespace) -> int:
    resolve_grid_flags(args)
    if not args.status:  # --status reads what is there, and a directory that cannot exist has nothing
        check_output_dir("-o/--output", args.output)
    check_buffer_names(
        "--buffers" if args.grid is None else f"buffers of {args.grid}", args.buffers, case_sensitive=True
    )
    for flag, value in (
        ("--seeds", args.seeds if isinstance(args.seeds, int) else 1),  # a grid's list is checked already
        ("-n", args.n_timesteps),
        ("--eval-freq", args.eval_freq),
        ("--eval-episodes", args.eval_episodes),
    ):
        if value < 1:
            raise UserError(f"{flag} must be >= 1, got {value}")
    if args.eval_freq > args.n_timesteps:
        raise UserError(
            f"--eval-freq {args.eval_freq} > -n {args.n_timesteps}: no evaluation would fall inside the run "
            "(bench evaluates at step 0, every --eval-freq steps and at the last step)"
        )
    for flag, values in (("--env", args.env), ("--buffers", args.buffers)):
        repeated = sorted({value for value in values if values.count(value) > 1})
        if repeated:
            raise UserError(f"{flag} names {', '.join(repeated)} more than once")
    if args.jobs < 1:
        raise UserError(f"--jobs must be >= 1, got {args.jobs}")
    if args.max_runs is not None:
        if args.max_runs < 1:
            raise UserError(f"--max-runs must be >= 1, got {args.max_runs}")
        if args.status:
            raise UserError(f"--max-runs {args.max_runs} has no effect with --status (it trains nothing)")
    if args.checkpoint_freq < 0:
        raise UserError(f"--checkpoint-freq must be >= 0 (0: no checkpoints), got {args.checkpoint_freq}")
    if args.checkpoint_dir is not None:
        if args.checkpoint_freq == 0:
            raise UserError(f"--checkpoint-dir {args.checkpoint_dir} has no effect with --checkpoint-freq 0")
        if not args.status:
            check_output_dir("--checkpoint-dir", args.checkpoint_dir)
    if args.critic_probe and args.algo not in ("td3", "ddpg"):
        raise UserError(f"--critic-probe measures TD3 and DDPG critics, not --algo {args.algo}")
    if args.ray is not None:
        if args.jobs != 1:
            raise UserError("--jobs is for local runs; with --ray, Ray runs as many as the cluster has CPUs")
        if args.gpus_per_run < 0:
            raise UserError(f"--gpus-per-run must be >= 0, got {args.gpus_per_run}")
    elif args.gpus_per_run:
        raise UserError("--gpus-per-run needs --ray (local runs train on the CPU)")
    # Only now: they import torch and SB3 (seconds), which a mistake in the flags must not wait for.
    from sb3_fer.benchmark.ray_executor import RayOptions
    from sb3_fer.benchmark.results_dir import ResultsDir
    from sb3_fer.benchmark.runner import plan_runs, run_benchmark
    from sb3_fer.checkpoint import TrainingInterrupted

    ray = None if args.ray is None else RayOptions(address=args.ray or None, gpus_per_run=args.gpus_per_run)
    specs = plan_runs(
        args.algo,
        args.env,
        args.buffers,
        args.seeds,
        args.n_timesteps,
        args.eval_freq,
        args.eval_episodes,
        args.conf,
        args.shard,
        args.hyperparams,
        args.critic_probe,
    )
    results = ResultsDir(args.output, args.checkpoint_dir)
    if args.status:
        print_status(specs, results, args.checkpoint_freq)
        return 0
    try:  # run_benchmark resolves (and so validates) every run's entry before any trains
        summaries = run_benchmark(
            specs,
            results,
            args.jobs,
            args.discard_mismatched,
            checkpoint_freq=args.checkpoint_freq,
            ray=ray,
            max_runs=args.max_runs,
        )
    except TrainingInterrupted as stop:
        print(f"sb3-fer bench: {stop}; rerun the same command to resume", file=sys.stderr)
        return 128 + stop.signum
    return 0 if summaries is not None else 1
