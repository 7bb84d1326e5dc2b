"""``sb3-fer tune``: an Optuna study of FER's ``beta1`` (and SAC-FER's ``d_kl_max``), with pruning.

Every worker that names the same storage and study name joins one study, so
``sb3-fer tune ... --storage postgresql://...`` on several machines (or twice on one) shares the trials;
a worker whose settings differ from the ones the study records is refused. The search space, the
trials and the study's checks are ``sb3_fer.tuning``'s; this module parses the arguments and reports.
"""

from __future__ import annotations

import argparse
import sys

from sb3_fer.cli.common import add_n_timesteps_argument, add_run_arguments, check_output_dir, check_run_arguments
from sb3_fer.cli.errors import UserError
from sb3_fer.tuning.space import BETA1_RANGE, D_KL_MAX_RANGE


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "tune",
        help="Optuna search over FER's beta1 (and SAC's d_kl_max), buffer forced to fer",
        description=(
            f"Sample beta1 (log-uniform, default {_span(BETA1_RANGE)}) and, for sac with kl_coef > 0, d_kl_max "
            f"(log-uniform {_span(D_KL_MAX_RANGE)}); train each trial for -n steps with the fer buffer, "
            "evaluate --n-evaluations times and prune on the way. Workers that share --storage and "
            "--study-name share one study; give each its own --seed, which seeds the sampler too. The study "
            "records its settings (entry, -params, -n, search space, evaluation) and refuses a worker with "
            "others. Writes LOGDIR/best_<algo>_<env>.yml (a hyperparams entry) and LOGDIR/trials_<algo>_<env>.csv."
        ),
    )
    add_run_arguments(parser, eval_episodes=5, verbose=0)
    add_n_timesteps_argument(parser, "training steps per trial", required=True)
    parser.add_argument("--n-trials", type=int, required=True, help="trials run by this worker")
    parser.add_argument(
        "--study-trials",
        type=int,
        metavar="N",
        help="stop once the study holds N finished (complete or pruned) trials, counting every worker's: "
        "rerun a cut worker with the same N to finish the study",
    )
    parser.add_argument(
        "--storage",
        metavar="URL",
        help="Optuna RDB URL (sqlite:///file.db, postgresql+psycopg2://user:pw@host/db, ...) or a *.log path "
        "for Optuna's journal file storage (default: sqlite:///LOGDIR/optuna.db)",
    )
    parser.add_argument("--study-name", help="default <algo>-<env>-fer")
    parser.add_argument("--sampler", choices=["tpe", "random"], default="tpe", help="Optuna sampler (tpe)")
    parser.add_argument("--pruner", choices=["median", "none"], default="median", help="Optuna pruner (median)")
    parser.add_argument("--n-startup-trials", type=int, default=5, help="random trials before TPE / pruning (5)")
    parser.add_argument("--n-evaluations", type=int, default=5, help="evaluations per trial, pruning points (5)")
    parser.add_argument(
        "--beta1-range",
        type=float,
        nargs=2,
        metavar=("LOW", "HIGH"),
        default=list(BETA1_RANGE),
        help=f"beta1's log-uniform range ({_span(BETA1_RANGE)}); a HIGH of 2-3 reaches near-uniform windows",
    )
    parser.add_argument(
        "--tune-sac-params",
        "--tune-algo-params",
        action="store_true",
        help="also sample learning_rate, batch_size, tau and gamma (any algo)",
    )
    parser.set_defaults(func=run)


def _span(bounds: tuple[float, float]) -> str:
    return f"{bounds[0]:g}..{bounds[1]:g}"


