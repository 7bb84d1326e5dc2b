import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3 import DDPG, SAC, TD3
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.envs import BitFlippingEnv
from stable_baselines3.common.vec_env import VecNormalize

from sb3_fer import FERDictReplayBuffer, FERReplayBuffer, get_buffer_class
from sb3_fer.buffers import buffer_name
from tests.helpers import chi_square_pvalue, fill_with_counter, half_normal_pmf


def sampled_ages(buffer, newest_t, batch_size=100_000):
    samples = buffer.sample(batch_size)
    return newest_t - samples.observations[:, 0].numpy().astype(np.int64), samples


@pytest.mark.parametrize("beta1", [1 / 3, 0.1, 1.0, 1e6])
@pytest.mark.parametrize("n_added", [700, 2600])  # before and after the circular buffer wraps
def test_sampled_ages_match_truncated_half_normal(counter_spaces, beta1, n_added):
    np.random.seed(0)
    buffer = FERReplayBuffer(1000, *counter_spaces, device="cpu", beta1=beta1)
    fill_with_counter(buffer, n_added)
    n_rows = min(n_added, 1000)
    assert buffer.sigma == pytest.approx(beta1 * n_rows)
    ages, _ = sampled_ages(buffer, newest_t=n_added - 1)
    assert ages.min() >= 0 and ages.max() < n_rows
    assert chi_square_pvalue(ages, half_normal_pmf(n_rows, beta1 * n_rows)) > 1e-3


def test_next_observations_match_after_wrap(counter_spaces):
    np.random.seed(1)
    buffer = FERReplayBuffer(64, *counter_spaces, device="cpu", beta1=2.0)
    fill_with_counter(buffer, 200)
    samples = buffer.sample(5000)
    assert th.equal(samples.next_observations[:, 0], samples.observations[:, 0] + 1)


def test_optimize_memory_usage_never_returns_the_invalid_row(counter_spaces):
    np.random.seed(2)
    buffer = FERReplayBuffer(
        50, *counter_spaces, device="cpu", beta1=5.0, optimize_memory_usage=True, handle_timeout_termination=False
    )
    fill_with_counter(buffer, 137)
    ages, samples = sampled_ages(buffer, newest_t=136, batch_size=50_000)
    # obs/next_obs share one array: the row at `pos` would pair the newest next_obs with stale data.
    assert th.equal(samples.next_observations[:, 0], samples.observations[:, 0] + 1)
    assert ages.max() == 48  # N = buffer_size - 1 valid rows, all of them reachable
    assert chi_square_pvalue(ages, half_normal_pmf(49, 5.0 * 49)) > 1e-3


def test_env_column_is_uniform(counter_spaces):
    np.random.seed(3)
    buffer = FERReplayBuffer(300, *counter_spaces, device="cpu", n_envs=3)
    fill_with_counter(buffer, 80)
    env_ids = buffer.sample(30_000).observations[:, 1].numpy().astype(int)
    assert chi_square_pvalue(env_ids, np.full(3, 1 / 3)) > 1e-3


def test_huge_sigma_is_bounded_work(counter_spaces):
    buffer = FERReplayBuffer(100, *counter_spaces, device="cpu", beta1=1e300)
    fill_with_counter(buffer, 10)
    ages, _ = sampled_ages(buffer, newest_t=9, batch_size=20_000)
    assert set(np.unique(ages)) == set(range(10))


def test_empty_buffer_error(counter_spaces):
    with pytest.raises(ValueError, match="buffer is empty"):
        FERReplayBuffer(10, *counter_spaces).sample(4)


@pytest.mark.parametrize("beta1", [0, -1.0, float("nan"), float("inf")])
def test_bad_beta1(counter_spaces, beta1):
    with pytest.raises(ValueError, match="beta1"):
        FERReplayBuffer(10, *counter_spaces, beta1=beta1)


def test_dict_space_errors(counter_spaces):
    dict_space = spaces.Dict({"x": counter_spaces[0]})
    with pytest.raises(ValueError, match="FERDictReplayBuffer"):
        FERReplayBuffer(10, dict_space, counter_spaces[1])
    with pytest.raises(ValueError, match="observation_space"):
        FERDictReplayBuffer(10, *counter_spaces)


