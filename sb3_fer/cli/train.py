"""``sb3-fer train``: train one agent from a zoo-style hyperparameter entry, as rl-baselines3-zoo does.

Its flags shared with ``tune`` and ``bench`` are ``sb3_fer.cli.common``'s; all three turn them into a
``RunConfig`` with ``sb3_fer.zoo.resolve.resolve_config``.
"""

from __future__ import annotations

import argparse
import csv
import shutil
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

# Nothing here may import torch or SB3 (the algorithms, buffers, zoo.resolve): `sb3-fer --help` builds this
# parser. run() imports them.
from sb3_fer.cli.common import (
    add_checkpoint_dir_argument,
    add_checkpoint_freq_argument,
    add_n_timesteps_argument,
    add_run_arguments,
    check_buffer_names,
    check_output_dir,
    check_run_arguments,
)
from sb3_fer.cli.run_folders import (
    env_name,
    find_unfinished_run,
    new_run_dir,
    params_dir,
    run_checkpoints,
    run_settings,
)
from sb3_fer.zoo.variants import variant_names

if TYPE_CHECKING:
    from sb3_fer.zoo.training import Training


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "train",
        help="train SAC/TD3/DDPG/DQN with a replay buffer of the registry (zoo-style flags)",
        description=(
            "Train one agent from the hyperparameter entry of --env, with sb3_fer's algorithm classes. "
            "Saves, in rl_zoo3's layout, LOGDIR/<algo>/<env>_<n>/: <env>.zip, evaluations.npz and evaluations.csv, "
            "and in its <env>/ folder config.yml (the effective hyperparameters, a valid -conf), args.yml and "
            "vecnormalize.pkl (if the entry normalizes). A run that fails leaves no folder behind."
        ),
    )
    add_run_arguments(parser, eval_episodes=10, verbose=1)
    parser.add_argument(
        "--buffer",
        metavar="NAME",
        help="replay buffer (a registered name: uniform, fer, per, ...) or SAC-FER variant "
        f"({', '.join(variant_names())}); default: the entry's. "
        "A buffer other than the entry's drops the entry's replay_buffer_kwargs",
    )
    add_n_timesteps_argument(parser, "training steps (default: the entry's n_timesteps)")
    parser.add_argument("--eval-freq", type=int, default=10_000, help="evaluate every K steps; <= 0 disables (10000)")
    parser.add_argument("-tb", "--tensorboard-log", metavar="DIR", help="TensorBoard log folder")
    parser.add_argument("--no-progress-bar", action="store_true", help="hide the progress bar")
    add_checkpoint_freq_argument(
        parser,
        "into the run's checkpoints/: rerunning the same command resumes the newest unfinished run exactly. "
        "0: no checkpoints, and Ctrl-C saves the model so far",
    )
    add_checkpoint_dir_argument(parser, "CKPT/<algo>/<env>_<n>/ with a copy of the run's args.yml")
    parser.set_defaults(func=run)


