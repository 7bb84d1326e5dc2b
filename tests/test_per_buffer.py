import warnings
from pathlib import Path

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3 import SAC
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecNormalize

import sb3_fer
from sb3_fer import PERReplayBuffer, get_buffer_class
from sb3_fer.buffers import PrioritizedReplayBufferSamples
from tests.helpers import chi_square_pvalue, fill_with_counter

ALPHA, EPS = 0.6, 1e-6


def make_buffer(counter_spaces, buffer_size, n_envs=1, **kwargs):
    buffer = PERReplayBuffer(buffer_size * n_envs, *counter_spaces, device="cpu", n_envs=n_envs, **kwargs)
    buffer.priorities_fed_back = True  # these tests sample without an algorithm on purpose
    return buffer


def priority(td):
    return (np.abs(td) + EPS) ** ALPHA


def leaves_of(buffer, indices):
    return np.asarray(indices) % (buffer.buffer_size * buffer.n_envs)


def ids_of_every_valid_leaf(buffer):
    """Ids of all sampleable transitions, through the public API: a batch large enough to hit each."""
    batch_size = int(16 * buffer.tree.total / buffer.tree.min) + 1
    ids = np.unique(buffer.sample(batch_size).ids)
    order = np.argsort(leaves_of(buffer, ids))
    return ids[order]


def set_random_priorities(buffer, seed):
    """Give every valid transition a random TD error; returns (leaves, expected priorities)."""
    ids = ids_of_every_valid_leaf(buffer)
    td = np.random.default_rng(seed).standard_normal(len(ids)) * 3.0
    buffer.update_priorities(ids, td)
    return leaves_of(buffer, ids), priority(td)


