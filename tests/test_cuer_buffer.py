"""CUER: priority ((psi - 1) / psi) ** draws by hand, draws proportional to it, the age sampler is the buffer."""

import copy
import warnings

import numpy as np
import pytest
from stable_baselines3 import SAC

import sb3_fer
from sb3_fer import CUERReplayBuffer
from sb3_fer.diagnostics import buffer_age_sampler, imbalance, simulate_draw_counts, uniform_age_sampler
from tests.helpers import chi_square_pvalue, fill_with_counter


def transition_ids(batch, n_envs):
    """Insertion counter * n_envs + env column of each sampled transition (its leaf, before any wrap)."""
    obs = batch.observations.numpy().astype(np.int64)
    return obs[:, 0] * n_envs + obs[:, 1]


@pytest.mark.parametrize("n_envs", [1, 2])
def test_priorities_decay_by_a_factor_per_draw_and_new_transitions_enter_at_one(counter_spaces, n_envs):
    obs_space, act_space = counter_spaces
    buffer = CUERReplayBuffer(8 * n_envs, obs_space, act_space, n_envs=n_envs, psi=4.0)
    fill_with_counter(buffer, 5)
    np.random.seed(0)
    draws = np.zeros(8 * n_envs, dtype=np.int64)
    for batch_size in (3, 6, 6):  # repeats within a batch decay once per occurrence
        batch = buffer.sample(batch_size)
        np.add.at(draws, transition_ids(batch, n_envs), 1)
        assert np.all(batch.weights.numpy() == 1.0)
    assert draws.max() >= 2
    expected = np.where(np.arange(8 * n_envs) < 5 * n_envs, 0.75**draws, 0.0)  # 0.75 = (4 - 1) / 4
    np.testing.assert_allclose(buffer.tree.get(np.arange(8 * n_envs)), expected, rtol=1e-12)
    fill_with_counter(buffer, 1, start=5)
    assert buffer.tree.get(np.arange(5 * n_envs, 6 * n_envs)).tolist() == [1.0] * n_envs


def test_a_batch_is_drawn_with_the_priorities_held_before_it(counter_spaces):
    obs_space, act_space = counter_spaces
    buffer = CUERReplayBuffer(16, obs_space, act_space, psi=3.0)
    fill_with_counter(buffer, 16)
    np.random.seed(1)
    for _ in range(5):
        buffer.sample(8)  # a known history: priorities now differ by row
    priorities = buffer.tree.get(np.arange(16))
    assert len(np.unique(priorities)) > 3
    draws = []
    for seed in range(1500):
        np.random.seed(seed)
        draws.append(transition_ids(copy.deepcopy(buffer).sample(32), 1))
    assert chi_square_pvalue(np.concatenate(draws), priorities / priorities.sum()) > 1e-3


def test_the_figure_sampler_is_the_buffer_draw_for_draw(counter_spaces, monkeypatch):
    obs_space, act_space = counter_spaces
    n_rows, batch_size = 300, 16
    buffer = CUERReplayBuffer(n_rows, obs_space, act_space)
    # The buffer draws its positions with np.random.random, the figure's sampler with a Generator: feed
    # both the same stream.
    monkeypatch.setattr(np.random, "random", np.random.default_rng(7).random)
    counts = np.zeros(n_rows, dtype=np.int64)
    for t in range(n_rows):
        fill_with_counter(buffer, 1, start=t)
        np.add.at(counts, transition_ids(buffer.sample(batch_size), 1), 1)
    simulated = simulate_draw_counts(buffer_age_sampler("cuer", n_rows), n_rows, batch_size, seed=7)
    assert np.array_equal(counts, simulated)