def test_vecnormalize_is_applied_at_sample_time(counter_spaces):
    venv = VecNormalize(make_vec_env("Pendulum-v1", n_envs=1, seed=0))
    venv.reset()
    for _ in range(20):
        venv.step(np.array([[0.5]]))
    np.random.seed(4)
    buffer = FERReplayBuffer(100, venv.observation_space, venv.action_space, device="cpu")
    raw = np.random.randn(30, 1, 3)
    for t in range(30):
        buffer.add(raw[t], raw[t], np.zeros((1, 1)), np.ones(1), np.zeros(1), [{}])
    np.random.seed(5)
    normalized = buffer.sample(8, env=venv)
    np.random.seed(5)
    plain = buffer.sample(8)
    expected = venv.normalize_obs(plain.observations.numpy())
    np.testing.assert_allclose(normalized.observations.numpy(), expected, rtol=1e-5)
    np.testing.assert_allclose(normalized.rewards.numpy(), venv.normalize_reward(plain.rewards.numpy()), rtol=1e-5)


@pytest.mark.parametrize("algo", [SAC, TD3, DDPG])
def test_stock_algorithms_train_with_fer(algo):
    env = make_vec_env("Pendulum-v1", n_envs=2, seed=0)
    model = algo(
        "MlpPolicy",
        env,
        replay_buffer_class=FERReplayBuffer,
        replay_buffer_kwargs={"beta1": 0.25},
        buffer_size=1000,
        learning_starts=100,
        batch_size=64,
        policy_kwargs={"net_arch": [32, 32]},
        seed=0,
    )
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(400)
    assert isinstance(model.replay_buffer, FERReplayBuffer)
    assert model.replay_buffer.pos == 200  # 400 steps over 2 envs
    assert model.replay_buffer.sigma == pytest.approx(0.25 * 200)
    changed = [not th.equal(a, b) for a, b in zip(before, model.policy.parameters())]
    assert any(changed)


def test_optimize_memory_usage_with_sac():
    env = make_vec_env("Pendulum-v1", n_envs=2, seed=0)
    model = SAC(
        "MlpPolicy",
        env,
        replay_buffer_class=FERReplayBuffer,
        buffer_size=300,
        optimize_memory_usage=True,
        replay_buffer_kwargs={"handle_timeout_termination": False},
        learning_starts=50,
        policy_kwargs={"net_arch": [16]},
        seed=0,
    )
    model.learn(400)  # 200 rows into 150: wrapped
    assert model.replay_buffer.full


def test_save_load_buffer_and_model_roundtrip(tmp_path):
    env = make_vec_env("Pendulum-v1", n_envs=2, seed=0)
    model = SAC(
        "MlpPolicy",
        env,
        replay_buffer_class=FERReplayBuffer,
        replay_buffer_kwargs={"beta1": 0.2},
        buffer_size=500,
        learning_starts=50,
        policy_kwargs={"net_arch": [16]},
        seed=0,
    )
    model.learn(200)
    model.save_replay_buffer(tmp_path / "buffer.pkl")
    model.save(tmp_path / "model.zip")
    loaded = SAC.load(tmp_path / "model.zip", env=env)
    assert loaded.replay_buffer_class is FERReplayBuffer
    assert loaded.replay_buffer_kwargs == {"beta1": 0.2}
    loaded.load_replay_buffer(tmp_path / "buffer.pkl")
    original, restored = model.replay_buffer, loaded.replay_buffer
    assert isinstance(restored, FERReplayBuffer)
    assert (restored.pos, restored.full, restored.beta1) == (original.pos, original.full, 0.2)
    np.testing.assert_array_equal(restored.observations, original.observations)
    np.random.seed(9)
    first = original.sample(16)
    np.random.seed(9)
    second = restored.sample(16)
    assert th.equal(first.observations, second.observations)
    loaded.learn(100, reset_num_timesteps=False)


