"""Every registered buffer keeps SB3's replay-buffer contract (sb3_fer.testing); a broken one fails it."""

import numpy as np
import pytest
from stable_baselines3.common.buffers import ReplayBuffer

from sb3_fer.buffers import buffer_names, registry
from sb3_fer.testing import check_buffer_contract


@pytest.mark.parametrize("name", buffer_names())
def test_registered_buffer_keeps_the_contract(name):
    check_buffer_contract(name)


class SamplesTheInvalidRow(ReplayBuffer):
    """Uniform over every row, pos included: wrong under optimize_memory_usage once full."""

    def sample(self, batch_size, env=None):
        upper = self.buffer_size if self.full else self.pos
        return self._get_samples(np.random.randint(0, upper, size=batch_size), env=env)


class ForgetsTimeouts(ReplayBuffer):
    """Reports raw dones, ignoring timeout handling."""

    def _get_samples(self, batch_inds, env=None):
        saved = self.timeouts.copy()
        self.timeouts[:] = 0
        try:
            return super()._get_samples(batch_inds, env)
        finally:
            self.timeouts[:] = saved


class OneEnvOnly(ReplayBuffer):
    """Always samples env column 0."""

    def _get_samples(self, batch_inds, env=None):
        state = np.random.get_state()
        np.random.seed(0)
        try:
            original, self.n_envs = self.n_envs, 1
            return super()._get_samples(batch_inds, env)
        finally:
            self.n_envs = original
            np.random.set_state(state)


@pytest.mark.parametrize(
    ("broken", "message"),
    [(SamplesTheInvalidRow, "valid"), (ForgetsTimeouts, "timeouts"), (OneEnvOnly, "env columns")],
)
def test_a_broken_registered_buffer_fails_the_contract(monkeypatch, broken, message):
    monkeypatch.setitem(registry._REGISTRY, "broken", (broken, None))
    with pytest.raises(AssertionError, match=message):
        check_buffer_contract("broken")
