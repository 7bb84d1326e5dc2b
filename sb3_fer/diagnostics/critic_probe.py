"""What a replay scheme does to a TD3/DDPG critic, measured on the side without changing the run.

Every ``probe_freq`` steps :class:`CriticProbe` records to the model's logger (so ``sb3-fer bench
--critic-probe`` writes them to ``diagnostics.csv`` beside the ``fer/*`` scalars):

- ``probe/q_bias``: over-estimation, the mean of ``Q_1(s_t, pi(s_t)) - G_t`` over the first
  ``horizon`` states of one episode of the current deterministic policy in the probe's own env, where
  ``G_t`` is that episode's discounted return from ``t`` (Fujimoto et al. 2018, Fig. 1). The episode
  runs ``horizon + tail`` steps (or to its end), so that ``gamma ** tail`` bounds what the truncation
  leaves out of ``G_t``;
- ``probe/q_bias_relative``: the same divided by the mean ``|G_t|``;
- ``probe/critic_loss_recent``, ``probe/critic_loss_old``: the mean squared TD error
  ``(Q_1(s, a) - r - gamma (1 - d) min_i Q'_i(s', pi'(s')))^2`` on ``batch_size`` rows drawn uniformly
  from the newest and from the oldest ``fraction`` of the valid rows;
- ``probe/age``: the mean age of a batch drawn by the buffer's own law, as a fraction of the valid
  rows (a row sampler's ``_draw_ages`` hook, ``sb3_fer.buffers.sampling``, called on a shallow copy so
  that ERE's counter does not move; uniform for SB3's ``ReplayBuffer``): about 0.5 for uniform,
  lower for a window on the newest rows. Not recorded for the sum trees (CUER's draw decays the
  priorities it shares with the copy);
- ``probe/saturation``: the share of the policy's action components with ``|a| > 0.99`` (of the
  scaled action, in ``[-1, 1]``) on the newest rows' states.

The probe draws only from its own generator and env, and runs without gradients in eval mode, so the
run it watches trains exactly as without it (tests/test_critic_probe.py: equal weights). The probe's
env is ``gymnasium.make(env_id)`` without the run's wrappers: a run with ``VecNormalize`` is refused
(its policy sees normalised observations).
"""

from __future__ import annotations

import copy
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import unwrap_vec_normalize

from sb3_fer.buffers.gather import gather_transitions
from sb3_fer.buffers.rows import n_valid_rows, rows_from_ages
from sb3_fer.buffers.sampling import DrawReplayBuffer
from sb3_fer.validation import check_int, check_number


def discounted_returns(rewards: np.ndarray, gamma: float) -> np.ndarray:
    """``G_t = sum_k gamma ** k r_{t+k}`` for every ``t`` of one episode (nothing after its last reward)."""
    returns = np.empty(len(rewards), dtype=np.float64)
    running = 0.0
    for t in range(len(rewards) - 1, -1, -1):
        running = float(rewards[t]) + gamma * running
        returns[t] = running
    return returns