def test_dict_variant_trains_and_samples_from_window():
    env = BitFlippingEnv(n_bits=4, continuous=True, max_steps=4)
    model = SAC(
        "MultiInputPolicy",
        env,
        replay_buffer_class=FERDictReplayBuffer,
        replay_buffer_kwargs={"beta1": 0.1},
        buffer_size=2000,
        learning_starts=50,
        batch_size=32,
        policy_kwargs={"net_arch": [16]},
        seed=0,
    )
    model.learn(300)
    buffer = model.replay_buffer
    assert isinstance(buffer, FERDictReplayBuffer) and buffer.sigma == pytest.approx(30.0)
    # Tag rows with their age through a spare key, then check the window's shape.
    buffer.observations["desired_goal"][: buffer.pos, 0, 0] = np.arange(buffer.pos)[::-1]
    np.random.seed(0)
    ages = buffer.sample(50_000).observations["desired_goal"][:, 0].numpy().astype(np.int64)
    assert chi_square_pvalue(ages, half_normal_pmf(buffer.pos, 30.0)) > 1e-3


def test_registry():
    assert get_buffer_class("fer") is FERReplayBuffer
    assert get_buffer_class("FER", dict_observations=True) is FERDictReplayBuffer
    assert get_buffer_class("uniform") is ReplayBuffer
    assert buffer_name(FERDictReplayBuffer) == "fer"
    with pytest.raises(ValueError, match="'nope'"):
        get_buffer_class("nope")


@pytest.mark.parametrize("share", [0.25, 0.5, 1.0])
def test_a_uniform_share_mixes_uniform_ages_into_the_window(counter_spaces, share):
    np.random.seed(1)
    buffer = FERReplayBuffer(1000, *counter_spaces, device="cpu", beta1=0.1, uniform_share=share)
    fill_with_counter(buffer, 2600)  # wrapped: ages count back from the newest row across the seam
    batch = 256
    n_uniform = int(np.floor(share * batch + 0.5))
    draws = [sampled_ages(buffer, newest_t=2599, batch_size=batch)[0] for _ in range(400)]
    # The window's part and the uniform part lie in fixed positions of each batch.
    window = np.concatenate([ages[: batch - n_uniform] for ages in draws])
    uniform = np.concatenate([ages[batch - n_uniform :] for ages in draws])
    assert chi_square_pvalue(uniform, np.full(1000, 1e-3)) > 1e-3
    if window.size:
        assert chi_square_pvalue(window, half_normal_pmf(1000, 0.1 * 1000)) > 1e-3
    # And the batch as a whole follows the mixture (1 - s') window + s' uniform, s' = n_uniform / batch.
    mixed = (1 - n_uniform / batch) * half_normal_pmf(1000, 100.0) + n_uniform / batch / 1000
    assert chi_square_pvalue(np.concatenate(draws), mixed) > 1e-3


def test_no_uniform_share_draws_as_the_window_alone_did(counter_spaces):
    rows = []
    for share in ({}, {"uniform_share": 0.0}, {"uniform_share": 0.001}):  # 0.001 * 64 rounds to 0 rows
        np.random.seed(3)
        buffer = FERReplayBuffer(100, *counter_spaces, device="cpu", **share)
        fill_with_counter(buffer, 150)
        rows.append(buffer.sample(64).observations.numpy())
    np.testing.assert_array_equal(rows[0], rows[1])
    np.testing.assert_array_equal(rows[0], rows[2])


@pytest.mark.parametrize("share", [-0.1, 1.5, float("nan")])
def test_a_uniform_share_outside_0_1_is_refused(counter_spaces, share):
    with pytest.raises(ValueError, match=r"uniform_share must be a finite number"):
        FERReplayBuffer(100, *counter_spaces, device="cpu", uniform_share=share)
    with pytest.raises(ValueError, match=r"uniform_share"):
        FERDictReplayBuffer(
            100, spaces.Dict({"x": counter_spaces[0]}), counter_spaces[1], device="cpu", uniform_share=share
        )
