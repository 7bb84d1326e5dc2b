import numpy as np
import pytest
import stable_baselines3 as sb3
import torch as th
import torch.nn.functional as F
from stable_baselines3.common.env_util import make_vec_env

import sb3_fer
from sb3_fer import PERReplayBuffer
from sb3_fer.algorithms.prioritized import weighted_critic_loss


def small(**overrides):
    settings = {"buffer_size": 1000, "learning_starts": 64, "batch_size": 32, "seed": 5}
    return {**settings, "policy_kwargs": {"net_arch": [32, 32]}, **overrides}


def test_weighted_loss_reduces_to_sb3_loss_with_unit_weights():
    gen = th.Generator().manual_seed(0)
    q1, q2, target = (th.randn(16, 1, generator=gen) for _ in range(3))
    loss, td_errors = weighted_critic_loss((q1, q2), target, th.ones(16, 1))
    th.testing.assert_close(loss, F.mse_loss(q1, target) + F.mse_loss(q2, target))
    th.testing.assert_close(td_errors, ((q1 - target).abs() + (q2 - target).abs()).squeeze(1) / 2)
    weights = th.rand(16, 1, generator=gen)
    weighted, _ = weighted_critic_loss((q1,), target, weights)
    th.testing.assert_close(weighted, (weights * (q1 - target) ** 2).mean())


@pytest.mark.parametrize("algo", [sb3_fer.SAC, sb3_fer.TD3, sb3_fer.DDPG])
def test_per_aware_algorithms_update_priorities_and_anneal_beta(algo):
    env = make_vec_env("Pendulum-v1", n_envs=2, seed=0)
    model = algo("MlpPolicy", env, replay_buffer_class=PERReplayBuffer, **small())
    model.learn(400)
    buffer = model.replay_buffer
    leaves = np.arange(buffer.pos * buffer.n_envs)
    priorities = buffer.tree.get(leaves)
    # New transitions enter at the max priority; after training many differ from it and from each other.
    assert np.unique(np.round(priorities, 8)).size > 50
    assert buffer.max_priority != 1.0
    # beta annealed linearly from beta0 (0.4) to ~1 over the run.
    assert buffer.beta == pytest.approx(1.0, abs=0.01)
    assert model.logger.name_to_value["per/beta"] == pytest.approx(buffer.beta)


def test_stock_sac_with_per_still_trains_but_warns_once():
    env = make_vec_env("Pendulum-v1", n_envs=1, seed=0)
    model = sb3.SAC("MlpPolicy", env, replay_buffer_class=PERReplayBuffer, **small())
    with pytest.warns(UserWarning, match="sb3_fer.SAC") as record:
        model.learn(300)
    assert sum("update_priorities" in str(w.message) for w in record) == 1


def test_td3_with_stock_buffer_is_stock_td3():
    env = make_vec_env("Pendulum-v1", n_envs=1, seed=0)
    ours = sb3_fer.TD3("MlpPolicy", env, **small())
    ours.learn(200)
    stock = sb3.TD3("MlpPolicy", make_vec_env("Pendulum-v1", n_envs=1, seed=0), **small())
    stock.learn(200)
    for p, q in zip(ours.policy.parameters(), stock.policy.parameters()):
        assert th.equal(p, q)
