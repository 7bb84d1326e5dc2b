"""Sampling cost of the package's buffers against their references, measured interleaved in one process.

Each reference and candidate is timed in alternating rounds on the same 1e6-transition Hopper-sized
buffer (obs 11, act 3), batch 256, so that machine noise hits both alike; the figure reported is the
ratio of medians. Run: ``make bench-sampling`` (or ``python benchmarks/sampling.py --help``).
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer

from sb3_fer import FERReplayBuffer

OBS_DIM, ACT_DIM = 11, 3


def filled(buffer_class: type[ReplayBuffer], size: int, **kwargs) -> ReplayBuffer:
    """A buffer of ``buffer_class`` completely filled (wrapped once) with random Hopper-sized data."""
    obs_space = spaces.Box(-np.inf, np.inf, (OBS_DIM,), np.float32)
    act_space = spaces.Box(-1, 1, (ACT_DIM,), np.float32)
    buffer = buffer_class(size, obs_space, act_space, device="cpu", **kwargs)
    rng = np.random.default_rng(0)
    buffer.observations[:] = rng.standard_normal(buffer.observations.shape, dtype=np.float32)
    buffer.next_observations[:] = rng.standard_normal(buffer.next_observations.shape, dtype=np.float32)
    buffer.actions[:] = rng.uniform(-1, 1, buffer.actions.shape).astype(np.float32)
    buffer.rewards[:] = rng.standard_normal(buffer.rewards.shape, dtype=np.float32)
    buffer.full, buffer.pos = True, size // 3
    return buffer


def time_interleaved(
    candidates: dict[str, Callable[[], object]], rounds: int, calls: int
) -> dict[str, float]:
    """Median seconds per call of each candidate over ``rounds`` alternating rounds of ``calls`` calls."""
    per_round: dict[str, list[float]] = {name: [] for name in candidates}
    for fn in candidates.values():  # warm-up
        for _ in range(20):
            fn()
    for _ in range(rounds):
        for name, fn in candidates.items():
            start = time.perf_counter()
            for _ in range(calls):
                fn()
            per_round[name].append((time.perf_counter() - start) / calls)
    return {name: statistics.median(times) for name, times in per_round.items()}


def bench_fer(size: int, batch: int, rounds: int, calls: int) -> dict[str, float]:
    uniform = filled(ReplayBuffer, size)
    fer = filled(FERReplayBuffer, size)
    return time_interleaved(
        {"SB3 ReplayBuffer.sample": lambda: uniform.sample(batch), "FERReplayBuffer.sample": lambda: fer.sample(batch)},
        rounds,
        calls,
    )


def report(title: str, times: dict[str, float], reference: str) -> None:
    print(f"\n{title}")
    for name, seconds in times.items():
        print(f"  {name:<45} {seconds * 1e6:8.1f} us   ratio {seconds / times[reference]:.3f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=1_000_000)
    parser.add_argument("--batch", type=int, default=256)
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--calls", type=int, default=300)
    args = parser.parse_args()
    th.set_num_threads(1)
    print(f"buffer {args.size} x (obs {OBS_DIM}, act {ACT_DIM}), batch {args.batch}, {args.rounds} rounds x {args.calls}")
    report("FER vs uniform", bench_fer(args.size, args.batch, args.rounds, args.calls), "SB3 ReplayBuffer.sample")


if __name__ == "__main__":
    main()
