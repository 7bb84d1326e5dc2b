"""The one path from a hyperparameter entry to a validated ``RunConfig``: used by train, tune and bench.

``resolve_config`` loads the entry of an env (package file, ``-conf`` file or module), switches it to
another buffer or SAC-FER variant (refusing a ``-params replay_buffer_class`` that names another),
applies ``-params`` overrides (buffer-only keys such as ``beta1:0.2`` are merged into the buffer's
kwargs), drops the entry's SAC-FER keys when the buffer cannot use them, and checks the values that
SB3 would accept silently (``validate_config``).
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Sequence
from typing import Any

from stable_baselines3.common.buffers import ReplayBuffer

from sb3_fer.algorithms import ALGOS
from sb3_fer.buffers import buffer_name, get_buffer_class
from sb3_fer.envs import ensure_registered
from sb3_fer.validation import check_int, check_number
from sb3_fer.zoo.hyperparams import (
    SB3_FER_ONLY_KEYS,
    RunConfig,
    load_hyperparams,
    parse_hyperparams,
    parse_override,
)
from sb3_fer.zoo.references import referenced_class
from sb3_fer.zoo.variants import get_variant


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
    algo: str,
    env_id: str,
    conf: str | None = None,
    buffer: str | None = None,
    params: Sequence[str] = (),
    n_timesteps: int | None = None,
) -> RunConfig:
    """The validated ``RunConfig`` of an entry with ``--buffer``, ``-params`` and ``-n`` applied.

    Parameters
    ----------
    algo, env_id : str
        Algorithm key of ``sb3_fer.algorithms.ALGOS`` and gymnasium env id.
    conf : str, optional
        A ``.yml`` file or a module with ``hyperparams`` (default: the package's file of ``algo``).
    buffer : str, optional
        A registered buffer or a SAC-FER variant; default the entry's.
    params : sequence of str
        ``key:value`` overrides; they win over the entry and the variant. With ``buffer``, a
        ``replay_buffer_class`` among them must name the same buffer (it is refused otherwise).
    n_timesteps : int, optional
        Training length; default the entry's.

    Raises
    ------
    ValueError
        Naming the bad value: unknown algo, env id, buffer, -params entry or hyperparameter, a
        ``buffer`` that ``-params replay_buffer_class`` contradicts, or a value that would make the
        run meaningless (see ``validate_config``).
    """
    if algo not in ALGOS:
        raise ValueError(f"unknown algo {algo!r}; choose one of {', '.join(sorted(ALGOS))}")
    ensure_registered(env_id)
    entry = load_hyperparams(algo, env_id, conf)
    overrides = dict(parse_override(item) for item in params)
    if buffer is None:
        buffer = overrides.pop("replay_buffer_class", None)
    elif "replay_buffer_class" in overrides:
        _check_same_buffer(buffer, overrides.pop("replay_buffer_class"))
    variant = get_variant(buffer) if buffer is not None else None
    if variant is not None and algo != "sac" and variant.needs_sac:
        raise ValueError(
            f"buffer {buffer!r} is a SAC-FER variant with eq. 17 or eq. 18, which only --algo sac has "
            f"(not {algo}); variants without them (fer-window, fer-window-narrow, ...) work with any algo"
        )
    if variant is not None:
        buffer = variant.buffer
    if buffer is not None:
        get_buffer_class(buffer)  # unknown names fail here, before anything is built
        if buffer.lower() != parse_hyperparams(entry).buffer:
            entry.pop("replay_buffer_kwargs", None)  # they were meant for the entry's own buffer
        entry["replay_buffer_class"] = buffer.lower()
    config = parse_hyperparams(entry, overrides)
    explicit = set(overrides)
    if "replay_buffer_kwargs" in overrides:  # the user's dict replaced the entry's: each key in it is theirs
        explicit |= set(config.buffer_kwargs)
    if variant is not None:  # on top of the entry, under -params
        for key in set(variant.resets) - explicit:
            config.buffer_kwargs.pop(key, None)
        config.buffer_kwargs.update({k: v for k, v in variant.buffer_kwargs.items() if k not in explicit})
        if algo == "sac":  # its SAC-FER options: SAC's only, and all off when it is used with another algo
            config.model_kwargs.update({k: v for k, v in variant.model_kwargs.items() if k not in overrides})
    if config.buffer != "fer":
        # The entry's SAC-FER keys had no effect with another buffer; a user's explicit ones are kept
        # (sb3_fer.SAC warns that they have none).
        for key in SB3_FER_ONLY_KEYS - overrides.keys():
            config.model_kwargs.pop(key, None)
    if n_timesteps is not None:
        config.n_timesteps = n_timesteps
    algo_args = constructor_parameters(ALGOS[algo])
    buffer_args = constructor_parameters(get_buffer_class(config.buffer)) - constructor_parameters(ReplayBuffer)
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
    validate_config(config)
    return config


def _check_same_buffer(buffer: str, override: Any) -> None:
    """Refuse ``-params replay_buffer_class:X`` beside a ``--buffer``/``--buffers`` name of another buffer.

    Either could be meant: the override used to win without a word (``--buffer uniform`` trained PER).
    A class reference (``get_class_by_name('sb3_fer.PERReplayBuffer')``) counts as its registry name,
    a variant (``fer-paper``) as its buffer.
    """
    variant = get_variant(buffer)
    wanted = (variant.buffer if variant is not None else buffer).lower()
    named = referenced_class(override, "replay_buffer_class")
    given = buffer_name(named) if isinstance(named, type) else str(named).lower()
    for name in (wanted, given):
        get_buffer_class(name)  # an unknown name is that mistake, not a contradiction
    if given != wanted:
        raise ValueError(
            f"--buffer/--buffers {buffer} and -params replay_buffer_class:{override} name different buffers: "
            "give the buffer once"
        )


def validate_config(config: RunConfig) -> None:
    """Refuse what SB3 accepts without a word but cannot mean what it says.

    ``n_timesteps < 1``; ``learning_starts >= n_timesteps`` (no gradient step would be taken);
    ``buffer_size < 1`` (SB3 makes it one row); ``batch_size < 1``; ``gamma`` outside ``(0, 1]``;
    ``n_envs < 1``; ``tau`` outside ``(0, 1]`` (fails mid-training); ``gradient_steps`` 0 (never
    trains) or below -1; ``train_freq`` below 1; ``n_steps < 1`` (trains 1-step); a
    ``learning_rate`` or ``ent_coef`` that is neither a number, a schedule nor (``ent_coef``) "auto[_x]".
    """
    n_timesteps = check_int("n_timesteps", config.n_timesteps, 1)
    check_int("n_envs", config.n_envs, 1)
    kwargs = config.model_kwargs
    if "buffer_size" in kwargs:
        check_int("buffer_size", kwargs["buffer_size"], 1)
    if "batch_size" in kwargs:
        check_int("batch_size", kwargs["batch_size"], 1)
    if "gamma" in kwargs:
        check_number("gamma", kwargs["gamma"], 0.0, 1.0, low_inclusive=False)
    if "tau" in kwargs:
        check_number("tau", kwargs["tau"], 0.0, 1.0, low_inclusive=False)
    if "n_steps" in kwargs:
        check_int("n_steps", kwargs["n_steps"], 1)
    if "gradient_steps" in kwargs and check_int("gradient_steps", kwargs["gradient_steps"], -1) == 0:
        raise ValueError("gradient_steps=0: the run would never train; use -1 (one per env step) or >= 1")
    if "train_freq" in kwargs:
        frequency = kwargs["train_freq"]
        check_int("train_freq", frequency[0] if isinstance(frequency, (tuple, list)) else frequency, 1)
    if "learning_rate" in kwargs and not callable(kwargs["learning_rate"]):
        check_number("learning_rate", kwargs["learning_rate"], 0.0, low_inclusive=False)
    ent_coef = kwargs.get("ent_coef")
    if isinstance(ent_coef, str):
        _check_auto_ent_coef(ent_coef)
    elif ent_coef is not None:
        check_number("ent_coef", ent_coef, 0.0)
    learning_starts = kwargs.get("learning_starts")
    if learning_starts is not None and check_int("learning_starts", learning_starts, 0) >= n_timesteps:
        raise ValueError(
            f"learning_starts={learning_starts} >= n_timesteps={n_timesteps}: the run would collect random "
            "transitions and never train; lower learning_starts or raise n_timesteps"
        )


def _check_auto_ent_coef(value: str) -> None:
    """SB3's learnt entropy coefficients: ``"auto"``, or ``"auto_X"`` starting from ``X > 0``.

    SB3 reads ``"autoX"`` as ``"auto"`` without a word, and fails on ``"auto_abc"`` or ``"auto_0"``
    with a bare float or assertion error, naming neither the key nor the value.
    """
    initial = value.removeprefix("auto_")
    try:
        valid = value == "auto" or (initial != value and 0 < float(initial) < math.inf)
    except ValueError:
        valid = False
    if not valid:
        raise ValueError(f"ent_coef must be a number >= 0, 'auto' or 'auto_X' with X > 0, got {value!r}")
