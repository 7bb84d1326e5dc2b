"""Zoo-style hyperparameter files: load an entry, apply ``-params`` overrides, split it for the builder.

The files follow rl-baselines3-zoo's format (keyed by env id; ``policy_kwargs`` and
``replay_buffer_kwargs`` may be strings such as ``"dict(net_arch=[256, 256])"``;
``replay_buffer_class`` is a registry name here, e.g. ``fer``, or a class reference as the
``sb3_fer.zoo.<algo>`` modules write it for rl_zoo3). A run's ``config.yml`` (one entry, not keyed by
env id; ``sb3-fer train``'s or rl_zoo3's) is a valid source too.
"""

from __future__ import annotations

import copy
import importlib
import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from sb3_fer.sac_fer_options import SACFEROptions
from sb3_fer.validation import check_int, check_number
from sb3_fer.zoo.references import ConfigLoader, referenced_class

HYPERPARAMS_DIR = Path(__file__).parent / "hyperparams"

# Keys the zoo handles itself rather than passing to the algorithm's constructor.
_RUN_KEYS = {"n_timesteps", "policy", "n_envs", "normalize", "noise_type", "noise_std", "env_wrapper", "frame_stack"}
_UNSUPPORTED_KEYS = {"callback", "vec_env_wrapper", "normalize_kwargs"}
# SAC-FER's options (sb3_fer.SAC's own constructor arguments): not understood by stock SB3 (hence by rl_zoo3).
SB3_FER_ONLY_KEYS = frozenset(SACFEROptions.names())
_FLOAT = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+")


def is_single_entry(entries: Any) -> bool:
    """Whether a loaded hyperparameter source is one entry (a run's config.yml), not keyed by env id."""
    # In a file keyed by env id, every value is an entry (a mapping); an entry's policy never is.
    return isinstance(entries, dict) and "policy" in entries and not isinstance(entries["policy"], dict)


def _evaluate(value: Any, key: str) -> Any:
    """Turn zoo-style strings such as ``"dict(net_arch=[64, 64])"`` into Python objects."""
    if not isinstance(value, str):
        return value
    import torch.nn as nn

    try:
        return eval(value, {"__builtins__": {}}, {"dict": dict, "nn": nn, "list": list, "tuple": tuple})
    except Exception as error:
        raise ValueError(f"hyperparameter {key}={value!r} is not a valid Python expression: {error}") from None


def hyperparams_file(algo: str) -> Path:
    """The package's YAML file for ``algo``."""
    return HYPERPARAMS_DIR / f"{algo}.yml"


def load_entries(algo: str, conf: str | Path | None = None) -> dict[str, dict[str, Any]]:
    """All entries of a hyperparameter source, keyed by env id.

    Parameters
    ----------
    algo : str
        ``sac``, ``td3`` or ``ddpg``: selects the package's file when ``conf`` is None.
    conf : str or Path, optional
        A YAML file, or (as rl_zoo3's ``-conf``) an importable module exposing ``hyperparams``. A
        run's ``config.yml`` is one entry: it is returned as it is (see ``is_single_entry``).
    """
    if conf is None:
        path = hyperparams_file(algo)
    elif str(conf).endswith((".yml", ".yaml")):
        path = Path(conf)
        if not path.is_file():
            raise ValueError(f"hyperparameter file {str(conf)!r} does not exist")
    else:
        try:
            return copy.deepcopy(importlib.import_module(str(conf)).hyperparams)
        except (ImportError, AttributeError) as error:
            raise ValueError(
                f"-conf {conf!r} is neither a .yml file nor a module with `hyperparams`: {error}"
            ) from None
    with open(path) as stream:
        try:
            entries = yaml.load(stream, Loader=ConfigLoader)
        except yaml.YAMLError as error:
            mark = getattr(error, "problem_mark", None)
            where = f"{path}:{mark.line + 1}" if mark is not None else str(path)
            problem = getattr(error, "problem", None) or str(error).splitlines()[0]
            raise ValueError(f"hyperparameter file {where}: malformed YAML: {problem}") from None
    if not isinstance(entries, dict):
        raise ValueError(f"hyperparameter file {str(path)!r} is not a mapping of env ids to entries")
    return entries


