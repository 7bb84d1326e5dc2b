"""Benchmark grids written once as YAML files (``benchmarks/grids/*.yml``) and run by ``sb3-fer bench --grid``.

A grid file holds what defines the runs, with the names of ``sb3-fer bench``'s flags::

    algo: td3                                  # sac, td3, ddpg or dqn
    envs: [Hopper-v5, HalfCheetah-v5, Ant-v5]
    buffers: [uniform, per, fer]               # buffers or SAC-FER variants
    seeds: 3                                   # seeds 0..2; or a list of seeds, e.g. [3, 4]
    n_timesteps: 100000
    eval_freq: 5000                            # optional, default 5000
    eval_episodes: 10                          # optional, default 10
    conf: null                                 # optional hyperparameter file, default the package's
    params: []                                 # optional -params overrides, e.g. ["learning_starts:1000"]
    critic_probe: false                        # optional, TD3/DDPG: also write probe/* diagnostics
    output: benchmarks/results/td3-100k        # results directory, relative to the working directory

How the grid runs (``--jobs``, ``--ray``, ``--shard``, ``--checkpoint-freq``) stays on the command
line: it does not change the results. Unknown keys and values of the wrong type are refused, naming them.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import yaml


@dataclass(frozen=True)
class Grid:
    """One grid file's runs: envs x buffers x seeds, at one budget and one set of overrides."""

    algo: str
    envs: tuple[str, ...]
    buffers: tuple[str, ...]
    seeds: int | tuple[int, ...]
    n_timesteps: int
    output: str
    eval_freq: int = 5000
    eval_episodes: int = 10
    conf: str | None = None
    params: tuple[str, ...] = ()
    critic_probe: bool = False


_REQUIRED = ("algo", "envs", "buffers", "seeds", "n_timesteps", "output")
_LISTS = ("envs", "buffers", "params")
_INTS = ("n_timesteps", "eval_freq", "eval_episodes")


def load_grid(path: str | Path) -> Grid:
    """Read and check a grid file.

    Raises
    ------
    ValueError
        Unreadable YAML, a missing or unknown key, or a value of the wrong type, named with the file.
    """
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as error:
        raise ValueError(f"grid file {path}: cannot read it ({error})") from None
    if not isinstance(data, dict):
        raise ValueError(f"grid file {path}: expected a mapping of keys, got {type(data).__name__}")
    known = {field.name for field in fields(Grid)}
    unknown = sorted(set(map(str, data)) - known)
    if unknown:
        raise ValueError(f"grid file {path}: unknown key(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}")
    missing = [key for key in _REQUIRED if key not in data]
    if missing:
        raise ValueError(f"grid file {path}: missing key(s) {', '.join(missing)}")
    values: dict[str, Any] = {}
    for key, value in data.items():
        if key in _LISTS:
            if not isinstance(value, list) or not all(isinstance(item, str) for item in value):
                raise ValueError(f"grid file {path}: {key} must be a list of strings, got {value!r}")
            if key != "params" and (not value or len(set(value)) != len(value)):
                raise ValueError(f"grid file {path}: {key} must be a non-empty list without repeats, got {value!r}")
            value = tuple(value)
        elif key == "seeds":
            value = _seeds(path, value)
        elif key == "critic_probe":
            if not isinstance(value, bool):
                raise ValueError(f"grid file {path}: critic_probe must be true or false, got {value!r}")
        elif key in _INTS:
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"grid file {path}: {key} must be an integer >= 1, got {value!r}")
        elif value is not None and not isinstance(value, str):
            raise ValueError(f"grid file {path}: {key} must be a string, got {value!r}")
        values[key] = value
    if values.get("output") is None:
        raise ValueError(f"grid file {path}: output must be a directory, got None")
    return Grid(**values)


def _seeds(path: Path, value: Any) -> int | tuple[int, ...]:
    """A count ``K >= 1`` (seeds ``0 .. K-1``) or a non-empty list of distinct seeds ``>= 0``."""
    if isinstance(value, int) and not isinstance(value, bool) and value >= 1:
        return value
    if (
        isinstance(value, list)
        and value
        and all(isinstance(seed, int) and not isinstance(seed, bool) and seed >= 0 for seed in value)
        and len(set(value)) == len(value)
    ):
        return tuple(value)
    raise ValueError(
        f"grid file {path}: seeds must be an integer >= 1 (seeds 0..K-1) or a list of distinct seeds >= 0, "
        f"got {value!r}"
    )
