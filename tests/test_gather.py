"""The flat gather returns exactly what SB3's ``ReplayBuffer._get_samples`` returns for the same draws."""

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecNormalize

from sb3_fer import CERReplayBuffer, EREReplayBuffer, FERReplayBuffer

OBS = spaces.Box(-10, 10, (3, 2), np.float32)
ACT = spaces.Box(-1, 1, (2,), np.float32)


def filled(buffer_class, n_envs, optimize_memory_usage, steps=37, size=16):
    # SB3 refuses optimize_memory_usage together with timeout handling.
    kwargs = {"optimize_memory_usage": optimize_memory_usage, "handle_timeout_termination": not optimize_memory_usage}
    buffer = buffer_class(size, OBS, ACT, device="cpu", n_envs=n_envs, **kwargs)
    rng = np.random.default_rng(0)
    for _ in range(steps):  # wraps around twice
        obs, next_obs = rng.normal(size=(2, n_envs, 3, 2)).astype(np.float32)
        done = rng.random(n_envs) < 0.3
        infos = [{"TimeLimit.truncated": bool(rng.random() < 0.5)} for _ in range(n_envs)]
        buffer.add(obs, next_obs, rng.uniform(-1, 1, (n_envs, 2)), rng.normal(size=n_envs), done, infos)
    return buffer


@pytest.mark.parametrize("buffer_class", [FERReplayBuffer, EREReplayBuffer, CERReplayBuffer])
@pytest.mark.parametrize(("n_envs", "optimize_memory_usage"), [(1, False), (3, False), (3, True)])
@pytest.mark.parametrize("normalize", [False, True])
def test_flat_gather_equals_sb3_get_samples(buffer_class, n_envs, optimize_memory_usage, normalize):
    assert buffer_class._get_samples is not ReplayBuffer._get_samples  # so this compares two gathers
    buffer = filled(buffer_class, n_envs, optimize_memory_usage)
    env = None
    if normalize:
        env = VecNormalize(make_vec_env("Pendulum-v1", n_envs=1, seed=0))
        env.obs_rms = type(env.obs_rms)(shape=(3, 2))
        env.obs_rms.mean, env.obs_rms.var = np.full((3, 2), 0.5), np.full((3, 2), 2.0)
        env.ret_rms.var = np.array(4.0)
    rows = np.random.default_rng(1).integers(0, buffer.buffer_size, size=64)
    np.random.seed(7)
    ours = buffer._get_samples(rows, env=env)
    np.random.seed(7)
    theirs = ReplayBuffer._get_samples(buffer, rows, env=env)
    for field in theirs._fields:
        a, b = getattr(ours, field), getattr(theirs, field)
        if b is None:
            assert a is None, field
            continue
        assert a.dtype == b.dtype and a.shape == b.shape and th.equal(a, b), field
    # The tensors own fresh memory: writing to them never touches the buffer.
    before = buffer.observations.copy()
    ours = buffer._get_samples(rows, env=None)
    ours.observations.add_(1.0)
    assert np.array_equal(buffer.observations, before)