def run(args: argparse.Namespace) -> int:
    check_run_arguments(args)
    check_output_dir("-f/--log-folder", args.log_folder)
    if args.study_trials is not None and args.study_trials < 1:
        raise UserError(f"--study-trials must be positive, got {args.study_trials}")
    for flag in ("n_timesteps", "n_trials", "n_evaluations", "eval_episodes", "n_startup_trials"):
        if getattr(args, flag) < (0 if flag == "n_startup_trials" else 1):
            raise UserError(f"--{flag.replace('_', '-')} must be positive, got {getattr(args, flag)}")
    if args.n_timesteps < args.n_evaluations:
        raise UserError(f"-n {args.n_timesteps} is fewer steps than --n-evaluations {args.n_evaluations}")
    low, high = args.beta1_range
    if not 0 < low < high < float("inf"):
        raise UserError(f"--beta1-range must be LOW HIGH with 0 < LOW < HIGH, got {low:g} {high:g}")
    # Imported once the flags are checked: they import Optuna, torch and SB3 (seconds), which neither
    # `sb3-fer --help` nor a mistake in the flags must wait for.
    import optuna
    import yaml

    from sb3_fer.tuning import study as tuning
    from sb3_fer.tuning.objective import check_trials_can_start, make_objective
    from sb3_fer.tuning.space import fixed_keys, has_kl_term, search_space
    from sb3_fer.tuning.storage import open_storage

    settings = tuning.tune_settings(
        args.algo,
        args.env,
        args.n_timesteps,
        conf=args.conf_file,
        params=args.hyperparams,
        n_envs=args.n_envs,
        tune_algo_params=args.tune_sac_params,
        n_evaluations=args.n_evaluations,
        eval_episodes=args.eval_episodes,
        beta1_range=(low, high),
    )
    fixed = fixed_keys(args.hyperparams)
    if args.algo == "sac" and not has_kl_term(args.algo, settings.config) and "d_kl_max" not in fixed:
        print("d_kl_max is not tuned: kl_coef is 0, so SAC-FER has no eq. 18 term for it to bound")
    held = [key for key in search_space(args.algo, args.tune_sac_params) if key in fixed]
    print(f"tuning {', '.join(settings.space)}" + (f"; held fixed by -params: {', '.join(held)}" if held else ""))
    check_trials_can_start(settings, seed=args.seed, device=args.device)

    if args.storage is None:
        args.log_folder.mkdir(parents=True, exist_ok=True)
    storage = open_storage(args.storage or f"sqlite:///{(args.log_folder / 'optuna.db').resolve()}")
    study_name = args.study_name or f"{args.algo}-{args.env}-fer"
    sampler = tuning.make_sampler(args.sampler, args.n_startup_trials, args.seed)
    pruner = tuning.make_pruner(args.pruner, args.n_startup_trials, args.n_timesteps)
    study = tuning.open_study(storage, study_name, settings, sampler, pruner)
    if study.trials:
        print(f"joining study {study_name!r}: {len(study.trials)} trials so far, with the same settings")
        study.sampler = tuning.make_sampler(args.sampler, args.n_startup_trials, args.seed, len(study.trials))
    objective = make_objective(settings, seed=args.seed, device=args.device, verbose=args.verbose)
    finished = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)
    n_trials, callbacks = args.n_trials, []
    if args.study_trials is not None:
        # Optuna's callback stops this worker once the study holds that many, whoever ran them.
        done = len(study.get_trials(deepcopy=False, states=finished))
        n_trials = min(n_trials, max(args.study_trials - done, 0))
        callbacks.append(optuna.study.MaxTrialsCallback(args.study_trials, states=finished))
        print(f"study {study_name!r}: {done} of its {args.study_trials} trials finished")
    if n_trials:
        study.optimize(objective, n_trials=n_trials, gc_after_trial=True, callbacks=callbacks)

    best, n_completed = tuning.best_trial(study, settings)
    name = f"{args.algo}_{args.env.replace('/', '-')}"
    args.log_folder.mkdir(parents=True, exist_ok=True)
    study.trials_dataframe().to_csv(args.log_folder / f"trials_{name}.csv", index=False)
    header = (
        f"# sb3-fer tune: best of {n_completed} completed trials of study {study_name!r} "
        f"(trial {best.number}, mean reward {best.value:.2f} after {settings.n_timesteps} steps)\n"
    )
    text = header + yaml.safe_dump({args.env: tuning.best_entry(settings, best).to_dict()}, sort_keys=False)
    path = args.log_folder / f"best_{name}.yml"
    path.write_text(text)
    print(f"best parameters: {best.params}")
    print(text, end="")
    print(f"wrote {path}; use it with: sb3-fer train --algo {args.algo} --env {args.env} -conf {path}", file=sys.stderr)
    return 0
