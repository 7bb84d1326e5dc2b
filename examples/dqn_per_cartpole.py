"""DQN with prioritized replay and 3-step returns on CartPole-v1: what SB3 itself does not ship.

sb3_fer.DQN weights its Huber loss by PER's importance weights, feeds |Q(s, a) - y| back as priorities,
anneals beta to 1, and hands n_steps to the buffer, which computes n-step returns at sample time.

Usage: python examples/dqn_per_cartpole.py --steps 50000
"""

import argparse

from stable_baselines3.common.evaluation import evaluate_policy

from sb3_fer import DQN, PERReplayBuffer


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=50_000)
    parser.add_argument("--learning-starts", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--eval-episodes", type=int, default=10)
    args = parser.parse_args(argv)

    model = DQN(
        "MlpPolicy",
        "CartPole-v1",
        replay_buffer_class=PERReplayBuffer,
        n_steps=3,  # passed on to the buffer together with gamma
        learning_rate=2.3e-3,
        batch_size=64,
        buffer_size=100_000,
        learning_starts=args.learning_starts,
        target_update_interval=10,
        train_freq=256,
        gradient_steps=128,
        exploration_fraction=0.16,
        exploration_final_eps=0.04,
        policy_kwargs=dict(net_arch=[256, 256]),
        seed=args.seed,
    )
    model.learn(args.steps, progress_bar=True)
    mean, std = evaluate_policy(model, model.get_env(), n_eval_episodes=args.eval_episodes)
    print(f"CartPole-v1, DQN + PER, 3-step returns: {mean:.1f} +/- {std:.1f}")


if __name__ == "__main__":
    main()
