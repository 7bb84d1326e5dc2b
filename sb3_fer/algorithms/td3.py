"""TD3 that knows prioritized buffers; FER needs nothing more from TD3 than its buffer (Section IV-D)."""

from __future__ import annotations

import numpy as np
import torch as th
from stable_baselines3 import TD3 as StockTD3
from stable_baselines3.common.utils import polyak_update

from sb3_fer.algorithms.replay_hooks import ReplayHooks


class TD3(ReplayHooks, StockTD3):
    """``stable_baselines3.TD3``; with PER its critic loss is IS-weighted, with LAP it is LAP's (algorithm.md 7, 9).

    With a prioritized buffer (``PERReplayBuffer``) the critic loss is weighted per sample by the IS
    weights, ``mean_i |Q_i - y|`` is fed back as the new priorities, and ``beta`` anneals linearly to 1
    over the run. With a ``LAPReplayBuffer`` it takes LAP's Huber loss instead, unweighted, and feeds
    back ``max_i |Q_i - y|`` (docs/algorithm.md 9). With any other buffer, FER and CUER included,
    ``train()`` does exactly what stock TD3's does (tested bit for bit). Same constructor.
    """

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        # SB3's TD3.train (2.7 to 2.9.2 alike), step by step; our additions are the ReplayHooks.
        self.policy.set_training_mode(True)
        self._update_learning_rate([self.actor.optimizer, self.critic.optimizer])
        self._start_updates()

        actor_losses, critic_losses = [], []
        for _ in range(gradient_steps):
            self._n_updates += 1
            replay_data = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)  # type: ignore[union-attr]
            discounts = replay_data.discounts if replay_data.discounts is not None else self.gamma

            # Critic: clipped double-Q target with target policy smoothing.
            with th.no_grad():
                noise = replay_data.actions.clone().data.normal_(0, self.target_policy_noise)
                noise = noise.clamp(-self.target_noise_clip, self.target_noise_clip)
                next_actions = (self.actor_target(replay_data.next_observations) + noise).clamp(-1, 1)
                next_q_values = th.cat(self.critic_target(replay_data.next_observations, next_actions), dim=1)
                next_q_values, _ = th.min(next_q_values, dim=1, keepdim=True)
                target_q_values = replay_data.rewards + (1 - replay_data.dones) * discounts * next_q_values
            current_q_values = self.critic(replay_data.observations, replay_data.actions)
            critic_loss, td_errors = self._critic_loss(current_q_values, target_q_values, replay_data)
            critic_losses.append(critic_loss.item())
            self.critic.optimizer.zero_grad()
            critic_loss.backward()
            self.critic.optimizer.step()
            self._after_critic_step(replay_data, td_errors)

            # Actor: deterministic policy gradient through Q_1, every policy_delay critic steps.
            if self._n_updates % self.policy_delay == 0:
                actions_pi = self.actor(replay_data.observations)
                actor_loss = -self.critic.q1_forward(replay_data.observations, actions_pi).mean()
                actor_losses.append(actor_loss.item())
                self.actor.optimizer.zero_grad()
                actor_loss.backward()
                self.actor.optimizer.step()
                polyak_update(self.critic.parameters(), self.critic_target.parameters(), self.tau)
                polyak_update(self.actor.parameters(), self.actor_target.parameters(), self.tau)
                polyak_update(self.critic_batch_norm_stats, self.critic_batch_norm_stats_target, 1.0)
                polyak_update(self.actor_batch_norm_stats, self.actor_batch_norm_stats_target, 1.0)

        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        if len(actor_losses) > 0:
            self.logger.record("train/actor_loss", np.mean(actor_losses))
        self.logger.record("train/critic_loss", np.mean(critic_losses))
        self._record_replay()
