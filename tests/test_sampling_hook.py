"""The one sampling hook: a new row sampler is its ``_draw_ages``, and everything else comes with it.

``NewestHalf`` (uniform over the newest half of the rows) writes nothing but its draw; it gets the
batch-size and empty-buffer checks, the env column, the gather, n-step returns, stock SAC, and a place
in the sampling-frequency diagnostics once registered.
"""

import numpy as np
import pytest
from helpers import chi_square_pvalue, fill_with_counter
from stable_baselines3 import SAC

from sb3_fer.buffers import registry
from sb3_fer.buffers.sampling import DrawReplayBuffer, integers
from sb3_fer.diagnostics import buffer_age_sampler, simulate_draw_counts


class NewestHalf(DrawReplayBuffer):
    """Uniform over the newest ``ceil(n_rows / 2)`` rows: the whole of a new buffer."""

    def _draw_ages(self, batch_size, n_rows, rng):
        return integers(-(-n_rows // 2), batch_size, rng)


def test_a_row_sampler_gets_the_checks_the_env_column_and_the_gather(counter_spaces):
    obs_space, act_space = counter_spaces
    buffer = NewestHalf(300, obs_space, act_space, n_envs=3)  # 100 rows of 3
    with pytest.raises(ValueError, match="NewestHalf: buffer is empty"):
        buffer.sample(4)
    fill_with_counter(buffer, 130)  # wrapped: rows hold t = 30..129
    with pytest.raises(ValueError, match="batch_size"):
        buffer.sample(0)
    np.random.seed(0)
    samples = buffer.sample(30_000)
    times = samples.observations[:, 0].numpy().astype(int)
    envs = samples.observations[:, 1].numpy().astype(int)
    assert chi_square_pvalue(129 - times, np.full(50, 1 / 50)) > 1e-3  # ages 0..49, uniform
    assert chi_square_pvalue(envs, np.full(3, 1 / 3)) > 1e-3
    np.testing.assert_array_equal(samples.next_observations[:, 0].numpy(), times + 1)  # the same transitions
    assert samples.discounts is None


def test_a_row_sampler_gets_n_step_returns_and_trains_stock_sac(counter_spaces):
    obs_space, act_space = counter_spaces
    buffer = NewestHalf(50, obs_space, act_space, n_steps=3, gamma=0.9)
    fill_with_counter(buffer, 20)
    assert buffer.sample(8).discounts is not None
    model = SAC("MlpPolicy", "Pendulum-v1", replay_buffer_class=NewestHalf, learning_starts=40, batch_size=16,
                buffer_size=300, policy_kwargs={"net_arch": [8]}, seed=0)  # fmt: skip
    model.learn(100)
    assert model.replay_buffer.pos == 100


def test_a_registered_buffer_is_a_sampling_frequency_sampler(monkeypatch):
    monkeypatch.setitem(registry._REGISTRY, "newest-half", (NewestHalf, None))
    n_rows, batch = 400, 16
    counts = simulate_draw_counts(buffer_age_sampler("newest-half", n_rows), n_rows, batch, seed=0)
    assert counts.sum() == n_rows * batch
    # Row m (0-based) is drawable while it is among the newest half: from insertion m + 1 to 2m + 1,
    # 1/ceil(n/2) of each batch, so its expected draws are batch * sum_{n=m+1}^{min(2m+1, N)} 1/ceil(n/2).
    expected = np.array(
        [batch * sum(1 / -(-n // 2) for n in range(m + 1, min(2 * m + 1, n_rows) + 1)) for m in range(n_rows)]
    )
    binned, binned_expected = counts.reshape(-1, 40).mean(axis=1), expected.reshape(-1, 40).mean(axis=1)
    assert np.abs((binned - binned_expected) / np.sqrt(binned_expected / 40)).max() < 4.5
