"""The replay-buffer contract every registered buffer keeps, as checks a test suite can call.

``check_buffer_contract("name")`` runs them all on the buffer registered as ``name`` (yours too, after
``sb3_fer.register_buffer``) and raises ``AssertionError`` naming the first broken promise. The
buffer is filled with *counter* transitions: observation ``[t, env]``, next observation ``[t + 1, env]``,
and action, reward, done and timeout all functions of ``(t, env)``, so every sampled field can be
checked against the transition it claims to be. The promises, those of SB3's ``ReplayBuffer``:

- ``sample(batch_size, env)`` returns float tensors of SB3's shapes on the buffer's device, whose
  fields belong to one stored transition; ``dones`` is ``done * (1 - timeout)`` (timeout handling);
- only valid transitions: never a row not yet written, never one overwritten after wrap-around, and
  under ``optimize_memory_usage`` never the row at ``pos`` of a full buffer;
- every env column of ``n_envs > 1`` is drawn;
- an empty buffer refuses to sample with ``ValueError``, and so does ``batch_size < 1`` (for
  sb3_fer's buffers; SB3's own ``ReplayBuffer`` returns an empty batch for 0);
- observations and rewards are normalised at sample time by ``env`` (VecNormalize);
- a pickled and restored buffer (``save_replay_buffer``/``load_replay_buffer``) samples the same
  batches for the same seed.
"""

from __future__ import annotations

import pickle
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces

from sb3_fer.buffers.registry import get_buffer_class

OBS_SPACE = spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float32)
ACT_SPACE = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)


def _action(t: np.ndarray, env: np.ndarray) -> np.ndarray:
    return ((t * 7 + env) % 11) / 11.0 - 0.5


def _reward(t: np.ndarray, env: np.ndarray) -> np.ndarray:
    return t + 0.25 * env


def _done(t: np.ndarray, env: np.ndarray) -> np.ndarray:
    return (t + env) % 5 == 4


def _timeout(t: np.ndarray, env: np.ndarray) -> np.ndarray:
    return _done(t, env) & ((t + env) % 10 == 9)


def make_buffer(name: str, size: int = 50, n_envs: int = 1, optimize_memory_usage: bool = False, **kwargs: Any) -> Any:
    """The buffer registered as ``name`` on the counter spaces (CPU)."""
    buffer_class = get_buffer_class(name)
    buffer = buffer_class(
        size,
        OBS_SPACE,
        ACT_SPACE,
        device="cpu",
        n_envs=n_envs,
        optimize_memory_usage=optimize_memory_usage,
        handle_timeout_termination=not optimize_memory_usage,  # SB3 refuses both at once
        **kwargs,
    )
    if hasattr(buffer, "priorities_fed_back"):
        buffer.priorities_fed_back = True  # sampled without an algorithm on purpose: no PER warning
    return buffer


def fill(buffer: Any, n_steps: int, start: int = 0) -> None:
    """Add ``n_steps`` counter transitions for every env."""
    envs = np.arange(buffer.n_envs)
    for t in range(start, start + n_steps):
        times = np.full(buffer.n_envs, t)
        obs = np.stack([times, envs], axis=1).astype(np.float32)
        next_obs = obs + np.array([1.0, 0.0], dtype=np.float32)
        timeouts = _timeout(times, envs)
        infos = [{"TimeLimit.truncated": bool(timeout)} for timeout in timeouts]
        action = _action(times, envs).reshape(-1, 1)
        buffer.add(obs, next_obs, action, _reward(times, envs), _done(times, envs), infos)


