import math
import re

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3 import SAC
from stable_baselines3.common.env_util import make_vec_env

from sb3_fer import CERReplayBuffer, EREReplayBuffer, get_buffer_class
from sb3_fer.buffers import buffer_name
from sb3_fer.buffers.recency import ere_eta, ere_window_size
from sb3_fer.diagnostics import (
    buffer_age_sampler,
    imbalance,
    simulate_draw_counts,
    uniform_age_sampler,
    uniform_expected_counts,
)
from tests.helpers import chi_square_pvalue, fill_with_counter


def oracle_window(n_transitions, k, n_updates, eta, c_min):
    """The paper's c_k, written out independently of the package."""
    return min(max(math.floor(n_transitions * eta ** (k * 1000 / n_updates)), c_min), n_transitions)


def ages_of(samples, newest_t):
    return newest_t - samples.observations[:, 0].numpy().astype(np.int64)


def uniform_pmf(n):
    return np.full(n, 1.0 / n)


def test_window_formula_and_eta_values():
    assert ere_window_size(100_000, 1, 1000, 0.994, 5000) == 99_400
    assert ere_window_size(100_000, 1000, 1000, 0.994, 5000) == 5000  # 0.994**1000 * 1e5 ~ 243
    assert ere_window_size(3000, 1000, 1000, 0.994, 5000) == 3000  # never beyond N
    assert ere_window_size(0, 1, 1000, 0.994, 5000) == 0
    assert ere_window_size(10_000, 10, 10, 0.999, 1) == math.floor(10_000 * 0.999**1000)
    assert ere_eta(0, 0.994, 1000) == 0.994
    assert ere_eta(250, 0.994, 1000) == pytest.approx(0.9955)
    assert ere_eta(5000, 0.994, 1000) == 1.0
    assert ere_eta(5000, 0.994, None) == ere_eta(5000, 0.994, 0) == 0.994


def test_ere_window_follows_the_formula_over_a_run(counter_spaces):
    np.random.seed(0)
    n_envs, n_updates, eta0, c_min, anneal = 2, 7, 0.99, 30, 3000
    buffer = EREReplayBuffer(
        800,
        *counter_spaces,
        device="cpu",
        n_envs=n_envs,
        eta0=eta0,
        c_min=c_min,
        updates_per_cycle=n_updates,
        anneal_timesteps=anneal,
    )
    t = 0
    seen_k, seen_eta = set(), []
    for call in range(40):
        # 0, 40 or 80 rows between updates: eta moves, and the buffer (800 // n_envs = 400 rows) wraps.
        fill_with_counter(buffer, 40 * (call % 3), start=t)
        t += 40 * (call % 3)
        if t == 0:
            fill_with_counter(buffer, 1)
            t = 1
        k = call % n_updates + 1
        eta = eta0 + (1 - eta0) * min(t * n_envs / anneal, 1.0)
        n_transitions = min(t, 400) * n_envs
        expected = oracle_window(n_transitions, k, n_updates, eta, c_min)
        assert buffer.update_index == k
        assert buffer.eta == pytest.approx(eta, abs=1e-12)
        assert buffer.current_window == expected
        window_rows = math.ceil(expected / n_envs)
        assert buffer.current_window_rows == window_rows
        ages = ages_of(buffer.sample(8000), newest_t=t - 1)
        assert buffer.last_window == expected
        assert ages.min() == 0 and ages.max() == window_rows - 1  # the whole window, nothing beyond
        seen_k.add(k)
        seen_eta.append(eta)
    assert buffer.full and buffer.n_sampled == 40 and buffer.n_added == t * n_envs
    assert seen_k == set(range(1, n_updates + 1))
    assert seen_eta[0] < 0.995 and seen_eta[-1] == 1.0  # annealed all the way to 1 and held there


def test_ere_without_annealing_keeps_eta0(counter_spaces):
    buffer = EREReplayBuffer(100, *counter_spaces, device="cpu", eta0=0.9, anneal_timesteps=None)
    fill_with_counter(buffer, 500)
    assert buffer.eta == 0.9 and buffer.n_added == 500


@pytest.mark.parametrize("n_envs", [1, 3])
def test_ere_window_is_newest_rows_after_wrap_and_uniform(counter_spaces, n_envs):
    np.random.seed(1)
    # K = 1 and eta0 = 0.5: every update uses N * 0.5**1000, i.e. c_min, so the window is fixed.
    buffer = EREReplayBuffer(
        600,
        *counter_spaces,
        device="cpu",
        n_envs=n_envs,
        c_min=150,
        eta0=0.5,
        updates_per_cycle=1,
        anneal_timesteps=None,
    )
    fill_with_counter(buffer, 1234)  # SB3 keeps 600 // n_envs rows: wrapped, the newest row is not the last slot
    assert buffer.full and buffer.pos != 0
    window_rows = math.ceil(150 / n_envs)
    assert buffer.current_window == 150 and buffer.current_window_rows == window_rows
    samples = buffer.sample(60_000)
    ages = ages_of(samples, newest_t=1233)
    assert ages.min() >= 0 and ages.max() < window_rows
    assert chi_square_pvalue(ages, uniform_pmf(window_rows)) > 1e-3
    assert th.equal(samples.next_observations[:, 0], samples.observations[:, 0] + 1)
    if n_envs > 1:
        env_ids = samples.observations[:, 1].numpy().astype(int)
        assert chi_square_pvalue(env_ids, uniform_pmf(n_envs)) > 1e-3


