"""Stock Stable-Baselines3 SAC with FER as a drop-in replay buffer, on Hopper-v5.

Usage: python examples/stock_sac_fer_hopper.py --steps 1000000
"""

import argparse

from stable_baselines3 import SAC
from stable_baselines3.common.evaluation import evaluate_policy

from sb3_fer import FERReplayBuffer


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--learning-starts", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--eval-episodes", type=int, default=5)
    args = parser.parse_args(argv)

    model = SAC(
        "MlpPolicy",
        "Hopper-v5",
        replay_buffer_class=FERReplayBuffer,
        replay_buffer_kwargs=dict(beta1=1 / 3),  # the window's width relative to the buffer (paper: 1/3)
        buffer_size=min(1_000_000, args.steps),
        learning_starts=args.learning_starts,
        seed=args.seed,
    )
    model.learn(args.steps, progress_bar=True)
    mean, std = evaluate_policy(model, model.get_env(), n_eval_episodes=args.eval_episodes)
    print(f"Hopper-v5, stock SAC + FER: {mean:.1f} +/- {std:.1f}")


if __name__ == "__main__":
    main()
