"""The physics state of a gymnasium MuJoCo env, which pickling the env does not carry.

Imported by :mod:`sb3_fer.checkpoint.env_state` only for an env that is a ``MujocoEnv``, so that a
checkpoint of any other env needs no MuJoCo (the import contract in pyproject.toml allows this module,
and only it, to import ``mujoco``). ``MjData`` pickles; its copy into the unpickled env's own data,
bound to that env's ``MjModel``, is what restores it.
"""

from __future__ import annotations

import pickle
from typing import Any

import mujoco


def capture_mujoco(base: Any) -> dict[str, Any]:
    """``base`` (an unwrapped ``MujocoEnv``)'s ``MjData`` and its generator's state."""
    return {
        "mujoco": pickle.dumps(base.data, protocol=pickle.HIGHEST_PROTOCOL),
        "np_random": base.np_random.bit_generator.state,
    }


def restore_mujoco(base: Any, state: dict[str, Any]) -> None:
    """Put what :func:`capture_mujoco` captured back into ``base``."""
    mujoco.mj_copyData(base.data, base.model, pickle.loads(state["mujoco"]))
    base.np_random.bit_generator.state = state["np_random"]