@pytest.mark.parametrize("n_envs", [1, 3])
@pytest.mark.parametrize("n_added", [90, 777])  # before and after the circular buffer wraps
def test_cer_batch_has_newest_and_is_otherwise_uniform(counter_spaces, n_envs, n_added):
    np.random.seed(2)
    buffer = CERReplayBuffer(300 * n_envs, *counter_spaces, device="cpu", n_envs=n_envs)  # 300 rows
    fill_with_counter(buffer, n_added)
    n_rows = min(n_added, 300)
    newest_envs = []
    rest = []
    for _ in range(300):
        samples = buffer.sample(64)
        ages = ages_of(samples, newest_t=n_added - 1)
        assert ages[0] == 0
        newest_envs.append(int(samples.observations[0, 1]))
        rest.append(ages[1:])
    rest = np.concatenate(rest)
    assert rest.min() >= 0 and rest.max() < n_rows
    assert chi_square_pvalue(rest, uniform_pmf(n_rows)) > 1e-3
    assert chi_square_pvalue(np.array(newest_envs), uniform_pmf(n_envs)) > 1e-3
    assert len(buffer.sample(1).observations) == 1 and int(ages_of(buffer.sample(1), n_added - 1)[0]) == 0


@pytest.mark.parametrize("buffer_class", [EREReplayBuffer, CERReplayBuffer])
def test_optimize_memory_usage_never_returns_the_invalid_row(counter_spaces, buffer_class):
    np.random.seed(3)
    kwargs = {"c_min": 10**6} if buffer_class is EREReplayBuffer else {}  # ERE window = the whole buffer
    buffer = buffer_class(
        50, *counter_spaces, device="cpu", optimize_memory_usage=True, handle_timeout_termination=False, **kwargs
    )
    fill_with_counter(buffer, 137)
    samples = buffer.sample(50_000)
    ages = ages_of(samples, newest_t=136)
    # obs/next_obs share one array: the row at `pos` would pair the newest next_obs with stale data.
    assert th.equal(samples.next_observations[:, 0], samples.observations[:, 0] + 1)
    assert ages.min() == 0 and ages.max() == 48  # N = buffer_size - 1 valid rows, all reachable
    if buffer_class is EREReplayBuffer:
        assert buffer.current_window == 49
    assert chi_square_pvalue(ages[1:], uniform_pmf(49)) > 1e-3


@pytest.mark.parametrize("buffer_class", [EREReplayBuffer, CERReplayBuffer])
def test_empty_buffer_error(counter_spaces, buffer_class):
    buffer = buffer_class(10, *counter_spaces)
    with pytest.raises(ValueError, match="buffer is empty"):
        buffer.sample(4)
    if buffer_class is EREReplayBuffer:
        assert buffer.n_sampled == 0 and buffer.current_window == 0


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("eta0", 0.0),
        ("eta0", 1.5),
        ("eta0", float("nan")),
        ("eta0", "0.99"),
        ("c_min", 0),
        ("c_min", 2.5),
        ("c_min", True),
        ("updates_per_cycle", 0),
        ("updates_per_cycle", float("inf")),
        ("anneal_timesteps", -1),
        ("anneal_timesteps", "1e6"),
    ],
)
def test_bad_ere_arguments(counter_spaces, name, value):
    # Wrong types (strings, bools) are TypeErrors, bad numbers ValueErrors; both name the value.
    error = TypeError if isinstance(value, (str, bool)) else ValueError
    with pytest.raises(error, match=rf"{name}.*{re.escape(repr(value))}"):
        EREReplayBuffer(10, *counter_spaces, **{name: value})


def test_integral_float_arguments_are_accepted(counter_spaces):
    buffer = EREReplayBuffer(10, *counter_spaces, c_min=5e3, anneal_timesteps=1e6, updates_per_cycle=1000.0)
    assert (buffer.c_min, buffer.anneal_timesteps, buffer.updates_per_cycle) == (5000, 1_000_000, 1000)


def test_cer_bad_batch_size_and_dict_spaces(counter_spaces):
    buffer = CERReplayBuffer(10, *counter_spaces)
    fill_with_counter(buffer, 3)
    with pytest.raises(ValueError, match="batch_size.*0"):
        buffer.sample(0)
    dict_space = spaces.Dict({"x": counter_spaces[0]})
    for buffer_class in (EREReplayBuffer, CERReplayBuffer):
        with pytest.raises(ValueError, match="Dict"):
            buffer_class(10, dict_space, counter_spaces[1])