def write_evaluations_csv(callback: Any, path: Path) -> None:
    """EvalCallback's history as ``timesteps,mean_reward,std_reward,mean_ep_length`` rows."""
    import numpy as np

    with open(path, "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(["timesteps", "mean_reward", "std_reward", "mean_ep_length"])
        for step, rewards, lengths in zip(
            callback.evaluations_timesteps, callback.evaluations_results, callback.evaluations_length
        ):
            writer.writerow([step, float(np.mean(rewards)), float(np.std(rewards)), float(np.mean(lengths))])


def run(args: argparse.Namespace) -> int:
    if args.checkpoint_freq < 0:
        raise ValueError(f"--checkpoint-freq must be >= 0 (0: no checkpoints), got {args.checkpoint_freq}")
    if args.checkpoint_dir is not None and args.checkpoint_freq == 0:
        raise ValueError(f"--checkpoint-dir {args.checkpoint_dir} has no effect with --checkpoint-freq 0")
    check_output_dir("--checkpoint-dir", args.checkpoint_dir)
    check_run_arguments(args)
    check_output_dir("-f/--log-folder", args.log_folder)
    check_output_dir("-tb/--tensorboard-log", args.tensorboard_log)
    if args.n_timesteps is not None and args.n_timesteps < 1:
        raise ValueError(f"--n-timesteps must be >= 1, got {args.n_timesteps}")
    if args.buffer is not None:
        check_buffer_names("--buffer", [args.buffer])
    # Only now: they import torch and SB3 (seconds), which a mistake in the flags must not wait for.
    from sb3_fer.zoo.resolve import resolve_config
    from sb3_fer.zoo.training import Training

    config = resolve_config(args.algo, args.env, args.conf_file, args.buffer, args.hyperparams, args.n_timesteps)
    config.n_envs = args.n_envs or config.n_envs
    evaluate = args.eval_freq > 0
    training = Training(
        args.algo, args.env, config, args.seed, evaluate, args.device, args.tensorboard_log, args.verbose
    )

    settings = run_settings(args)
    root = args.log_folder / args.algo
    ckpt_root = None if args.checkpoint_dir is None else args.checkpoint_dir / args.algo
    config_settings = config.snapshot()
    run_dir = None
    if args.checkpoint_freq > 0:
        run_dir = find_unfinished_run(root, args.env, settings, config_settings, ckpt_root)
    fresh = run_dir is None
    if run_dir is None:
        run_dir = new_run_dir(root, args.env, ckpt_root)
    checkpoints = run_checkpoints(run_dir, ckpt_root)
    try:
        params = params_dir(run_dir, args.env)
        if not (params / "args.yml").exists():  # a fresh run, or one resumed from --checkpoint-dir alone
            params.mkdir(parents=True, exist_ok=True)
            (params / "args.yml").write_text(yaml.safe_dump(settings, sort_keys=False))
            (params / "config.yml").write_text(yaml.safe_dump(config.to_dict(), sort_keys=False))
        if ckpt_root is not None and args.checkpoint_freq > 0:
            checkpoints.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(params / "args.yml", checkpoints / "args.yml")
        code = _train(args, training, run_dir, checkpoints, config_settings)
    except BaseException:
        if (
            fresh
            and not _discard_if_unresumable(run_dir, checkpoints)
            and not (run_dir / f"{env_name(args.env)}.zip").exists()
        ):
            print(f"sb3-fer train: kept {run_dir}: rerun the same command to resume it", file=sys.stderr)
        raise
    if code != 0 and fresh and _discard_if_unresumable(run_dir, checkpoints):
        print(f"sb3-fer train: stopped before the first checkpoint; removed {run_dir}", file=sys.stderr)
    return code


def _discard_if_unresumable(run_dir: Path, checkpoints: Path) -> bool:
    """Remove a run folder of this command (and its ``checkpoints``) that neither a model nor a
    checkpoint made worth keeping.

    A run that fails (an error, a signal before its first checkpoint) would otherwise leave a folder
    that looks like a run, and that a rerun would not resume either. Returns whether it was removed.
    """
    from sb3_fer.checkpoint import latest_checkpoint

    if latest_checkpoint(checkpoints) is not None or any(run_dir.glob("*.zip")):
        return False
    shutil.rmtree(run_dir, ignore_errors=True)
    shutil.rmtree(checkpoints, ignore_errors=True)
    return True


def _train(
    args: argparse.Namespace, training: Training, run_dir: Path, checkpoints: Path, config_settings: dict[str, Any]
) -> int:
    """Train into ``run_dir`` (fresh or resumed from ``checkpoints``) and save the model there; the exit status."""
    from stable_baselines3.common.callbacks import EvalCallback
    from stable_baselines3.common.vec_env import VecNormalize

    from sb3_fer.checkpoint import TrainingInterrupted, latest_checkpoint

    unsupported = training.add_checkpoint(checkpoints, args.checkpoint_freq, config_settings)
    if unsupported is not None:
        print(f"sb3-fer train: warning: {unsupported}; training without checkpoints", file=sys.stderr)
    config, model, env, eval_env = training.config, training.model, training.env, training.eval_env
    checkpoint, resumed = training.checkpoint, training.resumed
    callback = None
    if args.eval_freq > 0:
        assert eval_env is not None  # Training(with_eval=True) builds one
        callback = EvalCallback(
            eval_env,
            n_eval_episodes=args.eval_episodes,
            eval_freq=training.evaluation_calls(args.eval_freq),
            log_path=str(run_dir),
            deterministic=True,
            verbose=args.verbose,
        )
    what = f"{args.algo} + {config.buffer} buffer on {args.env} for {config.n_timesteps} steps"
    if resumed:
        print(f"resuming {what} at step {model.num_timesteps} from {checkpoint.restored_from}")  # type: ignore[union-attr]
    else:
        print(f"training {what} -> {run_dir}")
    interrupted = False
    try:
        training.learn(
            config.n_timesteps,
            [] if callback is None else [callback],
            progress_bar=not args.no_progress_bar,
            # TensorBoard run names tell algorithms and buffers apart: sac_fer-window_Pendulum-v1_3_1.
            tb_log_name=f"{args.algo}_{args.buffer or config.buffer}_{run_dir.name}",
        )
    except TrainingInterrupted as stop:
        print(f"sb3-fer train: {stop}; rerun the same command to resume", file=sys.stderr)
        return 128 + stop.signum
    except KeyboardInterrupt:
        if checkpoint is not None:  # outside the training loop: the newest checkpoint is where to resume
            if latest_checkpoint(checkpoints) is not None:  # else run() removes the run
                print(f"sb3-fer train: interrupted; rerun the same command to resume {run_dir}", file=sys.stderr)
            return 130
        interrupted = True  # as rl_zoo3: keep what was learnt so far
    model.save(run_dir / f"{env_name(args.env)}.zip")
    if isinstance(env, VecNormalize):
        env.save(str(params_dir(run_dir, args.env) / "vecnormalize.pkl"))
    if callback is not None:
        write_evaluations_csv(callback, run_dir / "evaluations.csv")
    if checkpoint is not None and not interrupted:
        shutil.rmtree(checkpoints, ignore_errors=True)
    training.close()
    if interrupted:
        print(f"interrupted: saved the model trained so far to {run_dir}", file=sys.stderr)
        raise KeyboardInterrupt
    if callback is not None and callback.evaluations_results:
        last_step = callback.evaluations_timesteps[-1]
        print(f"last evaluation: mean reward {callback.last_mean_reward:.2f} at {last_step} steps")
    print(f"saved to {run_dir}")
    return 0