def test_draws_are_flatter_over_the_buffer_than_uniform_replay():
    n_rows = 4000
    uniform = imbalance(simulate_draw_counts(uniform_age_sampler, n_rows, 32, seed=0))
    cuer = imbalance(simulate_draw_counts(buffer_age_sampler("cuer", n_rows), n_rows, 32, seed=0))
    # Uniform replay draws the oldest tenth ~4.7x as often as the middle (eq. 13); CUER halves that.
    assert uniform["oldest/middle"] > 4.0
    assert cuer["oldest/middle"] < 0.6 * uniform["oldest/middle"]
    assert cuer["oldest/newest"] < 0.5 * uniform["oldest/newest"]


@pytest.mark.parametrize("algo_class", [SAC, sb3_fer.SAC])
def test_algorithms_get_the_whole_method_without_feeding_anything_back(algo_class):
    model = algo_class(
        "MlpPolicy", "Pendulum-v1", learning_starts=50, batch_size=16, buffer_size=400, seed=0,
        policy_kwargs={"net_arch": [8]}, replay_buffer_class=CUERReplayBuffer,
    )  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model.learn(150)
    buffer = model.replay_buffer
    priorities = buffer.tree.get(np.arange(150))
    # Every draw multiplied one priority by 15/16: the exponents add up to the number of draws.
    draws = np.log(priorities) / np.log(15 / 16)
    assert draws.sum() == pytest.approx(model._n_updates * 16, rel=1e-9)
    assert np.allclose(draws, np.round(draws), atol=1e-6) and draws.max() > 5


def test_a_priority_that_underflows_stays_drawable(counter_spaces):
    """0.5 ** 1280 is 0 in float64: the buffer floors it at the smallest normal float, never empties the leaf."""
    from sb3_fer.buffers.sum_tree_replay import TINY_PRIORITY

    obs_space, act_space = counter_spaces
    buffer = CUERReplayBuffer(4, obs_space, act_space, psi=2.0)
    fill_with_counter(buffer, 1)
    np.random.seed(0)
    for _ in range(20):  # the only transition, drawn 64 times a batch
        assert buffer.sample(64).observations[:, 0].tolist() == [0.0] * 64
    assert buffer.tree.get(np.array([0]))[0] == TINY_PRIORITY > 0.0
    fill_with_counter(buffer, 1, start=1)  # a new one enters at 1 and takes all but ~1e-308 of the mass
    assert buffer.sample(64).observations[:, 0].tolist() == [1.0] * 64


def test_bad_psi_is_refused_by_name(counter_spaces):
    obs_space, act_space = counter_spaces
    with pytest.raises(ValueError, match="psi"):
        CUERReplayBuffer(8, obs_space, act_space, psi=1.0)
    buffer = CUERReplayBuffer(8, obs_space, act_space)
    fill_with_counter(buffer, 4)
    with pytest.raises(ValueError, match="batch_size=1: pass psi > 1"):
        buffer.sample(1)
    with pytest.raises(ValueError, match="psi"):
        buffer.psi = 0.5  # checked where it is set, not only at construction
    buffer.psi = 2.0
    buffer.sample(1)
    assert sorted(buffer.tree.get(np.arange(4)).tolist()) == [0.5, 1.0, 1.0, 1.0]


def test_psi_reads_the_batch_size_in_use_when_none_was_given(counter_spaces):
    obs_space, act_space = counter_spaces
    buffer = CUERReplayBuffer(8, obs_space, act_space)
    fill_with_counter(buffer, 4)
    assert buffer.psi is None  # nothing drawn yet: no batch size known
    buffer.sample(3)
    assert buffer.psi == 3.0
    buffer.psi = 5.0
    buffer.sample(2)
    assert buffer.psi == 5.0  # a given psi is kept whatever the batch
    buffer.psi = None
    assert buffer.psi == 2.0


def test_psi_after_training_is_the_models_batch_size():
    model = SAC(
        "MlpPolicy", "Pendulum-v1", replay_buffer_class=CUERReplayBuffer, batch_size=16, learning_starts=8, seed=0
    )
    model.learn(12)
    assert model.replay_buffer.psi == 16.0
