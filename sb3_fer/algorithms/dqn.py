"""DQN that knows prioritized buffers: IS-weighted (PER) or LAP's Huber loss, priorities fed back."""

from __future__ import annotations

import numpy as np
import torch as th
from stable_baselines3 import DQN as StockDQN

from sb3_fer.algorithms.replay_hooks import ReplayHooks


class DQN(ReplayHooks, StockDQN):
    """``stable_baselines3.DQN``; with PER its Huber loss is IS-weighted, with LAP it is LAP's.

    With a ``PERReplayBuffer`` the per-sample Huber loss is weighted by the IS weights, ``|Q(s, a) - y|``
    is fed back as the new priorities and ``beta`` anneals linearly to 1 over the run. With a
    ``LAPReplayBuffer`` the Huber loss takes LAP's threshold ``min_priority``, unweighted, and
    ``|Q(s, a) - y|`` is fed back (docs/algorithm.md 9). With any other buffer (FER, CUER, ERE and CER
    included: there is no Gaussian policy, so no KL term) ``train()`` does exactly what stock DQN's
    does (tested bit for bit). ``n_steps > 1`` is handed to the package's buffers. Same constructor as
    ``stable_baselines3.DQN``.
    """

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        # SB3's DQN.train (2.7 to 2.9.2 alike), step by step; our additions are the ReplayHooks.
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        self._start_updates()

        losses = []
        for _ in range(gradient_steps):
            replay_data = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)  # type: ignore[union-attr]
            discounts = replay_data.discounts if replay_data.discounts is not None else self.gamma

            # Target: greedy value of the next state under the target network (n-step with discounts).
            with th.no_grad():
                next_q_values = self.q_net_target(replay_data.next_observations)
                next_q_values, _ = next_q_values.max(dim=1)
                next_q_values = next_q_values.reshape(-1, 1)
                target_q_values = replay_data.rewards + (1 - replay_data.dones) * discounts * next_q_values

            # Q of the taken actions, Huber loss (IS-weighted with priorities), clipped gradient step.
            current_q_values = th.gather(self.q_net(replay_data.observations), dim=1, index=replay_data.actions.long())
            loss, td_errors = self._critic_loss((current_q_values,), target_q_values, replay_data, loss="huber")
            losses.append(loss.item())
            self.policy.optimizer.zero_grad()
            loss.backward()
            th.nn.utils.clip_grad_norm_(self.policy.parameters(), self.max_grad_norm)
            self.policy.optimizer.step()
            self._after_critic_step(replay_data, td_errors)

        self._n_updates += gradient_steps
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        self.logger.record("train/loss", np.mean(losses))
        self._record_replay()
