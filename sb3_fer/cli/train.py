"""``sb3-fer train``: train one agent from a zoo-style hyperparameter entry, as rl-baselines3-zoo does.

Also home of what ``tune`` shares with it: the common flags and ``resolve_config``, which turns
``--algo/--env/-conf/--buffer/-params`` into a validated ``RunConfig``.
"""

from __future__ import annotations

import argparse
import csv
import inspect
import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml
from stable_baselines3.common.buffers import ReplayBuffer

from sb3_fer.algorithms import ALGOS
from sb3_fer.buffers import buffer_names, get_buffer_class
from sb3_fer.envs import ensure_registered
from sb3_fer.zoo.hyperparams import SB3_FER_ONLY_KEYS, RunConfig, load_hyperparams, parse_hyperparams, parse_override
from sb3_fer.zoo.variants import get_variant, variant_names

PARAMS_HELP = (
    'override hyperparameters, e.g. learning_starts:100 policy_kwargs:"dict(net_arch=[64])" '
    'replay_buffer_kwargs:"dict(beta1=0.2)" (replaces the entry\'s buffer kwargs, as in rl_zoo3). '
    "Shortcut: a key that is an argument of the buffer but not of the algorithm (beta1:0.2, d_kl_mid:auto, "
    "alpha:0.7 for per) is merged into the entry's replay_buffer_kwargs instead"
)


def add_run_arguments(parser: argparse.ArgumentParser, eval_episodes: int, verbose: int) -> None:
    """The flags ``train`` and ``tune`` share (named as in rl_zoo3's ``train.py``)."""
    parser.add_argument("--algo", required=True, choices=sorted(ALGOS), help="algorithm (sb3_fer's classes)")
    parser.add_argument("--env", required=True, metavar="ID", help="gymnasium env id, e.g. Pendulum-v1, racetrack-v1")
    parser.add_argument(
        "-conf",
        "--conf-file",
        metavar="FILE",
        help="hyperparameter source: a .yml file or a module with `hyperparams` (default: hyperparams/<algo>.yml)",
    )
    parser.add_argument("-params", "--hyperparams", nargs="+", default=[], metavar="KEY:VALUE", help=PARAMS_HELP)
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument("-f", "--log-folder", type=Path, default=Path("logs"), metavar="LOGDIR", help="default logs")
    parser.add_argument(
        "--eval-episodes", type=int, default=eval_episodes, help=f"episodes per evaluation ({eval_episodes})"
    )
    parser.add_argument("--n-envs", type=int, help="parallel training envs (default: the entry's n_envs or 1)")
    parser.add_argument("--device", default="auto", help="torch device (default auto)")
    parser.add_argument("-v", "--verbose", type=int, default=verbose, help=f"SB3 verbosity 0, 1 or 2 ({verbose})")


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "train",
        help="train SAC/TD3/DDPG with a replay buffer of the registry (zoo-style flags)",
        description=(
            "Train one agent from the hyperparameter entry of --env, with sb3_fer's algorithm classes. "
            "Saves LOGDIR/<algo>/<env>_<n>/: <env>.zip, vecnormalize.pkl (if the entry normalizes), config.yml "
            "(effective hyperparameters), args.yml, evaluations.npz and evaluations.csv."
        ),
    )
    add_run_arguments(parser, eval_episodes=10, verbose=1)
    parser.add_argument(
        "--buffer",
        metavar="NAME",
        help=f"replay buffer ({', '.join(buffer_names())}) or SAC-FER variant ({', '.join(variant_names())}); "
        "default: the entry's. A buffer other than the entry's drops the entry's replay_buffer_kwargs",
    )
    parser.add_argument("-n", "--n-timesteps", type=int, help="training steps (default: the entry's n_timesteps)")
    parser.add_argument("--eval-freq", type=int, default=10_000, help="evaluate every K steps; <= 0 disables (10000)")
    parser.add_argument("-tb", "--tensorboard-log", metavar="DIR", help="TensorBoard log folder")
    parser.add_argument("--no-progress-bar", action="store_true", help="hide the progress bar")
    parser.set_defaults(func=run)


def _named_parameters(function: Any) -> tuple[set[str], bool]:
    parameters = inspect.signature(function).parameters.values()
    names = {p.name for p in parameters if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)} - {"self"}
    return names, any(p.kind == p.VAR_KEYWORD for p in parameters)


def constructor_parameters(cls: type) -> set[str]:
    """Keyword arguments ``cls(...)`` accepts, following ``**kwargs`` up the MRO (sb3_fer.SAC -> SB3 SAC)."""
    names: set[str] = set()
    for klass in cls.__mro__:
        if "__init__" in klass.__dict__:
            own, forwards = _named_parameters(klass.__dict__["__init__"])
            names |= own
            if not forwards:
                break
    return names


