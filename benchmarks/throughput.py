"""Training throughput (env steps per second) of SAC with each buffer, side by side in one process.

Every configuration is built on Hopper-v5 with the paper's SAC settings (256-256, batch 256, buffer
1e6), warmed up past ``learning_starts``, then trained in alternating chunks so that machine noise
hits all alike. Reported: median seconds per env step over the rounds, and the ratio of stock SAC's
time to each configuration's (= its env steps per second relative to stock SAC).
Run: ``python benchmarks/throughput.py --help``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import stable_baselines3 as sb3
import torch as th
from stable_baselines3.common.env_util import make_vec_env

import sb3_fer
from sb3_fer.zoo.variants import variant_kwargs

# Each configuration names what it measures, whatever the package's defaults are: the default SAC-FER
# (window only since 0.2.0) and the paper's are separate rows.
CONFIGS = {
    "stock SAC + uniform": (sb3.SAC, {}),
    "stock SAC + FERReplayBuffer": (sb3.SAC, {"replay_buffer_class": sb3_fer.FERReplayBuffer}),
    "sb3_fer.SAC + FER, default (window only)": (sb3_fer.SAC, variant_kwargs("fer-window")),
    "sb3_fer.SAC + FER, fer-paper (eq. 17, 18)": (sb3_fer.SAC, variant_kwargs("fer-paper")),
    "sb3_fer.SAC + PERReplayBuffer": (sb3_fer.SAC, {"replay_buffer_class": sb3_fer.PERReplayBuffer}),
}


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


def measure(models: dict, warmup: int, chunk: int, rounds: int) -> dict[str, list[float]]:
    """Seconds per env step of each model in each of ``rounds`` alternating chunks, after a warm-up."""
    for model in models.values():
        model.learn(warmup)
    seconds: dict[str, list[float]] = {name: [] for name in models}
    for _ in range(rounds):
        for name, model in models.items():
            start = time.perf_counter()
            model.learn(chunk, reset_num_timesteps=False)
            seconds[name].append((time.perf_counter() - start) / chunk)
    return seconds


def print_table(seconds: dict[str, list[float]], reference: str, title: str) -> None:
    """Median env steps per second of every configuration, and its ratio to ``reference``'s."""
    base = statistics.median(seconds[reference])
    print(title)
    print(f"{'configuration':<46}{'env steps/s':>12}{'vs ' + reference:>30}")
    for name, times in seconds.items():
        per_step = statistics.median(times)
        print(f"{name:<46}{1 / per_step:>12.1f}{base / per_step:>30.3f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="Hopper-v5")
    parser.add_argument("--warmup", type=int, default=1500, help="steps before timing (past learning_starts)")
    parser.add_argument("--chunk", type=int, default=400, help="env steps per timed chunk")
    parser.add_argument("--rounds", type=int, default=6)
    args = parser.parse_args()
    th.set_num_threads(1)
    models = {name: build(*config, args.env, learning_starts=args.warmup // 2) for name, config in CONFIGS.items()}
    seconds = measure(models, args.warmup, args.chunk, args.rounds)
    title = f"{args.env}: {args.rounds} rounds x {args.chunk} steps after {args.warmup} warm-up steps, one thread"
    print_table(seconds, "stock SAC + uniform", title)


if __name__ == "__main__":
    main()
