"""SAC-FER as in the paper on Ant-v5: sb3_fer.SAC adds the KL-distance term (eq. 18) to the actor loss.

Usage: python examples/sac_fer_kl_ant.py --steps 1000000
"""

import argparse

from stable_baselines3.common.evaluation import evaluate_policy

from sb3_fer import SAC, FERReplayBuffer


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--learning-starts", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--eval-episodes", type=int, default=5)
    args = parser.parse_args(argv)

    model = SAC(
        "MlpPolicy",
        "Ant-v5",
        replay_buffer_class=FERReplayBuffer,
        replay_buffer_kwargs=dict(beta1=1 / 3, d_kl_mid=1.0),  # d_kl_mid: the local window adjustment (eq. 17)
        kl_coef=1.0,  # weight of the KL-distance term
        d_kl_max=5.0,  # per-sample clamp of the KL (paper: 5)
        buffer_size=min(1_000_000, args.steps),
        learning_starts=args.learning_starts,
        seed=args.seed,
    )
    model.learn(args.steps, progress_bar=True)
    mean, std = evaluate_policy(model, model.get_env(), n_eval_episodes=args.eval_episodes)
    print(f"Ant-v5, SAC-FER with KL term: {mean:.1f} +/- {std:.1f}")


if __name__ == "__main__":
    main()