def resolve_config(
    algo: str, env_id: str, conf: str | None = None, buffer: str | None = None, params: Sequence[str] = ()
) -> RunConfig:
    """The validated ``RunConfig`` of an entry with ``--buffer`` and ``-params`` applied.

    Raises
    ------
    ValueError
        Naming the bad value: unknown algo, env id, buffer, -params entry or hyperparameter.
    """
    if algo not in ALGOS:
        raise ValueError(f"unknown algo {algo!r}; choose one of {', '.join(sorted(ALGOS))}")
    ensure_registered(env_id)
    entry = load_hyperparams(algo, env_id, conf)
    overrides = dict(parse_override(item) for item in params)
    buffer = buffer or overrides.pop("replay_buffer_class", None)
    variant = get_variant(buffer) if buffer is not None else None
    if variant is not None:
        buffer = variant.buffer
    if buffer is not None:
        get_buffer_class(buffer)  # unknown names fail here, before anything is built
        if buffer.lower() != parse_hyperparams(entry).buffer:
            entry.pop("replay_buffer_kwargs", None)  # they were meant for the entry's own buffer
        entry["replay_buffer_class"] = buffer.lower()
    config = parse_hyperparams(entry, overrides)
    if variant is not None:  # on top of the entry, under -params
        config.buffer_kwargs.update({k: v for k, v in variant.buffer_kwargs.items() if k not in overrides})
        config.model_kwargs.update({k: v for k, v in variant.model_kwargs.items() if k not in overrides})
    algo_args = constructor_parameters(ALGOS[algo])
    base_buffer_args = constructor_parameters(ReplayBuffer)
    buffer_args = constructor_parameters(get_buffer_class(config.buffer)) - base_buffer_args
    for key in list(config.model_kwargs):
        if key in algo_args or key in SB3_FER_ONLY_KEYS:  # the latter: build_model says why for td3/ddpg
            continue
        if key in buffer_args:
            config.buffer_kwargs[key] = config.model_kwargs.pop(key)
            continue
        raise ValueError(
            f"unknown hyperparameter {key!r}: not an argument of {ALGOS[algo].__name__} nor of the "
            f"{config.buffer!r} buffer ({', '.join(sorted(buffer_args)) or 'none'})"
        )
    return config


def new_run_dir(root: Path, env_id: str) -> Path:
    """``root/<env>_<n>`` with ``n`` one more than the largest existing one (rl_zoo3's numbering)."""
    name = env_id.replace("/", "-")
    pattern = re.compile(rf"{re.escape(name)}_(\d+)")
    existing = [int(m.group(1)) for p in root.glob(f"{name}_*") if (m := pattern.fullmatch(p.name))]
    number = max(existing, default=0) + 1
    root.mkdir(parents=True, exist_ok=True)
    while True:  # another `train` may take the same number between our glob and mkdir
        try:
            (root / f"{name}_{number}").mkdir()
            return root / f"{name}_{number}"
        except FileExistsError:
            number += 1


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
    from stable_baselines3.common.callbacks import EvalCallback
    from stable_baselines3.common.vec_env import VecNormalize

    from sb3_fer.zoo.builder import build_model, make_env_pair

    config = resolve_config(args.algo, args.env, args.conf_file, args.buffer, args.hyperparams)
    for flag, value in (("--n-timesteps", args.n_timesteps), ("--n-envs", args.n_envs)):
        if value is not None and value < 1:
            raise ValueError(f"{flag} must be >= 1, got {value}")
    if args.eval_episodes < 1:
        raise ValueError(f"--eval-episodes must be >= 1, got {args.eval_episodes}")
    config.n_timesteps = args.n_timesteps or config.n_timesteps
    config.n_envs = args.n_envs or config.n_envs
    evaluate = args.eval_freq > 0
    env, eval_env = make_env_pair(args.env, config, args.seed, with_eval=evaluate)
    model = build_model(args.algo, env, config, args.seed, args.tensorboard_log, args.verbose, args.device)

    run_dir = new_run_dir(args.log_folder / args.algo, args.env)
    settings = {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items() if k != "func"}
    (run_dir / "args.yml").write_text(yaml.safe_dump(settings, sort_keys=False))
    (run_dir / "config.yml").write_text(yaml.safe_dump(config.to_dict(), sort_keys=False))
    callback = None
    if evaluate:
        assert eval_env is not None  # make_env_pair(with_eval=True) returns one
        # eval_freq counts env.step() calls, each of which advances n_envs timesteps.
        callback = EvalCallback(
            eval_env,
            n_eval_episodes=args.eval_episodes,
            eval_freq=max(args.eval_freq // config.n_envs, 1),
            log_path=str(run_dir),
            deterministic=True,
            verbose=args.verbose,
        )
    print(f"training {args.algo} + {config.buffer} buffer on {args.env} for {config.n_timesteps} steps -> {run_dir}")
    interrupted = False
    try:
        model.learn(
            config.n_timesteps, callback=callback, progress_bar=not args.no_progress_bar, tb_log_name=run_dir.name
        )
    except KeyboardInterrupt:
        interrupted = True  # as rl_zoo3: keep what was learnt so far
    model.save(run_dir / f"{args.env.replace('/', '-')}.zip")
    if isinstance(env, VecNormalize):
        env.save(str(run_dir / "vecnormalize.pkl"))
    if callback is not None:
        write_evaluations_csv(callback, run_dir / "evaluations.csv")
    env.close()
    if eval_env is not None:
        eval_env.close()
    if interrupted:
        print(f"interrupted: saved the model trained so far to {run_dir}", file=sys.stderr)
        raise KeyboardInterrupt
    if callback is not None and callback.evaluations_results:
        last_step = callback.evaluations_timesteps[-1]
        print(f"last evaluation: mean reward {callback.last_mean_reward:.2f} at {last_step} steps")
    print(f"saved to {run_dir}")
    return 0
