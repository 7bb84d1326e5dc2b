"""LAP: priorities max(|delta|, 1)^0.4 by hand, draws proportional to them, no weights, LAP's Huber loss."""

import numpy as np
import pytest
import torch as th

import sb3_fer
from sb3_fer import LAPReplayBuffer
from sb3_fer.algorithms.prioritized import lap_critic_loss
from tests.helpers import chi_square_pvalue, fill_with_counter


@pytest.mark.parametrize("alpha, min_priority", [(None, None), (0.6, 0.01)])  # the defaults; the authors' DQN
def test_priorities_follow_the_lap_rule_after_known_updates(counter_spaces, alpha, min_priority):
    obs_space, act_space = counter_spaces
    kwargs = {} if alpha is None else {"alpha": alpha, "min_priority": min_priority}
    alpha, min_priority = (0.4, 1.0) if alpha is None else (alpha, min_priority)
    buffer = LAPReplayBuffer(8, obs_space, act_space, **kwargs)
    buffer.priorities_fed_back = True  # this test feeds them back itself
    fill_with_counter(buffer, 4)
    np.random.seed(0)
    ids = buffer.sample(4).ids
    ids = np.append(ids, ids[0])  # the first id again, with another TD error: its last update wins
    leaves = ids % buffer.tree.capacity
    td = np.array([0.5, 2.0, -3.0, 0.001, 4.0])
    buffer.update_priorities(ids, td)
    expected = np.maximum(np.abs(td), min_priority) ** alpha  # written out: |delta| floored, then ** alpha
    last = {leaf: value for leaf, value in zip(leaves, expected)}
    assert expected[-1] != expected[0]  # so the tree shows which of the two updates won
    for leaf, value in last.items():
        assert buffer.tree.get(np.array([leaf]))[0] == pytest.approx(value, rel=1e-12)
    assert buffer.max_priority == pytest.approx(max(last.values()))
    fill_with_counter(buffer, 1, start=4)  # a new transition enters at the largest priority so far
    assert buffer.tree.get(np.array([4]))[0] == pytest.approx(buffer.max_priority)


@pytest.mark.parametrize("key, value", [("beta0", 0.4), ("eps", 1e-6)])
def test_per_arguments_lap_has_no_use_for_are_refused_by_name_and_value(counter_spaces, key, value):
    obs_space, act_space = counter_spaces
    with pytest.raises(TypeError, match=rf"takes no {key} \(got {key}={value!r}\)"):
        LAPReplayBuffer(8, obs_space, act_space, **{key: value})


def test_draws_are_proportional_to_the_priorities_and_carry_no_weights(counter_spaces):
    obs_space, act_space = counter_spaces
    buffer = LAPReplayBuffer(64, obs_space, act_space)
    buffer.priorities_fed_back = True
    fill_with_counter(buffer, 64)
    rng = np.random.default_rng(1)
    td = rng.exponential(3.0, size=64)
    buffer.update_priorities(np.arange(64), td)
    priorities = np.maximum(td, 1.0) ** 0.4
    np.random.seed(2)
    draws, weights = [], []
    for _ in range(400):
        batch = buffer.sample(128)
        draws.append(batch.observations[:, 0].numpy().astype(np.int64))
        weights.append(batch.weights.numpy())
    assert chi_square_pvalue(np.concatenate(draws), priorities / priorities.sum()) > 1e-3
    assert np.all(np.concatenate(weights) == 1.0) and buffer.beta == 0.0


def test_lap_loss_is_huber_with_the_min_priority_threshold_and_feeds_back_the_largest_error():
    q1 = th.tensor([[0.0], [1.0], [5.0]], requires_grad=True)
    q2 = th.tensor([[0.5], [-2.0], [4.0]], requires_grad=True)
    y = th.tensor([[0.2], [0.0], [1.0]])
    loss, td = lap_critic_loss([q1, q2], y, min_priority=1.0)

    def huber(x):  # the authors' 0.5 x^2 below 1 and |x| above, less the constant 0.5 above
        x = abs(x)
        return 0.5 * x * x if x < 1 else x - 0.5

    by_hand = sum(np.mean([huber(q - t) for q, t in zip(qs, [0.2, 0.0, 1.0])]) for qs in ([0, 1, 5], [0.5, -2, 4]))
    assert loss.item() == pytest.approx(by_hand)
    assert td.tolist() == pytest.approx([0.3, 2.0, 4.0])
    loss.backward()  # the authors' gradients: x below the threshold, sign(x) above, per critic / batch
    assert q1.grad[:, 0].tolist() == pytest.approx([-0.2 / 3, 1 / 3, 1 / 3])


