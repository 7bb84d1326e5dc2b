"""The study of ``sb3-fer tune``: its settings, recorded in the study, and the checks that keep it one study.

``TuneSettings`` is everything that makes two trials comparable: algorithm, env, the resolved entry
(``-conf`` file and ``-params`` applied, ``n_envs``, buffer), the per-trial budget, the search space,
the evaluation settings, how trials are seeded, and the sb3_fer version. ``open_study`` records them
as the study's user attribute ``SETTINGS_ATTR`` when it creates the study, and refuses to join one
that records other settings (or none, but has trials), naming every difference: a worker that joined
anyway would add trials of another experiment, and the best entry would be reported with settings
its trial never ran. What only steers the search (sampler, pruner, ``--n-trials``, each worker's
``--seed``) is a worker's own and not compared. Each trial records the settings' digest
(``DIGEST_ATTR``) and its seed (``SEED_ATTR``) as its user attributes.
"""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from sb3_fer.settings import differences
from sb3_fer.tuning.space import BETA1_RANGE, apply_params, fixed_keys, has_kl_term, search_space

if TYPE_CHECKING:
    import optuna
    from optuna.distributions import BaseDistribution
    from optuna.trial import FrozenTrial

    from sb3_fer.zoo.hyperparams import RunConfig

SETTINGS_ATTR = "sb3_fer.tune.settings"
DIGEST_ATTR = "sb3_fer.tune.settings_sha256"
SEED_ATTR = "seed"
# Part of the settings: a change to how trials are seeded makes earlier trials incomparable.
SEED_POLICY = "each trial: its worker's --seed for the model and training envs, --seed + 10000 for the eval env"
# A worker that loses the race to create a study finds it an instant before its creator records the
# settings; it waits this long for them before it takes the study for one made without.
SETTINGS_WAIT_S = 10.0