def check_samples(buffer: Any, n_added: int, batch_size: int = 64, n_batches: int = 20) -> None:
    """Every sampled field belongs to one valid stored transition; every env column is drawn."""
    capacity = buffer.buffer_size
    oldest = max(n_added - capacity, 0)
    if buffer.optimize_memory_usage and n_added >= capacity:
        oldest += 1  # the row at pos was overwritten by the newest next observation
    seen_envs = set()
    for _ in range(n_batches):
        data = buffer.sample(batch_size)
        for field in ("observations", "actions", "next_observations", "dones", "rewards"):
            tensor = getattr(data, field)
            assert isinstance(tensor, th.Tensor), f"{field} is {type(tensor).__name__}, not a torch.Tensor"
            assert tensor.dtype == th.float32, f"{field} has dtype {tensor.dtype}, expected float32"
            assert tensor.device.type == "cpu" and tensor.shape[0] == batch_size, f"{field} shape {tensor.shape}"
        assert data.observations.shape == (batch_size, 2) and data.actions.shape == (batch_size, 1)
        assert data.rewards.shape == (batch_size, 1) and data.dones.shape == (batch_size, 1)
        obs, next_obs = data.observations.numpy(), data.next_observations.numpy()
        t, env = obs[:, 0].astype(np.int64), obs[:, 1].astype(np.int64)
        assert ((oldest <= t) & (t < n_added)).all(), f"sampled t outside the valid [{oldest}, {n_added}): {t}"
        assert ((0 <= env) & (env < buffer.n_envs)).all(), f"sampled env column outside [0, {buffer.n_envs})"
        np.testing.assert_array_equal(next_obs, obs + [1.0, 0.0], err_msg="next_observations not of the same row")
        np.testing.assert_allclose(data.actions.numpy()[:, 0], _action(t, env), atol=1e-6, err_msg="actions")
        np.testing.assert_allclose(data.rewards.numpy()[:, 0], _reward(t, env), atol=1e-5, err_msg="rewards")
        timeout = _timeout(t, env) if buffer.handle_timeout_termination else np.zeros_like(t, dtype=bool)
        expected_dones = (_done(t, env) & ~timeout).astype(np.float32)
        np.testing.assert_array_equal(data.dones.numpy()[:, 0], expected_dones, err_msg="dones * (1 - timeouts)")
        seen_envs |= set(env.tolist())
    assert seen_envs == set(range(buffer.n_envs)), f"env columns drawn: {sorted(seen_envs)}"


def check_refusals(name: str) -> None:
    """Empty buffer and ``batch_size < 1`` raise ``ValueError``."""
    buffer = make_buffer(name)
    try:
        buffer.sample(4)
    except ValueError:
        pass
    else:
        raise AssertionError(f"{name}: sample() on an empty buffer did not raise ValueError")
    if type(buffer).__module__.startswith("stable_baselines3"):
        return
    fill(buffer, 10)
    for bad in (0, -1):
        try:
            buffer.sample(bad)
        except ValueError:
            continue
        raise AssertionError(f"{name}: sample({bad}) did not raise ValueError")


def check_vec_normalize(name: str) -> None:
    """``sample(env=VecNormalize)`` normalises observations and rewards as VecNormalize does."""
    import gymnasium as gym
    from stable_baselines3.common.running_mean_std import RunningMeanStd
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    venv = VecNormalize(DummyVecEnv([lambda: gym.make("Pendulum-v1")]), clip_obs=3.0)
    assert isinstance(venv.obs_rms, RunningMeanStd)  # a Box observation space: one running mean, no dict
    venv.obs_rms.mean, venv.obs_rms.var = np.array([10.0, 0.5]), np.array([25.0, 4.0])  # clips some t
    venv.ret_rms.var = np.array(9.0)
    buffer = make_buffer(name)
    fill(buffer, 40)
    np.random.seed(0)
    raw = buffer.sample(32)
    np.random.seed(0)
    normalized = buffer.sample(32, env=venv)
    expected_obs = venv.normalize_obs(raw.observations.numpy())
    assert isinstance(expected_obs, np.ndarray)
    np.testing.assert_allclose(normalized.observations.numpy(), expected_obs, rtol=1e-6, err_msg="obs normalisation")
    expected_rewards = venv.normalize_reward(raw.rewards.numpy())
    np.testing.assert_allclose(normalized.rewards.numpy(), expected_rewards, rtol=1e-6, err_msg="reward normalisation")


def check_pickle_round_trip(name: str) -> None:
    """A restored buffer (what ``save_replay_buffer`` writes) samples what the original samples."""
    buffer = make_buffer(name, n_envs=2)
    fill(buffer, 70)
    restored = pickle.loads(pickle.dumps(buffer))
    np.random.seed(3)
    first = buffer.sample(16)
    np.random.seed(3)
    second = restored.sample(16)
    for field in ("observations", "actions", "next_observations", "dones", "rewards"):
        assert th.equal(getattr(first, field), getattr(second, field)), f"{field} differs after a pickle round trip"


def check_buffer_contract(name: str) -> None:
    """Every check above on the buffer registered as ``name``; ``AssertionError`` on the first failure."""
    for n_envs, optimize_memory_usage in ((1, False), (3, False), (1, True), (3, True)):
        buffer = make_buffer(name, size=50, n_envs=n_envs, optimize_memory_usage=optimize_memory_usage)
        fill(buffer, 7)  # partly filled
        check_samples(buffer, n_added=7)
        fill(buffer, 90, start=7)  # wrapped around (buffer_size is 50 // n_envs rows)
        check_samples(buffer, n_added=97)
    check_vec_normalize(name)
    check_pickle_round_trip(name)
    check_refusals(name)