def load_hyperparams(algo: str, env_id: str, conf: str | Path | None = None) -> dict[str, Any]:
    """The raw entry for ``env_id`` (a copy), as written in the file, checked to parse (a bad value is
    reported naming the entry, the key and the value).

    A run's ``config.yml`` (one entry) is that entry, for the env its run was made on: when the
    ``args.yml`` next to it (``sb3-fer train``'s and rl_zoo3's layout) names another env, it is refused.
    """
    entries = load_entries(algo, conf)
    if is_single_entry(entries):
        _check_run_env(Path(str(conf)), env_id)
        return _checked_entry(entries, f"{str(conf)!r}")
    source = conf or hyperparams_file(algo).name
    if env_id not in entries:
        raise ValueError(f"no hyperparameters for env {env_id!r} in {source}; available: {', '.join(sorted(entries))}")
    return _checked_entry(entries[env_id], f"entry {env_id!r} of {source}")


def _checked_entry(entry: Any, where: str) -> dict[str, Any]:
    """A copy of ``entry`` if ``parse_hyperparams`` reads it; else its error, saying ``where`` the entry is.

    Checked here, where the file and env are known, so that a bad value in a file (``n_envs: two``)
    is reported with its entry rather than as a bare key.
    """
    if not isinstance(entry, dict):
        raise ValueError(f"{where} must be a mapping of hyperparameters, got {entry!r}")
    try:
        parse_hyperparams(entry)
    except (TypeError, ValueError) as error:
        raise (TypeError if isinstance(error, TypeError) else ValueError)(f"{where}: {error}") from None
    return copy.deepcopy(entry)


def _check_run_env(config_path: Path, env_id: str) -> None:
    """Refuse a run's config.yml for another env than the one its ``args.yml`` records."""
    try:
        recorded = yaml.load((config_path.parent / "args.yml").read_text(), Loader=ConfigLoader)
    except (OSError, yaml.YAMLError):
        return  # a config.yml on its own: nothing says which env it was for
    run_env = recorded.get("env") if isinstance(recorded, dict) else None
    if run_env is not None and str(run_env) != env_id:
        raise ValueError(f"-conf {str(config_path)!r} is the config of a {run_env} run, not of --env {env_id}")


def parse_override(text: str) -> tuple[str, Any]:
    """``"key:value"`` -> ``(key, value)`` with the value read as YAML (numbers, bools, strings)."""
    key, sep, value = text.partition(":")
    if not sep or not key:
        raise ValueError(f"-params entries must look like key:value, got {text!r}")
    try:
        parsed = yaml.safe_load(value)
    except yaml.YAMLError:
        raise ValueError(f"-params {text!r}: value is not valid YAML") from None
    # YAML 1.1 reads 1e-3 (no dot) as a string; a command line user means the number, and by
    # buffer_size:1e6 an int.
    if isinstance(parsed, str) and _FLOAT.fullmatch(parsed.strip()):
        parsed = float(parsed)
        parsed = int(parsed) if parsed.is_integer() else parsed
    return key, parsed


@dataclass
class RunConfig:
    """An entry split into what the builder needs: env settings, buffer, and constructor kwargs."""

    n_timesteps: int
    policy: str
    n_envs: int = 1
    normalize: dict[str, Any] | None = None
    noise_type: str | None = None
    noise_std: float = 0.1
    env_wrapper: list[tuple[str, dict[str, Any]]] = field(default_factory=list)
    frame_stack: int | None = None
    buffer: str = "uniform"
    buffer_kwargs: dict[str, Any] = field(default_factory=dict)
    model_kwargs: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """Back to a zoo-style entry (the effective hyperparameters saved next to a trained model)."""
        entry: dict[str, Any] = {"n_timesteps": self.n_timesteps, "policy": self.policy, "n_envs": self.n_envs}
        if self.normalize is not None:
            entry["normalize"] = _zoo_string(self.normalize)
        if self.env_wrapper:
            entry["env_wrapper"] = [{path: dict(kwargs)} for path, kwargs in self.env_wrapper]
        if self.frame_stack is not None:
            entry["frame_stack"] = self.frame_stack
        if self.noise_type is not None:
            entry.update(noise_type=self.noise_type, noise_std=self.noise_std)
        entry["replay_buffer_class"] = self.buffer
        if self.buffer_kwargs:
            entry["replay_buffer_kwargs"] = _zoo_string(self.buffer_kwargs)
        for key, value in self.model_kwargs.items():
            entry[key] = _zoo_string(value) if isinstance(value, dict) else value
        return entry

    def snapshot(self) -> dict[str, Any]:
        """:meth:`to_dict` as JSON values (classes and callables by their repr): what a checkpointed or
        finished run records, and must match to be resumed or reused."""
        loaded: dict[str, Any] = json.loads(json.dumps(self.to_dict(), default=repr))
        return loaded


