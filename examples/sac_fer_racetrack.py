"""SAC-FER driving on highway-env's racetrack-v1 (continuous steering from an occupancy grid).

The paper's driving task is lane keeping in CARLA; racetrack is a light stand-in.

Usage: python examples/sac_fer_racetrack.py --steps 100000
"""

import argparse

import gymnasium as gym
import highway_env
from stable_baselines3.common.evaluation import evaluate_policy

from sb3_fer import SAC, FERReplayBuffer

gym.register_envs(highway_env)  # highway-env's ids exist only once it is registered


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100_000)
    parser.add_argument("--learning-starts", type=int, default=5_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--eval-episodes", type=int, default=3)
    args = parser.parse_args(argv)

    model = SAC(
        "MlpPolicy",  # flattens the (2, 12, 12) occupancy grid
        gym.make("racetrack-v1"),
        replay_buffer_class=FERReplayBuffer,
        replay_buffer_kwargs=dict(beta1=1 / 3),
        buffer_size=min(1_000_000, args.steps),
        learning_starts=args.learning_starts,
        seed=args.seed,
    )
    model.learn(args.steps, progress_bar=True)
    mean, std = evaluate_policy(model, model.get_env(), n_eval_episodes=args.eval_episodes)
    print(f"racetrack-v1, SAC-FER: {mean:.1f} +/- {std:.1f}")


if __name__ == "__main__":
    main()