@dataclass
class TuneSettings:
    """What a trial of a study means; equal settings, comparable trials.

    Parameters
    ----------
    algo, env_id : str
        Algorithm key and gymnasium env id.
    config : RunConfig
        The resolved entry every trial starts from; its ``n_timesteps`` is each trial's budget.
    space : dict of str to optuna.distributions.BaseDistribution
        What each trial samples (``search_space``); the rest of ``config`` is held.
    n_evaluations : int
        Evaluations per trial, evenly spaced: the points where the pruner may stop it.
    eval_episodes : int
        Episodes per evaluation (deterministic policy, separate env).
    entry_n_timesteps : int, optional
        The entry's own ``n_timesteps``, which a best entry is written with (the tuning budget is a
        short proxy for the real run); not a trial's setting, so neither recorded nor compared.
    """

    algo: str
    env_id: str
    config: RunConfig
    space: dict[str, BaseDistribution] = field(default_factory=dict)
    n_evaluations: int = 5
    eval_episodes: int = 5
    entry_n_timesteps: int | None = None

    @property
    def n_timesteps(self) -> int:
        return self.config.n_timesteps

    @property
    def eval_freq(self) -> int:
        """Env steps per ``EvalCallback`` call between evaluations (it counts vectorized steps)."""
        return max(self.n_timesteps // (self.n_evaluations * self.config.n_envs), 1)

    def to_dict(self) -> dict[str, Any]:
        """The settings as the study records them: JSON values (tuples as lists, unknown objects by repr)."""
        from sb3_fer import __version__

        hyperparameters = self.config.to_dict()
        del hyperparameters["n_timesteps"]  # a setting of its own
        settings = {
            "algo": self.algo,
            "env": self.env_id,
            "n_timesteps": self.n_timesteps,
            "hyperparameters": hyperparameters,
            # Optuna's repr names every attribute of a distribution, and reads well in a mismatch message.
            "search_space": {name: repr(distribution) for name, distribution in self.space.items()},
            "n_evaluations": self.n_evaluations,
            "eval_episodes": self.eval_episodes,
            "eval_deterministic": True,
            "seeds": SEED_POLICY,
            "sb3_fer_version": __version__,
        }
        loaded: dict[str, Any] = json.loads(json.dumps(settings, default=repr))
        return loaded

    def digest(self) -> str:
        """SHA-256 of ``to_dict()``: what each trial records to say which settings it ran with."""
        return hashlib.sha256(json.dumps(self.to_dict(), sort_keys=True).encode()).hexdigest()


def tune_settings(
    algo: str,
    env_id: str,
    n_timesteps: int,
    conf: str | None = None,
    params: Sequence[str] = (),
    n_envs: int | None = None,
    tune_algo_params: bool = False,
    n_evaluations: int = 5,
    eval_episodes: int = 5,
    beta1_range: tuple[float, float] | None = None,
) -> TuneSettings:
    """The settings of a study of FER's ``beta1`` for the entry of ``env_id``, by ``resolve_config``'s path.

    Parameters
    ----------
    algo, env_id : str
        Algorithm key and gymnasium env id.
    n_timesteps : int
        Each trial's training steps.
    conf : str, optional
        ``-conf``: a ``.yml`` file or a module with ``hyperparams`` (default: the package's file).
    params : sequence of str
        ``-params`` ``key:value`` overrides; their keys are held at those values, out of the search.
    n_envs : int, optional
        Training envs; default the entry's.
    tune_algo_params : bool
        Also search learning rate, batch size, tau and gamma (``search_space``).
    n_evaluations, eval_episodes : int
        Evaluations per trial, and episodes per evaluation.
    beta1_range : tuple of float, optional
        ``beta1``'s log-uniform range (``search_space``; default ``BETA1_RANGE``). It is part of the
        recorded search space, so workers of one study must give the same one.

    Raises
    ------
    ValueError
        Anything ``resolve_config`` refuses; a ``replay_buffer_class`` other than ``fer`` in ``params``
        (the study searches FER's own parameters); fewer steps than evaluations; a space left empty as
        ``params`` fixes every key.
    """
    from sb3_fer.validation import check_int
    from sb3_fer.zoo.hyperparams import parse_override
    from sb3_fer.zoo.resolve import resolve_config

    check_int("n_timesteps", n_timesteps, 1)
    check_int("n_evaluations", n_evaluations, 1)
    check_int("eval_episodes", eval_episodes, 1)
    if n_timesteps < n_evaluations:
        raise ValueError(f"n_timesteps={n_timesteps} is fewer steps than n_evaluations={n_evaluations}")
    kept = []
    for item in params:
        key, value = parse_override(item)
        if key == "replay_buffer_class":
            if str(value).lower() != "fer":
                raise ValueError(
                    f"-params replay_buffer_class:{value}: tune searches FER's beta1, so its buffer is always fer"
                )
            # The buffer is fer anyway; passed on, a spelling such as FER would become the entry's buffer
            # name, which resolve_config then takes for another buffer than fer (and drops kl_coef).
            continue
        kept.append(item)
    config = resolve_config(algo, env_id, conf, "fer", kept, n_timesteps)
    entry_n_timesteps = resolve_config(algo, env_id, conf, "fer", kept).n_timesteps
    if n_envs is not None:
        config.n_envs = check_int("n_envs", n_envs, 1)
    space = search_space(
        algo, tune_algo_params, fixed_keys(kept), has_kl_term(algo, config), beta1_range or BETA1_RANGE
    )
    if not space:
        raise ValueError("every tuned parameter is fixed by -params: nothing to search")
    return TuneSettings(algo, env_id, config, space, n_evaluations, eval_episodes, entry_n_timesteps)


def make_sampler(name: str, n_startup_trials: int, seed: int, n_existing_trials: int = 0) -> Any:
    """Optuna's TPE (``"tpe"``) or random (``"random"``) sampler, seeded for a worker.

    A worker rerun on a study with the same ``seed`` would replay its first run's draws; the seed is
    offset by the ``n_existing_trials`` the study already has.
    """
    import optuna

    seed += 100_003 * n_existing_trials
    if name == "tpe":
        return optuna.samplers.TPESampler(n_startup_trials=n_startup_trials, seed=seed)
    if name == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    raise ValueError(f"sampler must be tpe or random, got {name!r}")


def make_pruner(name: str, n_startup_trials: int, n_timesteps: int) -> Any:
    """Optuna's median pruner (``"median"``; no pruning in a trial's first third) or none (``"none"``)."""
    import optuna

    if name == "median":
        return optuna.pruners.MedianPruner(n_startup_trials=n_startup_trials, n_warmup_steps=n_timesteps // 3)
    if name == "none":
        return optuna.pruners.NopPruner()
    raise ValueError(f"pruner must be median or none, got {name!r}")


def open_study(storage: Any, study_name: str, settings: TuneSettings, sampler: Any = None, pruner: Any = None) -> Any:
    """Create the study and record ``settings`` in it, or join it if it records the same settings.

    Parameters
    ----------
    storage : str or optuna.storages.BaseStorage
        Where the study lives (``open_storage``).
    study_name : str
    settings : TuneSettings
    sampler, pruner : optional
        This worker's (``make_sampler``, ``make_pruner``).

    Returns
    -------
    optuna.Study

    Raises
    ------
    ValueError
        The study records other settings (each difference named, with both values), records none but
        has trials (made before sb3-fer recorded them, or not by ``sb3-fer tune``), or does not
        maximize one objective.
    """
    import optuna

    wanted = settings.to_dict()
    try:
        study = optuna.create_study(
            storage=storage, study_name=study_name, sampler=sampler, pruner=pruner, direction="maximize"
        )
    except optuna.exceptions.DuplicatedStudyError:
        study = optuna.load_study(study_name=study_name, storage=storage, sampler=sampler, pruner=pruner)
    else:
        study.set_user_attr(SETTINGS_ATTR, wanted)
        return study
    if study.directions != [optuna.study.StudyDirection.MAXIMIZE]:
        raise ValueError(f"study {study_name!r} does not maximize one objective: not a study of sb3-fer tune")
    recorded = _recorded_settings(study)
    if recorded is None:
        if study.trials:
            raise ValueError(
                f"study {study_name!r} has {len(study.trials)} trials but records no settings (made before "
                "sb3-fer recorded them, or not by sb3-fer tune): what its trials ran is unknown; use another "
                "study name"
            )
        study.set_user_attr(SETTINGS_ATTR, wanted)
        return study
    differences = settings_differences(recorded, wanted)
    if differences:
        raise ValueError(
            f"study {study_name!r} was made with other settings: {'; '.join(differences)}. Rerun with its "
            "settings, or use another study name"
        )
    return study


def _recorded_settings(study: optuna.Study) -> dict[str, Any] | None:
    deadline = time.monotonic() + SETTINGS_WAIT_S
    while True:
        recorded = study.user_attrs.get(SETTINGS_ATTR)
        if recorded is not None or study.trials or time.monotonic() > deadline:
            return recorded
        time.sleep(0.1)


def settings_differences(recorded: dict[str, Any], wanted: dict[str, Any]) -> list[str]:
    """``"key (a there, b now)"`` for every setting, nested keys dotted, that differs or one side lacks."""
    return differences(recorded, wanted)


def best_trial(study: optuna.Study, settings: TuneSettings) -> tuple[FrozenTrial, int]:
    """The study's best trial and how many trials completed, if that trial ran with ``settings``.

    Raises
    ------
    ValueError
        No trial completed; or the best one records another settings digest than ``settings``' (workers
        with other settings raced to create the study), so that its entry cannot be given as theirs.
    """
    import optuna

    completed = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    if not completed:
        raise ValueError(f"no trial of study {study.study_name!r} completed (all pruned or failed): no best to save")
    best = study.best_trial
    if best.user_attrs.get(DIGEST_ATTR) != settings.digest():
        raise ValueError(
            f"the best trial of study {study.study_name!r}, {best.number}, ran with other settings than the "
            "study records: its entry is not written"
        )
    return best, len(completed)


def best_entry(settings: TuneSettings, trial: FrozenTrial) -> RunConfig:
    """The entry ``trial`` ran (``settings.config`` with its values), with ``settings.entry_n_timesteps``."""
    config = apply_params(settings.config, trial.params)
    config.n_timesteps = settings.entry_n_timesteps or settings.n_timesteps
    return config
