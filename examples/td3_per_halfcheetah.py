"""TD3 with prioritized experience replay (PER, Schaul et al. 2016) on HalfCheetah-v5, a baseline of the paper.

sb3_fer.TD3 weights the critic loss by PER's importance weights and feeds TD errors back as priorities.

Usage: python examples/td3_per_halfcheetah.py --steps 1000000
"""

import argparse

import numpy as np
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.noise import NormalActionNoise

from sb3_fer import TD3, PERReplayBuffer


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--learning-starts", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--eval-episodes", type=int, default=5)
    args = parser.parse_args(argv)

    model = TD3(
        "MlpPolicy",
        "HalfCheetah-v5",
        replay_buffer_class=PERReplayBuffer,
        replay_buffer_kwargs=dict(alpha=0.6, beta0=0.4),  # beta is annealed from beta0 to 1 over the run
        action_noise=NormalActionNoise(np.zeros(6), 0.1 * np.ones(6)),
        buffer_size=min(1_000_000, args.steps),
        learning_starts=args.learning_starts,
        seed=args.seed,
    )
    model.learn(args.steps, progress_bar=True)
    mean, std = evaluate_policy(model, model.get_env(), n_eval_episodes=args.eval_episodes)
    print(f"HalfCheetah-v5, TD3 + PER: {mean:.1f} +/- {std:.1f}")


if __name__ == "__main__":
    main()