class CriticProbe(BaseCallback):
    """Log ``probe/*`` (module docstring) every ``probe_freq`` steps of a TD3 or DDPG model.

    Parameters
    ----------
    env_id : str
        The env of the Monte-Carlo episodes, made by ``gymnasium.make`` (the probe's own instance).
    probe_freq : int
        Env steps between two probes (the model's ``num_timesteps``).
    horizon, tail : int
        States whose Q is compared, and steps run past them (default 500 and 500: ``0.99 ** 500`` is
        0.7% of a constant reward's return).
    batch_size : int
        Rows of each critic-loss batch and of the age batch.
    fraction : float
        Share of the valid rows that are "newest" and "oldest", in ``(0, 0.5]``.
    seed : int
        Seeds the probe's generator and its env's resets.
    """

    def __init__(
        self,
        env_id: str,
        probe_freq: int,
        horizon: int = 500,
        tail: int = 500,
        batch_size: int = 256,
        fraction: float = 0.1,
        seed: int = 0,
    ) -> None:
        super().__init__(verbose=0)
        self.env_id = env_id
        self.probe_freq = check_int("probe_freq", probe_freq, 1)
        self.horizon = check_int("horizon", horizon, 1)
        self.tail = check_int("tail", tail, 0)
        self.batch_size = check_int("batch_size", batch_size, 1)
        self.fraction = check_number("fraction", fraction, 0.0, 0.5, low_inclusive=False)
        self.rng = np.random.default_rng(seed)
        self.seed = seed
        self.n_probes = 0
        self._env: gym.Env | None = None
        self._last_probe = 0

    def _init_callback(self) -> None:
        for name in ("actor", "actor_target", "critic", "critic_target"):
            if not hasattr(self.model, name):
                raise TypeError(f"CriticProbe needs a TD3 or DDPG model (with {name}), got {type(self.model).__name__}")
        if self.training_env is not None and unwrap_vec_normalize(self.training_env) is not None:
            raise TypeError("CriticProbe runs its episodes without VecNormalize: use it on runs without normalize")

    def _on_step(self) -> bool:
        if self.num_timesteps - self._last_probe >= self.probe_freq:
            self._last_probe = self.num_timesteps
            for key, value in self.probe().items():
                self.logger.record(key, value)
        return True

    def state_dict(self) -> dict[str, Any]:
        """What a checkpoint keeps (``sb3_fer.checkpoint``), so that a resumed run probes as an uncut one."""
        return {"rng": self.rng.bit_generator.state, "n_probes": self.n_probes, "last_probe": self._last_probe}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.rng.bit_generator.state = state["rng"]
        self.n_probes, self._last_probe = state["n_probes"], state["last_probe"]

    def probe(self) -> dict[str, float]:
        """Measure once and return the values (``_on_step`` records them to the logger)."""
        model: Any = self.model
        buffer: ReplayBuffer = model.replay_buffer
        values: dict[str, float] = {}
        was_training = model.policy.training
        model.policy.set_training_mode(False)
        with th.no_grad():
            values.update(self._q_bias(model))
            n_rows = n_valid_rows(buffer)
            if n_rows >= 2:
                window = max(1, int(self.fraction * n_rows))
                values["probe/critic_loss_recent"] = self._td_loss(model, buffer, self._ages(0, window))
                values["probe/critic_loss_old"] = self._td_loss(model, buffer, self._ages(n_rows - window, n_rows))
                ages = self._drawn_ages(buffer, n_rows)
                if ages is not None:
                    values["probe/age"] = float(ages.mean()) / n_rows
                observations = gather_transitions(buffer, self._indices(buffer, self._ages(0, window)))[0]
                actions = model.actor(observations.to(model.device))
                values["probe/saturation"] = float((actions.abs() > 0.99).float().mean())
        model.policy.set_training_mode(was_training)
        self.n_probes += 1
        return values

    def _ages(self, low: int, high: int) -> np.ndarray:
        return self.rng.integers(low, high, size=self.batch_size)

    def _indices(self, buffer: ReplayBuffer, ages: np.ndarray) -> np.ndarray:
        """Flat indices of the rows of ``ages``, env columns uniform (the probe's generator)."""
        rows = rows_from_ages(buffer, ages)
        return rows * buffer.n_envs + self.rng.integers(0, buffer.n_envs, size=len(rows))

    def _drawn_ages(self, buffer: ReplayBuffer, n_rows: int) -> np.ndarray | None:
        """A batch of ages by the buffer's own law; None for a buffer that draws no ages (the sum trees)."""
        if not isinstance(buffer, DrawReplayBuffer):
            return self.rng.integers(0, n_rows, size=self.batch_size)  # SB3's ReplayBuffer: uniform
        if not buffer.draws_ages():
            return None
        return copy.copy(buffer)._draw_ages(self.batch_size, n_rows, self.rng)

    def _td_loss(self, model: Any, buffer: ReplayBuffer, ages: np.ndarray) -> float:
        observations, actions, next_observations, dones, rewards, discounts = gather_transitions(
            buffer, self._indices(buffer, ages)
        )  # on the buffer's device, which is the model's
        next_q = th.cat(model.critic_target(next_observations, model.actor_target(next_observations)), dim=1)
        gamma = model.gamma if discounts is None else discounts
        target = rewards + (1 - dones) * gamma * th.min(next_q, dim=1, keepdim=True)[0]
        current = model.critic.q1_forward(observations, actions)
        return float(((current - target) ** 2).mean())

    def _q_bias(self, model: Any) -> dict[str, float]:
        if self._env is None:
            self._env = gym.make(self.env_id)
        observation, _ = self._env.reset(seed=self.seed + self.n_probes)
        states, rewards = [], []
        for _ in range(self.horizon + self.tail):
            states.append(observation)
            action, _ = model.predict(observation, deterministic=True)
            observation, reward, terminated, truncated, _ = self._env.step(action)
            rewards.append(reward)
            if terminated or truncated:
                break
        returns = discounted_returns(np.asarray(rewards), model.gamma)[: self.horizon]
        obs = th.as_tensor(np.asarray(states[: len(returns)]), dtype=th.float32, device=model.device)
        q_values = model.critic.q1_forward(obs, model.actor(obs)).cpu().numpy().ravel()
        bias = float(np.mean(q_values - returns))
        return {"probe/q_bias": bias, "probe/q_bias_relative": bias / max(float(np.mean(np.abs(returns))), 1e-8)}
