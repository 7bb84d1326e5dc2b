"""With buffers that offer nothing extra, sb3_fer's update loops do exactly what SB3's do, bit for bit."""

import pytest
import stable_baselines3 as sb3
import torch as th
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.env_util import make_vec_env

import sb3_fer

PAIRS = [(sb3_fer.SAC, sb3.SAC), (sb3_fer.TD3, sb3.TD3), (sb3_fer.DDPG, sb3.DDPG)]


def trained(algo, **kwargs):
    env = make_vec_env("Pendulum-v1", n_envs=2, seed=0)
    settings = {"buffer_size": 1000, "learning_starts": 64, "batch_size": 32, "seed": 11, "gradient_steps": 2}
    model = algo("MlpPolicy", env, policy_kwargs={"net_arch": [32]}, **settings, **kwargs)
    model.learn(300)
    return model


@pytest.mark.parametrize(("ours", "stock"), PAIRS, ids=lambda cls: cls.__module__.split(".")[0])
@pytest.mark.parametrize("buffer", ["uniform", "cer", "fer"])  # fer: the window alone, sb3_fer.SAC's default
def test_loop_is_stock_loop(ours, stock, buffer):
    classes = {"uniform": ReplayBuffer, "cer": sb3_fer.CERReplayBuffer, "fer": sb3_fer.FERReplayBuffer}
    kwargs = {"replay_buffer_class": classes[buffer]}
    if stock is sb3.SAC:
        kwargs["target_update_interval"] = 2  # the loop's less common branch too
    a, b = trained(ours, **kwargs), trained(stock, **kwargs)
    for (name, p), q in zip(a.policy.state_dict().items(), b.policy.state_dict().values()):
        assert th.equal(p, q), name
    assert a._n_updates == b._n_updates > 0
    for key in ("train/actor_loss", "train/critic_loss"):
        assert a.logger.name_to_value[key] == b.logger.name_to_value[key]


def test_sac_fixed_entropy_coefficient_is_stock():
    a, b = trained(sb3_fer.SAC, ent_coef=0.1), trained(sb3.SAC, ent_coef=0.1)
    for p, q in zip(a.policy.parameters(), b.policy.parameters()):
        assert th.equal(p, q)
