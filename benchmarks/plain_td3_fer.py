"""TD3 + ``FERReplayBuffer`` in a plain SB3 script, beside the bench's run of the same seed and settings.

Nothing of the package's bench, zoo or CLI is used: stock ``stable_baselines3.TD3``, the td3.yml MuJoCo
entry's values written out by hand, ``make_vec_env`` envs (evaluation env seeded ``seed + 10000``, as
the bench seeds it), an evaluation before training and every ``--eval-freq`` steps (10 deterministic
episodes). It prints each evaluation and, given the bench's ``results.csv``, compares them row by row
with that run's: equal returns mean that the bench trains and evaluates what the script does.

    python benchmarks/plain_td3_fer.py --seed 3 -n 20000 \\
        --compare benchmarks/results/halfcheetah-td3-100k-seeds3456/results.csv
"""

from __future__ import annotations

import argparse
import csv

import numpy as np
import torch as th
from stable_baselines3 import TD3
from stable_baselines3.common.callbacks import BaseCallback, EvalCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.noise import NormalActionNoise

from sb3_fer.buffers import FERReplayBuffer


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="HalfCheetah-v5")
    parser.add_argument("--seed", type=int, default=3)
    parser.add_argument("-n", "--n-timesteps", type=int, default=100_000)
    parser.add_argument("--eval-freq", type=int, default=5000)
    parser.add_argument("--buffer", choices=("fer", "uniform"), default="fer")
    parser.add_argument("--compare", help="the bench's results.csv holding the same run")
    args = parser.parse_args()
    th.set_num_threads(1)

    env = make_vec_env(args.env, n_envs=1, seed=args.seed)
    eval_env = make_vec_env(args.env, n_envs=1, seed=args.seed + 10_000)
    n_actions = env.action_space.shape[0]
    buffer = dict(replay_buffer_class=FERReplayBuffer, replay_buffer_kwargs=dict(beta1=1 / 3))
    model = TD3(
        "MlpPolicy",
        env,
        learning_rate=3e-4,
        buffer_size=1_000_000,
        learning_starts=10_000,
        batch_size=256,
        tau=0.005,
        gamma=0.99,
        train_freq=1,
        gradient_steps=1,
        action_noise=NormalActionNoise(np.zeros(n_actions), 0.1 * np.ones(n_actions)),
        policy_kwargs=dict(net_arch=[256, 256]),
        seed=args.seed,
        device="cpu",
        **(buffer if args.buffer == "fer" else {}),
    )
    rows = []

    def record(step: int, mean: float) -> None:
        rows.append((step, mean))
        print(f"step {step:>8d}  return {mean:9.4f}", flush=True)

    class Record(BaseCallback):
        def _on_step(self) -> bool:
            assert isinstance(self.parent, EvalCallback)
            record(self.num_timesteps, float(self.parent.last_mean_reward))
            return True

    mean, _ = evaluate_policy(model, eval_env, n_eval_episodes=10, deterministic=True)
    record(0, float(mean))
    evaluation = EvalCallback(eval_env, n_eval_episodes=10, eval_freq=args.eval_freq, callback_after_eval=Record())
    model.learn(args.n_timesteps, callback=evaluation)
    if rows[-1][0] != model.num_timesteps:
        mean, _ = evaluate_policy(model, eval_env, n_eval_episodes=10, deterministic=True)
        record(model.num_timesteps, float(mean))

    if args.compare:
        with open(args.compare, newline="") as stream:
            bench = {
                int(row["step"]): float(row["return"])
                for row in csv.DictReader(stream)
                if row["env"] == args.env and row["buffer"] == args.buffer and int(row["seed"]) == args.seed
            }
        same = 0
        for step, mean in rows:
            theirs = bench.get(step)
            # The bench writes returns with 4 decimals.
            verdict = "missing" if theirs is None else ("equal" if abs(theirs - round(mean, 4)) < 5e-5 else "DIFFERENT")
            same += verdict == "equal"
            shown = float("nan") if theirs is None else theirs
            print(f"step {step:>8d}  script {mean:10.4f}  bench {shown:10.4f}  {verdict}")
        print(f"{same} of {len(rows)} evaluations equal to the bench's")


if __name__ == "__main__":
    main()
