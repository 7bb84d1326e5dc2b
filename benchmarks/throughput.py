"""Training throughput (env steps per second) of SAC with each buffer, side by side in one process.

Every configuration is built on Hopper-v5 with the paper's SAC settings (256-256, batch 256, buffer
1e6), warmed up past ``learning_starts``, then trained in alternating chunks (the order reversed every
other round) so that machine noise hits all alike. Reported per configuration: its median env steps/s
over the rounds, and against the reference (``--reference``, default stock SAC + uniform) the median
over rounds of the per-round ratio of the reference's time to its own (= its env steps per second
relative to the reference's), with that ratio's interquartile range. ``--clock cpu`` times by the
process's CPU time instead of the wall clock: on a machine shared with other work, time spent
descheduled then counts for nothing.
Run: ``python benchmarks/throughput.py --help``; ``--configs stock-fer fer-window --reference stock-fer``
measures the default SAC-FER against stock SAC on the same buffer alone.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import stable_baselines3 as sb3
import torch as th
from stable_baselines3.common.env_util import make_vec_env

import sb3_fer
from sb3_fer.zoo.variants import variant_kwargs

# Each configuration names what it measures, whatever the package's defaults are: the default SAC-FER
# (window only since 0.2.0) and the paper's are separate rows.
CONFIGS = {
    "stock-uniform": ("stock SAC + uniform", sb3.SAC, {}),
    "stock-fer": ("stock SAC + FERReplayBuffer", sb3.SAC, {"replay_buffer_class": sb3_fer.FERReplayBuffer}),
    "fer-window": ("sb3_fer.SAC + FER, default (window only)", sb3_fer.SAC, variant_kwargs("fer-window")),
    # What the default cost before kl_diagnostics: the behaviour policy stored, KLs computed and logged.
    "fer-window-kl-diagnostics": (
        "sb3_fer.SAC + FER, window only, kl_diagnostics",
        sb3_fer.SAC,
        {**variant_kwargs("fer-window"), "kl_diagnostics": True},
    ),
    "fer-paper": ("sb3_fer.SAC + FER, fer-paper (eq. 17, 18)", sb3_fer.SAC, variant_kwargs("fer-paper")),
    "per": ("sb3_fer.SAC + PERReplayBuffer", sb3_fer.SAC, {"replay_buffer_class": sb3_fer.PERReplayBuffer}),
}
DEFAULT_CONFIGS = ("stock-uniform", "stock-fer", "fer-window", "fer-paper", "per")


def build(algo, kwargs, env_id: str, learning_starts: int):
    return algo(
        "MlpPolicy",
        make_vec_env(env_id, n_envs=1, seed=0),
        learning_rate=3e-4,
        buffer_size=1_000_000,
        learning_starts=learning_starts,
        batch_size=256,
        tau=0.005,
        gamma=0.99,
        policy_kwargs={"net_arch": [256, 256]},
        seed=0,
        device="cpu",
        **kwargs,
    )


def measure(models: dict, warmup: int, chunk: int, rounds: int, clock=time.perf_counter) -> dict[str, list[float]]:
    """Seconds per env step of each model in each of ``rounds`` alternating chunks, after a warm-up."""
    for model in models.values():
        model.learn(warmup)
    seconds: dict[str, list[float]] = {name: [] for name in models}
    for round_index in range(rounds):
        # Reversed every other round: whatever the position in a round costs, each pays it alike.
        order = list(models) if round_index % 2 == 0 else list(reversed(models))
        for name in order:
            start = clock()
            models[name].learn(chunk, reset_num_timesteps=False)
            seconds[name].append((clock() - start) / chunk)
    return seconds


def print_table(seconds: dict[str, list[float]], reference: str, title: str) -> None:
    """Median env steps per second of every configuration, and its per-round ratio to ``reference``'s."""
    print(title)
    header = f"{'configuration':<48}{'env steps/s':>12}{'ratio':>8}{'IQR':>16}"
    print(f"{header}   (ratio: env steps/s vs {CONFIGS[reference][0]}, median over rounds)")
    for name, times in seconds.items():
        ratios = np.asarray(seconds[reference]) / np.asarray(times)
        low, high = np.percentile(ratios, [25, 75])
        print(
            f"{CONFIGS[name][0]:<48}{1 / statistics.median(times):>12.1f}"
            f"{statistics.median(ratios):>8.3f}{f'{low:.3f}-{high:.3f}':>16}"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="Hopper-v5")
    parser.add_argument("--warmup", type=int, default=1500, help="steps before timing (past learning_starts)")
    parser.add_argument("--chunk", type=int, default=400, help="env steps per timed chunk")
    parser.add_argument("--rounds", type=int, default=6)
    parser.add_argument("--configs", nargs="+", choices=list(CONFIGS), default=list(DEFAULT_CONFIGS))
    parser.add_argument("--reference", choices=list(CONFIGS), default="stock-uniform", help="one of --configs")
    parser.add_argument("--clock", choices=["wall", "cpu"], default="wall", help="wall clock or process CPU time")
    args = parser.parse_args()
    if args.reference not in args.configs:
        parser.error(f"--reference {args.reference} is not among --configs")
    th.set_num_threads(1)
    models = {}
    for name in args.configs:
        _, algo, kwargs = CONFIGS[name]
        models[name] = build(algo, kwargs, args.env, learning_starts=args.warmup // 2)
    clock = time.process_time if args.clock == "cpu" else time.perf_counter
    seconds = measure(models, args.warmup, args.chunk, args.rounds, clock)
    title = (
        f"{args.env}: {args.rounds} rounds x {args.chunk} steps after {args.warmup} warm-up steps, one thread, "
        f"{args.clock} clock"
    )
    print_table(seconds, args.reference, title)


if __name__ == "__main__":
    main()
