"""The state of a training or evaluation ``VecEnv`` mid-episode, captured and restored in place.

What is captured, layer by layer from the outside in:

- every ``VecEnvWrapper`` (``VecNormalize``'s running statistics and returns, ``VecFrameStack``'s
  stacked frames, ...): its attributes, all but the wrapped env and its spaces;
- the ``DummyVecEnv``: its observation/reward/done buffers and the reset seeds it has not used yet;
- every sub-env, wrappers included (``Monitor``'s episode counters, ``TimeLimit``'s elapsed steps):
  - an env that pickles whole (classic control, highway-env: plain Python objects) is pickled whole;
  - a MuJoCo env (``gymnasium.envs.mujoco.MujocoEnv``) pickles as a fresh copy of itself (gymnasium's
    ``EzPickle``), so its whole ``MjData`` is added and copied back with ``mj_copyData``, and its own
    ``np_random``. The integration state alone (``mj_getState``) is not enough: the envs read derived
    quantities left by the last step (Ant-v5's reward reads ``xpos`` before stepping);
  - any other env whose pickle rebuilds it from its constructor arguments (``EzPickle``: Box2D,
    ALE/Atari, ...) cannot be restored mid-episode: :class:`UnsupportedEnvError` names it.

Other ``VecEnv`` classes (``SubprocVecEnv``) are refused the same way: their envs live in other processes.
"""

from __future__ import annotations

import pickle
import sys
from typing import Any

import gymnasium as gym
from gymnasium.utils import EzPickle
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, VecEnvWrapper

# Live objects that the restored state must keep: the wrapped env, and the spaces the model shares.
_KEEP = frozenset({"venv", "envs", "class_attributes", "observation_space", "action_space"})


class UnsupportedEnvError(TypeError):
    """An env whose state cannot be captured for an exact resume."""


def _mujoco_env_class() -> Any:
    """gymnasium's ``MujocoEnv``, or None while its module is not imported: then no env can be one, and
    importing it (and MuJoCo) for a Pendulum would make MuJoCo a requirement of every checkpoint."""
    module = sys.modules.get("gymnasium.envs.mujoco.mujoco_env")
    return None if module is None else module.MujocoEnv


def _env_name(env: gym.Env) -> str:
    spec = getattr(env.unwrapped, "spec", None)
    return spec.id if spec is not None else type(env.unwrapped).__name__


def check_supported(venv: VecEnv) -> None:
    """Raise :class:`UnsupportedEnvError` if the state of ``venv`` (a chain ending in a
    ``DummyVecEnv``) cannot be captured, before any training relies on it: its structure is checked,
    then a capture is tried (a wrapper holding a window or a file does not pickle)."""
    base = _check_structure(venv)
    try:
        _capture(venv)
    except (pickle.PicklingError, TypeError, AttributeError, ValueError) as error:
        name = _env_name(base.envs[0])
        raise UnsupportedEnvError(f"cannot checkpoint {name}: its state does not pickle ({error})") from None


def _check_structure(venv: VecEnv) -> DummyVecEnv:
    while isinstance(venv, VecEnvWrapper):
        venv = venv.venv
    if not isinstance(venv, DummyVecEnv):
        raise UnsupportedEnvError(
            f"cannot checkpoint a {type(venv).__name__}: its envs live elsewhere; use a DummyVecEnv (SB3's default)"
        )
    for env in venv.envs:
        _check_env_supported(env)
    return venv


def _check_env_supported(env: gym.Env) -> None:
    base = env.unwrapped
    mujoco_env = _mujoco_env_class()
    if isinstance(base, EzPickle) and not (mujoco_env is not None and isinstance(base, mujoco_env)):
        raise UnsupportedEnvError(
            f"cannot checkpoint {_env_name(env)} mid-episode: {type(base).__name__} pickles as a fresh env "
            "(gymnasium EzPickle), and sb3_fer restores only MuJoCo envs and envs that pickle whole "
            "(classic control, highway-env)"
        )


def capture_env(env: gym.Env) -> dict[str, Any]:
    """One sub-env with its wrappers, as a picklable dict."""
    _check_env_supported(env)
    state: dict[str, Any] = {"pickle": pickle.dumps(env, protocol=pickle.HIGHEST_PROTOCOL)}
    base: Any = env.unwrapped
    mujoco_env = _mujoco_env_class()
    if mujoco_env is not None and isinstance(base, mujoco_env):
        from sb3_fer.checkpoint.mujoco_state import capture_mujoco

        state.update(capture_mujoco(base))
    return state


def restore_env(state: dict[str, Any]) -> gym.Env:
    """A sub-env in the state :func:`capture_env` captured."""
    env = pickle.loads(state["pickle"])
    if "mujoco" in state:
        from sb3_fer.checkpoint.mujoco_state import restore_mujoco

        restore_mujoco(env.unwrapped, state)
    return env


def _attributes(obj: object) -> dict[str, Any]:
    return {key: value for key, value in vars(obj).items() if key not in _KEEP}


def capture_vec_env(venv: VecEnv) -> dict[str, Any]:
    """The whole chain of ``venv``, from its outermost wrapper to every sub-env."""
    _check_structure(venv)
    return _capture(venv)


def _capture(venv: VecEnv) -> dict[str, Any]:
    wrappers = []
    while isinstance(venv, VecEnvWrapper):
        wrappers.append((type(venv).__name__, pickle.dumps(_attributes(venv), protocol=pickle.HIGHEST_PROTOCOL)))
        venv = venv.venv
    assert isinstance(venv, DummyVecEnv)  # _check_structure
    return {
        "wrappers": wrappers,
        "vec_env": pickle.dumps(_attributes(venv), protocol=pickle.HIGHEST_PROTOCOL),
        "envs": [capture_env(env) for env in venv.envs],
    }


def restore_vec_env(venv: VecEnv, state: dict[str, Any]) -> None:
    """Put ``venv`` (built as the checkpointed one was) in the captured ``state``, in place.

    Raises
    ------
    ValueError
        If the chain of wrappers or the number of envs differs from the captured one.
    """
    layers = []
    while isinstance(venv, VecEnvWrapper):
        layers.append(venv)
        venv = venv.venv
    names = [type(layer).__name__ for layer in layers]
    if names != [name for name, _ in state["wrappers"]] or not isinstance(venv, DummyVecEnv):
        raise ValueError(
            f"env wrappers {names + [type(venv).__name__]} differ from the checkpoint's "
            f"{[name for name, _ in state['wrappers']] + ['DummyVecEnv']}"
        )
    if len(venv.envs) != len(state["envs"]):
        raise ValueError(f"n_envs={len(venv.envs)} differs from the checkpoint's {len(state['envs'])}")
    for layer, (_, attributes) in zip(layers, state["wrappers"]):
        layer.__dict__.update(pickle.loads(attributes))
    venv.__dict__.update(pickle.loads(state["vec_env"]))
    for index, env_state in enumerate(state["envs"]):
        old = venv.envs[index]
        venv.envs[index] = restore_env(env_state)
        old.close()
