"""Truncated geometric replay: draws follow P(age) ~ 2^(-alpha age / buffer_size) on the valid rows."""

import numpy as np
import pytest
from stable_baselines3 import SAC

from sb3_fer import TruncatedGeometricReplayBuffer
from sb3_fer.buffers import truncated_geometric_ages
from sb3_fer.diagnostics import buffer_age_sampler
from tests.helpers import chi_square_pvalue, fill_with_counter


def geometric_pmf(n, k):
    """P(age = a | a < n) for P(a) ~ 2^(-k a), written out with exact rational steps."""
    weights = np.power(2.0, -k * np.arange(n, dtype=np.float64))
    return weights / weights.sum()


@pytest.mark.parametrize("n, k", [(50, 0.1), (1000, 4 / 1000), (1000, 10 / 1000), (300, 4 / 100_000), (1, 0.5)])
def test_ages_follow_the_truncated_geometric_law(n, k):
    ages = truncated_geometric_ages(n, k, 200_000, np.random.default_rng(0))
    assert ages.min() >= 0 and ages.max() < n
    assert chi_square_pvalue(ages, geometric_pmf(n, k)) > 1e-3


@pytest.mark.parametrize("alpha", [None, 10.0])  # None: the default, 4
@pytest.mark.parametrize("n_envs", [1, 2])
@pytest.mark.parametrize("n_added", [400, 2600])  # filling, and wrapped past the capacity
def test_buffer_draws_rows_by_recency_rank_over_the_capacity(counter_spaces, n_envs, n_added, alpha):
    obs_space, act_space = counter_spaces
    kwargs = {} if alpha is None else {"alpha": alpha}
    alpha = 4.0 if alpha is None else alpha
    buffer = TruncatedGeometricReplayBuffer(1000, obs_space, act_space, n_envs=n_envs, **kwargs)
    fill_with_counter(buffer, n_added)
    np.random.seed(3)
    samples = [buffer.sample(256) for _ in range(400)]
    ages = np.concatenate([(n_added - 1) - s.observations[:, 0].numpy() for s in samples]).astype(np.int64)
    rows = buffer.buffer_size  # SB3 keeps buffer_size // n_envs rows of n_envs transitions
    assert rows == 1000 // n_envs
    # k is alpha over the capacity in rows, not over the rows filled so far.
    assert chi_square_pvalue(ages, geometric_pmf(min(n_added, rows), alpha / rows)) > 1e-3
    envs = np.concatenate([s.observations[:, 1].numpy() for s in samples])
    assert set(np.unique(envs)) == set(range(n_envs))
    if n_envs == 2:
        assert abs(envs.mean() - 0.5) < 0.01


def test_age_sampler_of_the_sampling_frequency_figure_is_the_buffer_law():
    sample, rng = buffer_age_sampler("tgeom", 10_000, alpha=4.0), np.random.default_rng(1)
    for n_filled in range(1, 5000):
        sample(n_filled, 1, rng)
    ages = sample(5000, 200_000, rng)
    assert chi_square_pvalue(ages, geometric_pmf(5000, 4.0 / 10_000)) > 1e-3


def test_stock_sac_trains_with_it_and_bad_alpha_is_refused(counter_spaces):
    model = SAC("MlpPolicy", "Pendulum-v1", learning_starts=50, batch_size=16, buffer_size=500,
                policy_kwargs={"net_arch": [8]}, replay_buffer_class=TruncatedGeometricReplayBuffer,
                replay_buffer_kwargs={"alpha": 10.0}, seed=0)  # fmt: skip
    model.learn(120)
    assert model.replay_buffer.pos == 120 and model.replay_buffer.alpha == 10.0
    obs_space, act_space = counter_spaces
    with pytest.raises(ValueError, match="alpha must be a finite number > 0, got 0"):
        TruncatedGeometricReplayBuffer(10, obs_space, act_space, alpha=0)