def check_rows_match_leaves(buffer, samples, newest_t):
    """Observations are [t, env]: the gathered transition is the one stored at the returned leaf."""
    leaves = leaves_of(buffer, samples.ids)
    obs = samples.observations.numpy()
    np.testing.assert_array_equal(obs[:, 1], leaves % buffer.n_envs)
    np.testing.assert_array_equal(obs[:, 0] % buffer.buffer_size, leaves // buffer.n_envs)
    assert (obs[:, 0] <= newest_t).all() and (obs[:, 0] > newest_t - buffer.buffer_size).all()
    np.testing.assert_array_equal(samples.next_observations[:, 0].numpy(), obs[:, 0] + 1)


@pytest.mark.parametrize("buffer_size", [64, 100])  # a power of two and not
@pytest.mark.parametrize("n_envs", [1, 2])
@pytest.mark.parametrize("n_added", [37, 100, 263])  # partly filled, full (at least), wrapped
def test_sampling_frequencies_follow_priorities(counter_spaces, buffer_size, n_envs, n_added):
    np.random.seed(0)
    buffer = make_buffer(counter_spaces, buffer_size, n_envs)
    fill_with_counter(buffer, n_added)
    n_valid = min(n_added, buffer_size) * n_envs
    leaves, expected = set_random_priorities(buffer, seed=n_added)
    assert len(leaves) == n_valid
    pmf = np.zeros(buffer_size * n_envs)
    pmf[leaves] = expected / expected.sum()
    draws = []
    for _ in range(400):
        samples = buffer.sample(256)
        draws.append(leaves_of(buffer, samples.ids))
    check_rows_match_leaves(buffer, samples, newest_t=n_added - 1)
    draws = np.concatenate(draws)
    assert set(np.unique(draws)) <= set(leaves.tolist())
    assert chi_square_pvalue(draws, pmf) > 1e-3


def test_is_weights_match_the_definition(counter_spaces):
    np.random.seed(1)
    buffer = make_buffer(counter_spaces, 50, n_envs=2)
    fill_with_counter(buffer, 80)
    leaves, expected = set_random_priorities(buffer, seed=2)
    buffer.beta = 0.7
    p = dict(zip(leaves.tolist(), expected))
    n_valid, total = len(p), sum(p.values())
    max_weight = max((n_valid * value / total) ** -0.7 for value in p.values())
    samples = buffer.sample(512)
    expected_weights = [(n_valid * p[leaf] / total) ** -0.7 / max_weight for leaf in leaves_of(buffer, samples.ids)]
    assert samples.weights.shape == (512, 1) and samples.weights.dtype == th.float32
    np.testing.assert_allclose(samples.weights[:, 0].numpy(), expected_weights, rtol=1e-6)
    assert samples.weights.max() <= 1.0
    buffer.beta = 0.0
    assert th.equal(buffer.sample(64).weights, th.ones(64, 1))


def test_new_transitions_get_the_max_priority(counter_spaces):
    np.random.seed(2)
    buffer = make_buffer(counter_spaces, 20, n_envs=2)
    fill_with_counter(buffer, 5)
    assert buffer.max_priority == 1.0
    assert buffer.tree.get(np.arange(10)).tolist() == [1.0] * 10
    ids = ids_of_every_valid_leaf(buffer)
    td = np.array([0.5, -40.0, 2.0, 0.0, 1.0, 3.0, -0.1, 0.2, 7.0, 1e-3])
    buffer.update_priorities(ids, td)
    assert buffer.max_priority == pytest.approx(priority(40.0))
    fill_with_counter(buffer, 1, start=5)
    np.testing.assert_array_equal(buffer.tree.get(np.array([10, 11])), [buffer.max_priority] * 2)
    buffer.update_priorities(ids[:1], np.array([1.0]))  # lower priorities leave the max alone
    assert buffer.max_priority == pytest.approx(priority(40.0))


def test_repeated_ids_in_one_update_last_wins(counter_spaces):
    buffer = make_buffer(counter_spaces, 10)
    fill_with_counter(buffer, 10)
    ids = ids_of_every_valid_leaf(buffer)
    buffer.update_priorities(ids[[3, 3, 4, 3, 4]], np.array([1.0, 5.0, 2.0, 0.5, -9.0]))
    np.testing.assert_allclose(buffer.tree.get(np.array([3, 4])), priority(np.array([0.5, 9.0])))
    assert buffer.tree.total == pytest.approx(8 * 1.0 + priority(0.5) + priority(9.0))


def test_torch_and_column_td_errors_are_accepted(counter_spaces):
    buffer = make_buffer(counter_spaces, 10)
    fill_with_counter(buffer, 10)
    samples = buffer.sample(4)
    td = th.tensor([[-1.0], [2.0], [-3.0], [4.0]], requires_grad=True) * 1.0
    buffer.update_priorities(th.as_tensor(samples.ids), td)
    leaves = leaves_of(buffer, samples.ids)
    last = {leaf: value for leaf, value in zip(leaves, [1.0, 2.0, 3.0, 4.0])}
    np.testing.assert_allclose(buffer.tree.get(np.array(list(last))), priority(np.array(list(last.values()))))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_td_errors_are_refused_and_nothing_changes(counter_spaces, bad):
    np.random.seed(3)
    buffer = make_buffer(counter_spaces, 30)
    fill_with_counter(buffer, 30)
    set_random_priorities(buffer, seed=3)
    samples = buffer.sample(8)
    before = (buffer.tree._sum.copy(), buffer.tree._min.copy(), buffer.max_priority)
    td = np.ones(8)
    td[[2, 5]] = bad
    with pytest.raises(ValueError, match="td_errors must be finite; got 2 NaN or inf"):
        buffer.update_priorities(samples.ids, td)
    with pytest.raises(ValueError, match="td_errors"):
        buffer.update_priorities(samples.ids, th.as_tensor(td))
    negative = samples.ids.copy()
    negative[6] = -1
    with pytest.raises(ValueError, match="non-negative integer ids"):
        buffer.update_priorities(negative, np.ones(8))
    np.testing.assert_array_equal(buffer.tree._sum, before[0])
    np.testing.assert_array_equal(buffer.tree._min, before[1])
    assert buffer.max_priority == before[2]
    with pytest.raises(ValueError, match="td_errors has 3 elements"):
        buffer.update_priorities(samples.ids, np.ones(3))


def test_stale_update_does_not_clobber_the_new_transition(counter_spaces):
    np.random.seed(4)
    buffer = make_buffer(counter_spaces, 10, n_envs=2)
    fill_with_counter(buffer, 10)
    old_ids = ids_of_every_valid_leaf(buffer)
    assert (old_ids == np.arange(20)).all()  # ids are the leaves until a slot is reused
    fill_with_counter(buffer, 3, start=10)  # rows 0-2 (leaves 0-5) now hold new transitions
    buffer.update_priorities(old_ids, np.full(20, 100.0))
    np.testing.assert_array_equal(buffer.tree.get(np.arange(6)), np.ones(6))
    np.testing.assert_allclose(buffer.tree.get(np.arange(6, 20)), priority(100.0))
    # The new transitions' own ids still work, and are not the old ones.
    new_ids = ids_of_every_valid_leaf(buffer)[:6]
    assert not np.isin(new_ids, old_ids).any()
    buffer.update_priorities(new_ids, np.full(6, 2.0))
    np.testing.assert_allclose(buffer.tree.get(np.arange(6)), priority(2.0))


def test_optimize_memory_usage_never_returns_the_invalid_row(counter_spaces):
    np.random.seed(5)
    kwargs = {"optimize_memory_usage": True, "handle_timeout_termination": False}
    buffer = make_buffer(counter_spaces, 40, n_envs=2, **kwargs)
    fill_with_counter(buffer, 117)
    invalid = buffer.pos
    assert buffer.full and buffer.tree.get(np.array([2 * invalid, 2 * invalid + 1])).tolist() == [0.0, 0.0]
    ids = ids_of_every_valid_leaf(buffer)
    assert len(ids) == 39 * 2
    buffer.update_priorities(ids, np.random.default_rng(0).standard_normal(len(ids)))
    draws = []
    for _ in range(200):
        samples = buffer.sample(256)
        check_rows_match_leaves(buffer, samples, newest_t=116)  # next_obs = obs + 1: no stale pairing
        draws.append(leaves_of(buffer, samples.ids) // 2)
    assert invalid not in np.concatenate(draws)
    # Writing the invalid row restores it (max priority) and invalidates the next one; an id of the
    # next row handed out before is stale and cannot revive it.
    next_row_ids = ids[leaves_of(buffer, ids) // 2 == invalid + 1]
    fill_with_counter(buffer, 1, start=117)
    assert buffer.tree.get(np.array([2 * invalid])).tolist() == [buffer.max_priority]
    buffer.update_priorities(next_row_ids, np.ones(2))
    assert buffer.tree.get(np.array([2 * invalid + 2, 2 * invalid + 3])).tolist() == [0.0, 0.0]


@pytest.mark.parametrize("uniform", [1.0, 1.0 - 1e-16])
def test_total_mass_hit_exactly_stays_in_the_filled_range(counter_spaces, monkeypatch, uniform):
    buffer = make_buffer(counter_spaces, 100, n_envs=2)  # 200 leaves, padded to 256
    fill_with_counter(buffer, 37)
    set_random_priorities(buffer, seed=6)
    monkeypatch.setattr(np.random, "random", lambda size: np.full(size, uniform))
    samples = buffer.sample(16)
    leaves = leaves_of(buffer, samples.ids)
    assert leaves.max() == 73  # the last filled leaf, (row 36, env 1), is drawn
    assert (samples.observations[:, 0] <= 36).all()


def test_empty_buffer_error(counter_spaces):
    with pytest.raises(ValueError, match="buffer is empty"):
        make_buffer(counter_spaces, 10).sample(4)


@pytest.mark.parametrize(
    "name, value",
    [("alpha", -0.1), ("alpha", np.nan), ("beta0", 1.5), ("beta0", -0.1), ("eps", 0.0), ("eps", -1.0), ("eps", np.inf)],
)
def test_bad_parameters(counter_spaces, name, value):
    with pytest.raises(ValueError, match=rf"{name}.*{value}"):
        PERReplayBuffer(10, *counter_spaces, **{name: value})


def test_beta(counter_spaces):
    buffer = make_buffer(counter_spaces, 10, beta0=0.3)
    assert buffer.beta == 0.3
    buffer.beta = 1.0 + 1e-12  # an annealing schedule overshooting
    assert buffer.beta == 1.0
    with pytest.raises(ValueError, match="beta"):
        buffer.beta = -0.5


def test_dones_ignore_timeouts_and_vecnormalize_is_applied():
    venv = VecNormalize(make_vec_env("Pendulum-v1", n_envs=1, seed=0))
    venv.reset()
    for _ in range(20):
        venv.step(np.array([[0.5]]))
    buffer = PERReplayBuffer(100, venv.observation_space, venv.action_space, device="cpu")
    buffer.priorities_fed_back = True  # sampled without an algorithm on purpose: no PER warning
    raw = np.random.default_rng(7).standard_normal((30, 1, 3))
    for t in range(30):
        info = [{"TimeLimit.truncated": t % 3 == 0}]
        buffer.add(raw[t], raw[t], np.zeros((1, 1)), np.full(1, float(t)), np.ones(1), info)
    np.random.seed(8)
    normalized = buffer.sample(64, env=venv)
    np.random.seed(8)
    plain = buffer.sample(64)
    np.testing.assert_array_equal(normalized.ids, plain.ids)
    np.testing.assert_allclose(
        normalized.observations.numpy(), venv.normalize_obs(plain.observations.numpy()), rtol=1e-5
    )
    np.testing.assert_allclose(normalized.rewards.numpy(), venv.normalize_reward(plain.rewards.numpy()), rtol=1e-5)
    rows = leaves_of(buffer, plain.ids)
    np.testing.assert_array_equal(plain.rewards[:, 0].numpy(), rows)
    np.testing.assert_array_equal(plain.dones[:, 0].numpy(), (rows % 3 != 0).astype(np.float32))


def test_samples_type_and_registry(counter_spaces):
    buffer = make_buffer(counter_spaces, 10)
    fill_with_counter(buffer, 4)
    samples = buffer.sample(5)
    assert isinstance(samples, PrioritizedReplayBufferSamples)
    assert samples._fields[:6] == ("observations", "actions", "next_observations", "dones", "rewards", "discounts")
    assert samples.discounts is None and samples.ids.dtype == np.int64 and samples.ids.shape == (5,)
    assert get_buffer_class("per") is PERReplayBuffer
    with pytest.raises(ValueError, match="Dict"):
        PERReplayBuffer(10, spaces.Dict({"x": counter_spaces[0]}), counter_spaces[1])


def test_reset_empties_and_makes_ids_stale(counter_spaces):
    buffer = make_buffer(counter_spaces, 10)
    fill_with_counter(buffer, 10)
    ids = ids_of_every_valid_leaf(buffer)
    buffer.reset()
    with pytest.raises(ValueError, match="buffer is empty"):
        buffer.sample(2)
    fill_with_counter(buffer, 10)
    buffer.update_priorities(ids, np.full(10, 50.0))
    np.testing.assert_array_equal(buffer.tree.get(np.arange(10)), np.ones(10))


def small_sac(**kwargs):
    env = make_vec_env("Pendulum-v1", n_envs=2, seed=0)
    defaults = {
        "buffer_size": 1000,
        "learning_starts": 100,
        "batch_size": 64,
        "policy_kwargs": {"net_arch": [32, 32]},
        "seed": 0,
    }
    return env, {**defaults, **kwargs}


def test_stock_sac_trains_and_warns_once():
    env, kwargs = small_sac()
    model = SAC("MlpPolicy", env, replay_buffer_class=PERReplayBuffer, **kwargs)
    assert isinstance(model.replay_buffer, PERReplayBuffer) and model.replay_buffer.n_envs == 2
    before = [p.detach().clone() for p in model.policy.parameters()]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model.learn(400)
    ours = [w for w in caught if issubclass(w.category, UserWarning) and "update_priorities" in str(w.message)]
    assert len(ours) == 1
    message = str(ours[0].message)
    assert "not prioritized replay" in message and "sb3_fer.SAC, TD3, DDPG or DQN" in message
    assert "IS weights" in message
    # Attributed to the line that samples the buffer (SB3's SAC.train), not to the buffer itself.
    assert Path(ours[0].filename).parts[-3:] == ("stable_baselines3", "sac", "sac.py")
    assert model.replay_buffer.pos == 200
    assert any(not th.equal(a, b) for a, b in zip(before, model.policy.parameters()))


def test_sb3_fer_sac_updates_priorities_without_warning():
    env, kwargs = small_sac()
    model = sb3_fer.SAC("MlpPolicy", env, replay_buffer_class=PERReplayBuffer, **kwargs)
    with warnings.catch_warnings():
        warnings.filterwarnings("error", message=".*update_priorities", category=UserWarning)
        model.learn(400)
    buffer = model.replay_buffer
    assert buffer.priorities_fed_back and buffer.beta > buffer.beta0
    assert len(np.unique(buffer.tree.get(np.arange(400)))) > 100


def test_save_load_round_trip_of_the_trees(tmp_path):
    env, kwargs = small_sac(learning_starts=50)
    model = sb3_fer.SAC("MlpPolicy", env, replay_buffer_class=PERReplayBuffer, **kwargs)
    model.learn(200)
    original = model.replay_buffer
    model.save_replay_buffer(tmp_path / "buffer.pkl")
    loaded = SAC("MlpPolicy", env, replay_buffer_class=PERReplayBuffer, **kwargs)
    loaded.load_replay_buffer(tmp_path / "buffer.pkl")
    restored = loaded.replay_buffer
    assert isinstance(restored, PERReplayBuffer)
    np.testing.assert_array_equal(restored.tree._sum, original.tree._sum)
    np.testing.assert_array_equal(restored.tree._min, original.tree._min)
    assert (restored.max_priority, restored.beta, restored.pos) == (original.max_priority, original.beta, original.pos)
    np.random.seed(9)
    first = original.sample(32)
    np.random.seed(9)
    second = restored.sample(32)
    np.testing.assert_array_equal(first.ids, second.ids)
    assert th.equal(first.weights, second.weights) and th.equal(first.observations, second.observations)
    restored.update_priorities(second.ids, np.ones(32))  # ids stay valid across save/load
    assert restored.tree.total != original.tree.total


def test_the_0_2_name_indices_still_gives_the_ids_with_a_deprecation_warning(counter_spaces):
    buffer = PERReplayBuffer(16, *counter_spaces, device="cpu")
    fill_with_counter(buffer, 12)
    buffer.priorities_fed_back = True  # a training loop's (the warning of a buffer nothing updates aside)
    samples = buffer.sample(5)
    with pytest.warns(DeprecationWarning, match=r"\.indices is now \.ids") as caught:
        old = samples.indices
    assert caught[0].filename == __file__  # the warning points at the caller's line
    np.testing.assert_array_equal(old, samples.ids)
    assert samples._fields[-1] == "ids" and samples[-1] is samples.ids  # the position of 0.2's field
    buffer.update_priorities(old, np.ones(5))  # what a 0.2 loop hands back is still understood
