"""A trial of ``sb3-fer tune``: train with the sampled values, evaluate on the way, prune, return the last evaluation.

As rl_zoo3's ``TrialEvalCallback`` and ``ExperimentManager.objective``: the objective trains the
study's entry (``TuneSettings.config``) with one draw of its search space for ``n_timesteps`` steps
and returns the mean evaluation return at the end; every one of the ``n_evaluations`` evaluations is
reported to the trial, and the pruner may stop it at any but the last. Unlike rl_zoo3, the last one
is not put to the pruner: the trial's cost is spent by then, and pruning it would only throw its
value away (two of the 16 trials of RESULTS 8.7's study were lost that way).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import optuna
from stable_baselines3.common.callbacks import EvalCallback

from sb3_fer.tuning.space import apply_params, sample_params
from sb3_fer.tuning.study import DIGEST_ATTR, SEED_ATTR, TuneSettings


class TrialEvalCallback(EvalCallback):
    """``EvalCallback`` that reports each evaluation to the trial and stops when the pruner says so.

    Parameters
    ----------
    trial : optuna.Trial
        Gets ``report(mean_return, num_timesteps)`` after each evaluation.
    final_step : int or None
        The run's last step: an evaluation there is reported but not put to the pruner. None: every
        evaluation is (rl_zoo3's callback).
    *eval_args, **eval_kwargs
        ``EvalCallback``'s (the evaluation env, ``n_eval_episodes``, ``eval_freq``, ...).
    """

    def __init__(self, trial: optuna.Trial, *eval_args: Any, final_step: int | None = None, **eval_kwargs: Any) -> None:
        super().__init__(*eval_args, **eval_kwargs)
        self.trial, self.final_step, self.is_pruned = trial, final_step, False

    def _on_step(self) -> bool:
        keep_going = super()._on_step()
        if self.n_calls % self.eval_freq == 0:
            self.trial.report(self.last_mean_reward, self.num_timesteps)
            at_end = self.final_step is not None and self.num_timesteps >= self.final_step
            self.is_pruned = not at_end and self.trial.should_prune()
        return keep_going and not self.is_pruned


def make_objective(
    settings: TuneSettings, seed: int = 0, device: str = "auto", verbose: int = 0
) -> Callable[[optuna.Trial], float]:
    """Optuna objective: mean evaluation return at the end of a ``settings.n_timesteps`` step run.

    Parameters
    ----------
    settings : TuneSettings
        The study's entry, search space and evaluation settings.
    seed : int
        Seeds every trial's model and envs (the evaluation env with ``seed + 10000``); recorded as the
        trial's user attribute ``seed``, with the settings' digest (``DIGEST_ATTR``).
    device, verbose
        ``build_model``'s.

    Returns
    -------
    callable
        ``objective(trial)``. It raises ``optuna.TrialPruned`` when the pruner stops the trial, when
        training fails on a sampled point (NaN actions: a bad point, not a broken study), and when the
        draw repeats the values of a finished trial (resumed or concurrent workers).
    """
    from sb3_fer.zoo.training import Training

    digest = settings.digest()

    def objective(trial: optuna.Trial) -> float:
        trial.set_user_attr(SEED_ATTR, seed)
        trial.set_user_attr(DIGEST_ATTR, digest)
        params = sample_params(trial, settings.space)
        for previous in trial.study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,)):
            if previous.params == params:
                raise optuna.TrialPruned(f"same parameters as finished trial {previous.number}")
        config = apply_params(settings.config, params)
        training = Training(settings.algo, settings.env_id, config, seed, device=device, verbose=verbose)
        assert training.eval_env is not None  # Training(with_eval=True) builds one
        callback = TrialEvalCallback(
            trial,
            training.eval_env,
            n_eval_episodes=settings.eval_episodes,
            eval_freq=settings.eval_freq,
            final_step=settings.n_timesteps,
            deterministic=True,
            verbose=0,
        )
        try:
            training.learn(settings.n_timesteps, [callback])
        except (AssertionError, ValueError) as error:
            raise optuna.TrialPruned(f"training failed: {error}") from None
        finally:
            training.close()
        if callback.is_pruned:
            raise optuna.TrialPruned()
        return float(callback.last_mean_reward)

    return objective


def check_trials_can_start(settings: TuneSettings, seed: int = 0, device: str = "auto") -> None:
    """Build the study's envs and model once, so that an entry no trial could build is refused up front.

    ``resolve_config`` checks values, not whether SB3 takes them: ``policy_kwargs:dict(foo=1)`` or
    ``replay_buffer_kwargs:dict(foo=1)`` fail when the model is built. Inside ``study.optimize`` that
    would leave a FAILED trial in the study for each worker that tried; here it is one error, before
    any trial exists. The sampled keys keep the entry's values, which lie in the space's ranges.

    Raises
    ------
    ValueError
        Naming what SB3 or the builder refused.
    """
    from sb3_fer.zoo.training import Training

    try:
        Training(settings.algo, settings.env_id, settings.config, seed, device=device).close()
    except (TypeError, ValueError) as error:
        raise ValueError(f"no trial can start, as the entry does not build: {error}") from None
