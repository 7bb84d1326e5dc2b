"""Tune FER's beta1 (and SAC-FER's d_kl_max) with Optuna through ``sb3-fer tune``, run in-process.

Same as ``sb3-fer tune --algo sac --env Pendulum-v1 -n 5000 --n-trials 20 -f logs/tune``; the best
entry lands in logs/tune/best_sac_Pendulum-v1.yml, the study in logs/tune/optuna.db.

Usage: python examples/tune_beta1.py --steps 5000 --trials 20
"""

import argparse

from sb3_fer.cli.main import main as sb3_fer


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=5_000, help="training steps per trial")
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--learning-starts", type=int, default=1_000)
    parser.add_argument("--eval-episodes", type=int, default=5)
    parser.add_argument("--log-folder", default="logs/tune")
    args = parser.parse_args(argv)

    return sb3_fer(
        ["tune", "--algo", "sac", "--env", "Pendulum-v1", "-n", str(args.steps), "--n-trials", str(args.trials)]
        + ["--eval-episodes", str(args.eval_episodes), "-f", args.log_folder]
        + ["-params", f"learning_starts:{args.learning_starts}"]
    )


if __name__ == "__main__":
    raise SystemExit(main())