def lap_loss_by_hand(q_columns, y, k):
    """sum over critics of the batch mean of 0.5 x^2 (|x| < k) or k (|x| - k / 2), x = Q - y; max |x|."""
    x = np.asarray(q_columns, dtype=np.float64) - np.asarray(y, dtype=np.float64)  # (critics, batch)
    per_sample = np.where(np.abs(x) < k, 0.5 * x * x, k * (np.abs(x) - k / 2))
    return per_sample.mean(axis=1).sum(), np.abs(x).max(axis=0)


def test_lap_loss_takes_the_threshold_it_is_given():
    q1 = th.tensor([[0.0], [1.0], [5.0]], requires_grad=True)
    y = th.tensor([[0.2], [0.0], [1.0]])
    loss, td = lap_critic_loss([q1], y, min_priority=0.5)
    by_hand, td_by_hand = lap_loss_by_hand([[0.0, 1.0, 5.0]], [0.2, 0.0, 1.0], 0.5)
    assert loss.item() == pytest.approx(by_hand) and td.tolist() == pytest.approx(td_by_hand.tolist())
    loss.backward()  # x below k, k sign(x) above, over the batch
    assert q1.grad[:, 0].tolist() == pytest.approx([-0.2 / 3, 0.5 / 3, 0.5 / 3])


@pytest.mark.parametrize("algo", ["TD3", "DDPG", "SAC", "DQN"])
def test_sb3_fer_algorithms_take_lap_loss_with_the_buffer_threshold(algo):
    env = "CartPole-v1" if algo == "DQN" else "Pendulum-v1"
    model = getattr(sb3_fer, algo)(
        "MlpPolicy", env, buffer_size=100, policy_kwargs={"net_arch": [8]}, seed=0,
        replay_buffer_class=LAPReplayBuffer, replay_buffer_kwargs={"min_priority": 0.5},
    )  # fmt: skip
    columns = [[0.0, 1.0, 5.0], [0.5, -2.0, 4.0]][: 1 if algo in ("DQN", "DDPG") else 2]
    current = [th.tensor(column).reshape(-1, 1) for column in columns]
    y = th.tensor([[0.2], [0.0], [1.0]])
    loss, td = model._critic_loss(current, y, replay_data=None)  # LAP's batch carries no weights to use
    by_hand, td_by_hand = lap_loss_by_hand(columns, [0.2, 0.0, 1.0], 0.5)
    assert loss.item() == pytest.approx(by_hand) and td.tolist() == pytest.approx(td_by_hand.tolist())


def test_stock_sb3_samples_lap_and_warns_once_without_mentioning_weights():
    from stable_baselines3 import TD3

    model = TD3("MlpPolicy", "Pendulum-v1", learning_starts=50, batch_size=16, buffer_size=300, seed=0,
                policy_kwargs={"net_arch": [8]}, replay_buffer_class=LAPReplayBuffer)  # fmt: skip
    with pytest.warns(UserWarning, match="LAPReplayBuffer is sampled, but nothing has called") as caught:
        model.learn(120)
    ours = [w for w in caught if "not prioritized replay" in str(w.message)]
    assert len(ours) == 1 and "IS weights" not in str(ours[0].message)
    assert not model.replay_buffer.priorities_fed_back and model.replay_buffer.pos == 120


@pytest.mark.parametrize("algo", ["TD3", "SAC", "DQN"])
def test_sb3_fer_algorithms_feed_lap_priorities_back_without_annealing_beta(algo):
    env = "CartPole-v1" if algo == "DQN" else "Pendulum-v1"
    model = getattr(sb3_fer, algo)(
        "MlpPolicy", env, learning_starts=100, batch_size=32, buffer_size=1000, policy_kwargs={"net_arch": [16]},
        replay_buffer_class=LAPReplayBuffer, seed=0, train_freq=1, gradient_steps=1,
    )  # fmt: skip
    with _no_warning():
        model.learn(300)
    buffer = model.replay_buffer
    leaves = buffer.tree.get(np.arange(300))
    assert buffer.priorities_fed_back and buffer.beta == 0.0
    assert np.all(leaves >= 1.0 - 1e-12) and len(np.unique(leaves)) > 10  # updated from the initial 1.0
    assert buffer.max_priority == pytest.approx(leaves.max())


class _no_warning:
    """No 'not prioritized replay' warning: the sb3_fer algorithms feed LAP's priorities back."""

    def __enter__(self):
        import warnings

        self._catch = warnings.catch_warnings()
        self._catch.__enter__()
        warnings.filterwarnings("error", message=".*not prioritized replay.*")

    def __exit__(self, *exc):
        return self._catch.__exit__(*exc)
