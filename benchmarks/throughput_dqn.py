"""Training throughput of DQN with PER against stock DQN, side by side in one process.

``sb3_fer.DQN`` + ``PERReplayBuffer`` (IS-weighted loss, priority updates) and stock DQN + SB3's
``ReplayBuffer`` are built on the same env with rl-zoo's DQN settings, warmed up past
``learning_starts``, then trained in alternating chunks so that machine noise hits both alike.
Reported: median seconds per env step over the rounds, and stock DQN's time over each
configuration's (= env steps per second relative to stock DQN). ``--env CartPole-v1`` measures the
MLP case, ``--env PongNoFrameskip-v4`` the CNN case (AtariWrapper + 4 stacked frames).
Run: ``python benchmarks/throughput_dqn.py --help``.
"""

from __future__ import annotations

import argparse

import stable_baselines3 as sb3
import torch as th
from stable_baselines3.common.buffers import ReplayBuffer
from throughput import measure, print_table  # benchmarks/ is on sys.path when run as a script

import sb3_fer
from sb3_fer.zoo.builder import make_env_pair
from sb3_fer.zoo.resolve import resolve_config

CONFIGS = {
    "stock DQN + uniform": (sb3.DQN, ReplayBuffer, {}),
    "sb3_fer.DQN + PERReplayBuffer": (sb3_fer.DQN, sb3_fer.PERReplayBuffer, {}),
    "sb3_fer.DQN + FERReplayBuffer": (sb3_fer.DQN, sb3_fer.FERReplayBuffer, {}),
    "sb3_fer.DQN + PER, n_steps=3": (sb3_fer.DQN, sb3_fer.PERReplayBuffer, {"n_steps": 3}),
}


def build(algo, buffer_class, extra, env_id: str, learning_starts: int, buffer_size: int):
    config = resolve_config("dqn", env_id, buffer="uniform", params=[f"buffer_size:{buffer_size}"])
    kwargs = {**config.model_kwargs, "learning_starts": learning_starts, **extra}
    env, _ = make_env_pair(env_id, config, seed=0, with_eval=False)
    return algo(config.policy, env, replay_buffer_class=buffer_class, seed=0, device="cpu", **kwargs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="CartPole-v1")
    parser.add_argument("--warmup", type=int, default=2000, help="steps before timing (past learning_starts)")
    parser.add_argument("--chunk", type=int, default=1000, help="env steps per timed chunk")
    parser.add_argument("--rounds", type=int, default=6)
    parser.add_argument("--buffer-size", type=int, default=100_000)
    args = parser.parse_args()
    th.set_num_threads(1)
    models = {name: build(*config, args.env, args.warmup // 2, args.buffer_size) for name, config in CONFIGS.items()}
    seconds = measure(models, args.warmup, args.chunk, args.rounds)
    title = f"{args.env}: {args.rounds} rounds x {args.chunk} steps after {args.warmup} warm-up steps, one thread"
    print_table(seconds, "stock DQN + uniform", title)


if __name__ == "__main__":
    main()
