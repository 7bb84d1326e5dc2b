"""The search space of ``sb3-fer tune``, defined once, as Optuna distributions.

``search_space`` says what a study samples (``beta1``; SAC-FER's ``d_kl_max`` where SAC has an eq. 18
term; optionally the algorithm's learning rate, batch size, tau and gamma), ``sample_params`` draws a
trial's values from it and ``apply_params`` puts them into a ``RunConfig``. The module imports Optuna
only when a space is built, so that the command line can show the ranges without importing it.
"""

from __future__ import annotations

import copy
from collections.abc import Collection, Mapping, Sequence
from typing import TYPE_CHECKING, Any

from sb3_fer.sac_fer_options import SACFEROptions

if TYPE_CHECKING:
    import optuna
    from optuna.distributions import BaseDistribution

    from sb3_fer.zoo.hyperparams import RunConfig

# Log-uniform, as the paper's values span decades (beta1 1/3, D_KL,max 5).
BETA1_RANGE = (0.05, 1.0)
D_KL_MAX_RANGE = (0.5, 50.0)
# --tune-algo-params: the algorithm's own keys, in the order they are sampled.
LEARNING_RATE_RANGE = (1e-5, 3e-3)
BATCH_SIZES = (64, 128, 256, 512)
TAUS = (0.001, 0.005, 0.01, 0.02)
GAMMAS = (0.95, 0.98, 0.99, 0.995, 0.999)


def search_space(
    algo: str,
    tune_algo_params: bool = False,
    fixed: Collection[str] = (),
    kl_term: bool = True,
    beta1_range: tuple[float, float] = BETA1_RANGE,
) -> dict[str, BaseDistribution]:
    """What a trial samples, by name (as in hyperparameter files), in sampling order.

    Parameters
    ----------
    algo : str
        Algorithm key (``sac``, ``td3``, ...); ``d_kl_max`` is SAC-FER's only.
    tune_algo_params : bool
        Also search ``learning_rate`` (log-uniform), ``batch_size``, ``tau`` and ``gamma`` (categorical).
    fixed : collection of str
        Names held at the entry's value (given with ``-params``): left out of the space.
    kl_term : bool
        Whether SAC has an eq. 18 term (``kl_coef > 0``, see ``has_kl_term``); without one ``d_kl_max``
        bounds nothing and is left out.
    beta1_range : tuple of float
        ``(low, high)`` of ``beta1``'s log-uniform range, ``0 < low < high`` (default
        :data:`BETA1_RANGE`); a high of 2-3 reaches windows close to uniform replay.

    Returns
    -------
    dict of str to optuna.distributions.BaseDistribution
        Possibly empty, when ``fixed`` holds every name.

    Raises
    ------
    ValueError
        ``beta1_range`` is not two numbers with ``0 < low < high``.
    """
    from optuna.distributions import CategoricalDistribution, FloatDistribution

    check_beta1_range(beta1_range)
    low, high = map(float, beta1_range)
    space: dict[str, BaseDistribution] = {"beta1": FloatDistribution(low, high, log=True)}
    if algo == "sac" and kl_term:
        space["d_kl_max"] = FloatDistribution(*D_KL_MAX_RANGE, log=True)
    if tune_algo_params:
        space["learning_rate"] = FloatDistribution(*LEARNING_RATE_RANGE, log=True)
        space["batch_size"] = CategoricalDistribution(BATCH_SIZES)
        space["tau"] = CategoricalDistribution(TAUS)
        space["gamma"] = CategoricalDistribution(GAMMAS)
    return {name: distribution for name, distribution in space.items() if name not in fixed}


def check_beta1_range(beta1_range: Sequence[float]) -> None:
    """Refuse a ``beta1`` range that is not ``(low, high)`` with ``0 < low < high``, naming it."""
    if (
        len(beta1_range) != 2
        or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in beta1_range)
        or not 0 < beta1_range[0] < beta1_range[1]
        or beta1_range[1] == float("inf")
    ):
        raise ValueError(f"beta1_range must be (low, high) with 0 < low < high, got {tuple(beta1_range)!r}")


def sample_params(trial: optuna.Trial, space: Mapping[str, BaseDistribution]) -> dict[str, Any]:
    """One trial's values from ``space``, drawn in its order by the trial's ``suggest_*`` methods.

    Raises
    ------
    TypeError
        A distribution other than Optuna's float, int or categorical one.
    """
    from optuna.distributions import CategoricalDistribution, FloatDistribution, IntDistribution

    params: dict[str, Any] = {}
    for name, distribution in space.items():
        if isinstance(distribution, FloatDistribution):
            low, high, log, step = distribution.low, distribution.high, distribution.log, distribution.step
            params[name] = trial.suggest_float(name, low, high, log=log, step=step)
        elif isinstance(distribution, IntDistribution):
            low, high, log, int_step = distribution.low, distribution.high, distribution.log, distribution.step
            params[name] = trial.suggest_int(name, low, high, log=log, step=int_step)
        elif isinstance(distribution, CategoricalDistribution):
            params[name] = trial.suggest_categorical(name, distribution.choices)
        else:
            raise TypeError(f"search space entry {name!r}: cannot sample {distribution!r}")
    return params


def apply_params(config: RunConfig, params: Mapping[str, Any]) -> RunConfig:
    """``config`` with sampled values in place: ``beta1`` into the buffer kwargs, the rest to the algo."""
    config = copy.deepcopy(config)
    for key, value in params.items():
        (config.buffer_kwargs if key == "beta1" else config.model_kwargs)[key] = value
    return config


def fixed_keys(params: Sequence[str]) -> set[str]:
    """The names ``-params`` entries give (``key:value``): held at their value, never sampled."""
    from sb3_fer.zoo.hyperparams import parse_override

    keys = {parse_override(item)[0] for item in params}
    if "replay_buffer_kwargs" in keys:  # the whole buffer kwargs are given, beta1 among them or not
        keys.add("beta1")
    return keys


def has_kl_term(algo: str, config: RunConfig) -> bool:
    """Whether ``config`` trains SAC with an eq. 18 term (``kl_coef > 0``, the entry's or ``SACFEROptions``' default).

    Raises
    ------
    TypeError, ValueError
        An SAC-FER option of ``config`` that ``sb3_fer.SAC`` would refuse.
    """
    return algo == "sac" and SACFEROptions.from_mapping(config.model_kwargs).has_kl_term