def make_sac(buffer_class, kwargs, **overrides):
    env = make_vec_env("Pendulum-v1", n_envs=2, seed=0)
    settings = dict(
        replay_buffer_class=buffer_class,
        replay_buffer_kwargs=kwargs,
        buffer_size=1000,
        learning_starts=100,
        batch_size=64,
        policy_kwargs={"net_arch": [32, 32]},
        seed=0,
    )
    settings.update(overrides)
    return SAC("MlpPolicy", env, **settings), env


@pytest.mark.parametrize(
    ("buffer_class", "kwargs"),
    [(EREReplayBuffer, {"c_min": 50, "updates_per_cycle": 20, "anneal_timesteps": 400}), (CERReplayBuffer, {})],
)
def test_stock_sac_trains(buffer_class, kwargs):
    model, _ = make_sac(buffer_class, kwargs)
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(600)  # 300 rows into 1000: the buffer does not wrap, see the save/load test for that
    buffer = model.replay_buffer
    assert isinstance(buffer, buffer_class) and buffer.pos == 300
    if buffer_class is EREReplayBuffer:
        assert buffer.n_added == model.num_timesteps == 600
        assert buffer.n_sampled == model._n_updates > 0  # one sample() per gradient step
        assert buffer.eta == 1.0
    assert any(not th.equal(a, b) for a, b in zip(before, model.policy.parameters()))


@pytest.mark.parametrize(("buffer_class", "kwargs"), [(EREReplayBuffer, {"c_min": 40}), (CERReplayBuffer, {})])
def test_save_load_buffer_roundtrip(tmp_path, buffer_class, kwargs):
    model, env = make_sac(buffer_class, kwargs, buffer_size=150, learning_starts=50, policy_kwargs={"net_arch": [16]})
    model.learn(400)  # 200 rows into 150: wrapped
    model.save_replay_buffer(tmp_path / "buffer.pkl")
    model.save(tmp_path / "model.zip")
    loaded = SAC.load(tmp_path / "model.zip", env=env)
    assert loaded.replay_buffer_class is buffer_class and loaded.replay_buffer_kwargs == kwargs
    loaded.load_replay_buffer(tmp_path / "buffer.pkl")
    original, restored = model.replay_buffer, loaded.replay_buffer
    assert isinstance(restored, buffer_class) and original.full
    assert (restored.pos, restored.full) == (original.pos, original.full)
    np.testing.assert_array_equal(restored.observations, original.observations)
    if buffer_class is EREReplayBuffer:
        state = ("n_added", "n_sampled", "eta", "current_window", "c_min")
        assert [getattr(restored, a) for a in state] == [getattr(original, a) for a in state]
    np.random.seed(9)
    first = original.sample(16)
    np.random.seed(9)
    second = restored.sample(16)
    assert th.equal(first.observations, second.observations)
    loaded.learn(100, reset_num_timesteps=False)


def test_registry():
    assert get_buffer_class("ere") is EREReplayBuffer and get_buffer_class("CER") is CERReplayBuffer
    assert buffer_name(EREReplayBuffer) == "ere" and buffer_name(CERReplayBuffer) == "cer"
    with pytest.raises(ValueError, match="no variant for Dict"):
        get_buffer_class("ere", dict_observations=True)


def test_age_samplers_match_the_buffers():
    n_rows, batch = 4000, 32
    uniform = simulate_draw_counts(uniform_age_sampler, n_rows, batch, seed=0)
    cer = simulate_draw_counts(buffer_age_sampler("cer", n_rows), n_rows, batch, seed=0)
    ere = simulate_draw_counts(buffer_age_sampler("ere", n_rows, c_min=200), n_rows, batch, seed=0)
    for counts in (cer, ere):
        assert counts.sum() == n_rows * batch
    # CER draws every row once as the newest, on top of eq. 13 with b - 1 uniform draws per insertion.
    expected = uniform_expected_counts(n_rows, batch - 1) + 1
    binned = cer.reshape(-1, 200).mean(axis=1)
    binned_expected = expected.reshape(-1, 200).mean(axis=1)
    assert np.abs((binned - binned_expected) / np.sqrt(binned_expected / 200)).max() < 4.5
    rng = np.random.default_rng(0)
    cer_sampler = buffer_age_sampler("cer", 50)
    assert all(cer_sampler(n_filled, 8, rng)[0] == 0 for n_filled in range(1, 51))
    assert imbalance(ere)["oldest/newest"] < imbalance(uniform)["oldest/newest"] / 2
    # The simulated ERE window is ere_window_size's: no age reaches beyond c_k.
    sampler = buffer_age_sampler("ere", n_rows, c_min=200)
    for n_filled in range(1, 4000):  # one batch per insertion, as simulate_draw_counts draws
        checked = n_filled in (1, 999, 1000, 1001, 3999)
        ages = sampler(n_filled, 50_000 if checked else 1, rng)
        if checked:
            k = (n_filled - 1) % 1000 + 1
            window = oracle_window(n_filled, k, 1000, 0.994 + 0.006 * n_filled / n_rows, 200)
            assert ages.min() == 0 and ages.max() == window - 1
