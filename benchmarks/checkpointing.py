"""The cost of ``sb3_fer.checkpoint``: seconds and disk per checkpoint, and env steps/s with and without.

SAC-FER (``sb3_fer.SAC``, the paper's settings: 256-256, batch 256, buffer 1e6) on Hopper-v5.

1. Seconds and bytes of one checkpoint (``ResumableCheckpoint.save``: model zip, buffer, envs, RNGs,
   written and fsynced) with the 1e6 buffer filled to each of ``--fills`` rows (random contents; a
   buffer not yet full is written up to ``pos`` only). Median of ``--repeats``.
2. Training throughput, side by side in one process: the same model trained in alternating chunks of
   ``--chunk`` steps with a checkpoint after every chunk and without, so that machine noise hits both
   alike. The ratio is the env steps/s with checkpoints over the steps/s without.

Run: ``python benchmarks/checkpointing.py --help``.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import torch as th
from stable_baselines3.common.env_util import make_vec_env

import sb3_fer
from sb3_fer.checkpoint import ResumableCheckpoint


def build(learning_starts: int) -> sb3_fer.SAC:
    return sb3_fer.SAC(
        "MlpPolicy",
        make_vec_env("Hopper-v5", n_envs=1, seed=0),
        buffer_size=1_000_000,
        learning_starts=learning_starts,
        batch_size=256,
        policy_kwargs={"net_arch": [256, 256]},
        replay_buffer_class=sb3_fer.FERReplayBuffer,
        seed=0,
        device="cpu",
    )


def fill(model: sb3_fer.SAC, rows: int) -> None:
    """Random contents in the first ``rows`` rows of every row array, as if ``rows`` steps were stored."""
    buffer = model.replay_buffer
    rng = np.random.default_rng(0)
    for name in ("observations", "next_observations", "actions", "rewards", "behaviour_mean", "behaviour_log_std"):
        array = getattr(buffer, name)
        if array is None:  # the behaviour policy, stored only for eq. 17/18 or kl_diagnostics
            continue
        array[:rows] = rng.standard_normal(array[:rows].shape, dtype=np.float32)
    buffer.pos, buffer.full = rows % buffer.buffer_size, rows >= buffer.buffer_size


def checkpoint_cost(model: sb3_fer.SAC, root: Path, repeats: int) -> tuple[float, int]:
    """Median seconds of one ``save()`` and the bytes of the checkpoint it wrote."""
    checkpoint = ResumableCheckpoint(root, save_freq=1, handle_signals=False)
    checkpoint.init_callback(model)
    times = []
    for repeat in range(repeats):
        model.num_timesteps = repeat + 1  # a new step directory each time; the previous one is pruned
        start = time.perf_counter()
        path = checkpoint.save()
        times.append(time.perf_counter() - start)
    return statistics.median(times), sum(p.stat().st_size for p in path.iterdir())


def throughput(chunk: int, rounds: int, root: Path, rows: int = 0) -> tuple[float, float]:
    """Median seconds per env step without and with a checkpoint after every ``chunk`` steps, with the
    buffer holding ``rows`` random rows (0: only what training stored) so each checkpoint writes them."""
    model = build(learning_starts=1000)
    model.learn(1000 + chunk)  # past learning_starts: every later step trains
    if rows:
        fill(model, rows)
    checkpoint = ResumableCheckpoint(root, save_freq=1, handle_signals=False)
    checkpoint.init_callback(model)
    per_step: dict[bool, list[float]] = {False: [], True: []}
    for _ in range(rounds):
        for with_checkpoint in (False, True):
            start = time.perf_counter()
            model.learn(chunk, reset_num_timesteps=False)
            if with_checkpoint:
                checkpoint.save()
            per_step[with_checkpoint].append((time.perf_counter() - start) / chunk)
    return statistics.median(per_step[False]), statistics.median(per_step[True])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fills", type=int, nargs="+", default=[100_000, 1_000_000], help="rows stored")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--chunk", type=int, default=2000, help="env steps between checkpoints in part 2")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--throughput-fill", type=int, default=0, help="rows stored during part 2 (0: ~3000)")
    parser.add_argument("--dir", type=Path, default=None, help="where to write (default: a temporary dir)")
    args = parser.parse_args()
    th.set_num_threads(1)
    root = Path(tempfile.mkdtemp(dir=args.dir, prefix="sb3-fer-checkpointing-"))
    try:
        print(f"checkpoints written under {root}")
        print("| rows stored (of 1e6) | seconds per checkpoint | disk per checkpoint (MB) |")
        print("|---|---|---|")
        model = build(learning_starts=100)
        model.learn(1)  # sets up the logger and _last_obs as learn() leaves them
        for rows in args.fills:
            fill(model, rows)
            seconds, size = checkpoint_cost(model, root / f"fill-{rows}", args.repeats)
            print(f"| {rows:,} | {seconds:.2f} | {size / 1e6:.0f} |", flush=True)
        del model
        without, with_checkpoint = throughput(args.chunk, args.rounds, root / "throughput", args.throughput_fill)
        held = args.throughput_fill or f"~{1000 + args.chunk}"
        print(
            f"\nenv steps/s, a checkpoint every {args.chunk} steps (buffer holding {held} rows): "
            f"without {1 / without:.1f}, with {1 / with_checkpoint:.1f}, ratio {without / with_checkpoint:.3f}"
        )
    finally:
        shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
