"""Sampling cost of the package's buffers against their references, measured interleaved in one process.

Each reference and candidate is timed in alternating rounds on the same Hopper-sized buffer (obs 11,
act 3; 1e6 transitions unless ``--size`` says otherwise), batch 256, so that machine noise hits both
alike; the figure reported is the median over rounds of the ratio to the reference timed in the same
round.
Run: ``make bench-sampling`` (or ``python benchmarks/sampling.py --help``).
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

from sb3_fer import (
    CUERReplayBuffer,
    FERReplayBuffer,
    LAPReplayBuffer,
    PERReplayBuffer,
    TruncatedGeometricReplayBuffer,
)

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


def time_interleaved(candidates: dict[str, Callable[[], object]], rounds: int, calls: int) -> dict[str, list[float]]:
    """Seconds per call of each candidate in each of ``rounds`` alternating rounds of ``calls`` calls."""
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
    return per_round


def bench_recency(size: int, batch: int, rounds: int, calls: int) -> dict[str, list[float]]:
    """The samplers that choose rows by age (FER, truncated geometric) against SB3's uniform sample."""
    uniform = filled(ReplayBuffer, size)
    fer = filled(FERReplayBuffer, size)
    tgeom = filled(TruncatedGeometricReplayBuffer, size)
    return time_interleaved(
        {
            "SB3 ReplayBuffer.sample": lambda: uniform.sample(batch),
            "FERReplayBuffer.sample": lambda: fer.sample(batch),
            "TruncatedGeometricReplayBuffer.sample": lambda: tgeom.sample(batch),
        },
        rounds,
        calls,
    )


def bench_per(size: int, batch: int, rounds: int, calls: int) -> dict[str, list[float]] | None:
    """Our PER, LAP and CUER buffers against cpprb's PER: a sample as torch tensors plus its priority update.

    PER and LAP feed TD errors back with ``update_priorities``; CUER updates its priorities inside
    ``sample()``, so its sample is the whole cost.
    """
    try:
        import cpprb
    except ImportError:
        print("\nPER vs cpprb: skipped, cpprb is not installed (pip install 'sb3-fer[bench]')")
        return None
    per = filled(PERReplayBuffer, size)
    per.reset_priorities()
    reference = cpprb.PrioritizedReplayBuffer(
        size,
        {"obs": {"shape": OBS_DIM}, "act": {"shape": ACT_DIM}, "rew": {}, "next_obs": {"shape": OBS_DIM}, "done": {}},
        alpha=per.alpha,
        eps=per.eps,
    )
    # Same transitions at the same index (n_envs = 1: our leaf i is row i) and the same non-uniform
    # priorities, so both sample from one distribution.
    reference.add(
        obs=per.observations[:, 0],
        act=per.actions[:, 0],
        rew=per.rewards[:, 0],
        next_obs=per.next_observations[:, 0],
        done=per.dones[:, 0],
    )
    rng = np.random.default_rng(1)
    initial = rng.exponential(size=size)
    per.update_priorities(np.arange(size), initial)  # ids are leaves: no slot has been reused yet
    reference.update_priorities(np.arange(size), initial)
    assert np.isclose(per.tree.total, np.sum((initial + per.eps) ** per.alpha))
    lap = filled(LAPReplayBuffer, size)
    lap.reset_priorities()
    lap.update_priorities(np.arange(size), initial)
    cuer = filled(CUERReplayBuffer, size)
    cuer.tree.build(per.tree.get(np.arange(size)))  # the same non-uniform distribution to draw from
    td_errors = rng.standard_normal(batch)
    abs_td_errors = np.abs(td_errors)

    def ours() -> None:
        samples = per.sample(batch)
        per.update_priorities(samples.ids, td_errors)

    def theirs() -> None:
        samples = reference.sample(batch, beta=per.beta)
        batch_tensors = {key: th.as_tensor(value) for key, value in samples.items() if key != "indexes"}
        batch_tensors["weights"] = batch_tensors["weights"].reshape(-1, 1)
        reference.update_priorities(samples["indexes"], abs_td_errors)

    def lap_step() -> None:
        samples = lap.sample(batch)
        lap.update_priorities(samples.ids, td_errors)

    return time_interleaved(
        {
            "cpprb sample + torch + update_priorities": theirs,
            "PERReplayBuffer sample + update_priorities": ours,
            "LAPReplayBuffer sample + update_priorities": lap_step,
            "CUERReplayBuffer sample (decay included)": lambda: cuer.sample(batch),
        },
        rounds,
        calls,
    )


def report(title: str, per_round: dict[str, list[float]], reference: str) -> None:
    """Median time per call, and the median over rounds of the ratio to the reference in the same round."""
    print(f"\n{title}")
    for name, times in per_round.items():
        ratios = [t / r for t, r in zip(times, per_round[reference])]
        low, high = np.percentile(ratios, [25, 75])
        print(
            f"  {name:<45} {statistics.median(times) * 1e6:8.1f} us   "
            f"ratio {statistics.median(ratios):.3f} (IQR {low:.3f}-{high:.3f})"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--size", type=int, nargs="+", default=[1_000_000], help="buffer sizes, e.g. 10000 100000 1000000"
    )
    parser.add_argument("--batch", type=int, default=256)
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--calls", type=int, default=300)
    args = parser.parse_args()
    th.set_num_threads(1)
    shape = f"(obs {OBS_DIM}, act {ACT_DIM})"
    for size in args.size:
        print(f"\nbuffer {size} x {shape}, batch {args.batch}, {args.rounds} rounds x {args.calls}")
        recency = bench_recency(size, args.batch, args.rounds, args.calls)
        report("FER and tgeom vs uniform", recency, "SB3 ReplayBuffer.sample")
        per_times = bench_per(size, args.batch, args.rounds, args.calls)
        if per_times is not None:
            report("PER, LAP and CUER vs cpprb's PER", per_times, "cpprb sample + torch + update_priorities")


if __name__ == "__main__":
    main()