def _zoo_string(mapping: dict[str, Any]) -> str:
    """``{"net_arch": [64]}`` -> ``"dict(net_arch=[64])"``; classes such as ``nn.ReLU`` by name."""

    def render(value: Any) -> str:
        if isinstance(value, type):
            return f"nn.{value.__name__}" if value.__module__.startswith("torch.nn") else value.__name__
        return repr(value)

    return "dict(" + ", ".join(f"{key}={render(value)}" for key, value in mapping.items()) + ")"


def parse_hyperparams(entry: dict[str, Any], overrides: dict[str, Any] | None = None) -> RunConfig:
    """Split a zoo entry (plus ``-params`` overrides) into a ``RunConfig``."""
    entry = {**entry, **(overrides or {})}
    unsupported = sorted(_UNSUPPORTED_KEYS & entry.keys())
    if unsupported:
        raise ValueError(f"hyperparameter {unsupported[0]!r} is not supported by sb3-fer's trainer")
    if "policy" not in entry or "n_timesteps" not in entry:
        raise ValueError("a hyperparameter entry needs at least `policy` and `n_timesteps`")
    normalize = _evaluate(entry.get("normalize", False), "normalize")
    if normalize is True:
        normalize = {}
    elif normalize is False:
        normalize = None
    elif not isinstance(normalize, dict):
        raise ValueError(f"hyperparameter normalize must be a bool or a dict, got {normalize!r}")
    buffer_kwargs = _evaluate(entry.get("replay_buffer_kwargs", {}), "replay_buffer_kwargs") or {}
    if not isinstance(buffer_kwargs, dict):
        raise ValueError(f"replay_buffer_kwargs must be a dict, got {buffer_kwargs!r}")
    buffer = referenced_class(entry.get("replay_buffer_class") or "uniform", "replay_buffer_class")
    if not isinstance(buffer, str):
        buffer = _registry_name(buffer)
    model_kwargs = {k: _evaluate(v, k) if k == "policy_kwargs" else v for k, v in entry.items()}
    for key in _RUN_KEYS | {"replay_buffer_class", "replay_buffer_kwargs"}:
        model_kwargs.pop(key, None)
    return RunConfig(
        n_timesteps=check_int("n_timesteps", _number_from_string(entry["n_timesteps"])),
        policy=entry["policy"],
        n_envs=check_int("n_envs", _number_from_string(entry.get("n_envs", 1))),
        normalize=normalize,
        noise_type=entry.get("noise_type"),
        noise_std=check_number("noise_std", _number_from_string(entry.get("noise_std", 0.1)), 0.0),
        env_wrapper=_parse_env_wrapper(entry.get("env_wrapper")),
        frame_stack=None if entry.get("frame_stack") is None else check_int("frame_stack", entry["frame_stack"], 1),
        buffer=buffer,
        buffer_kwargs=buffer_kwargs,
        model_kwargs=model_kwargs,
    )


def _number_from_string(value: Any) -> Any:
    """A string that spells a number as that float, any other value as it is.

    YAML 1.1 reads ``1e6`` (no dot) as a string, which zoo files mean as the number; what is left a
    string (``abc``) is refused by the check that follows, naming the key.
    """
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            pass
    return value


def _parse_env_wrapper(value: Any) -> list[tuple[str, dict[str, Any]]]:
    """rl-baselines3-zoo's ``env_wrapper``: ``"module.Class"``, ``{"module.Class": {kwargs}}`` or a list
    of either, applied in order (innermost first)."""
    if value is None:
        return []
    wrappers = []
    kwargs: Any  # a YAML value until checked below
    for item in value if isinstance(value, list) else [value]:
        if isinstance(item, str):
            path, kwargs = item, {}
        elif isinstance(item, dict) and len(item) == 1:
            ((path, kwargs),) = item.items()
            kwargs = {} if kwargs is None else kwargs
        else:
            path, kwargs = None, None
        if not isinstance(path, str) or "." not in path or not isinstance(kwargs, dict):
            raise ValueError(
                f"hyperparameter env_wrapper entries must be 'module.Class' or {{'module.Class': {{kwargs}}}}, "
                f"got {item!r}"
            )
        wrappers.append((path, dict(kwargs)))
    return wrappers


def _registry_name(buffer_class: type) -> str:
    from sb3_fer.buffers import buffer_name

    return buffer_name(buffer_class)
