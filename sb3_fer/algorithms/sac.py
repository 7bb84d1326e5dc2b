"""SAC with the paper's extensions: FER's KL-distance policy term (eq. 18), PER-weighted critics, LAP's loss."""

from __future__ import annotations

import inspect
import warnings
from collections import defaultdict
from typing import Any, cast

import numpy as np
import torch as th
from stable_baselines3 import SAC as StockSAC
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.utils import polyak_update

from sb3_fer.algorithms.kl import diagonal_gaussian_kl, kl_distance_term, mean_shift_kl
from sb3_fer.algorithms.replay_hooks import ReplayHooks
from sb3_fer.buffers.fer import FERDictReplayBuffer, FERReplayBuffer
from sb3_fer.sac_fer_options import SACFEROptions


class SAC(ReplayHooks, StockSAC):
    """``stable_baselines3.SAC`` that knows FER, PER and LAP buffers; with any other it *is* stock SAC.

    With a ``FERReplayBuffer`` and the defaults it is FER's window alone, the package's default since
    0.2.0 (``docs/sac-fer-variants.md``), and its update is stock SAC's: nothing KL-related is
    stored or computed. With ``kl_coef > 0`` it adds ``-kl_coef * min(KL(pi_current || pi_old),
    d_kl_max)`` per sample to the actor loss (eq. 18), and with the buffer's ``d_kl_mid`` set it
    reports each batch's KL statistic (``window_kl``) to the buffer for the local window adjustment
    (eq. 17): the paper's method is ``kl_coef=1`` with ``d_kl_mid=1``
    (``sb3_fer.zoo.variants.variant_kwargs("fer-paper")``). Either makes it store the actor's pre-tanh
    Gaussian with every collected transition, and log the KL diagnostics (``fer/kl_*``) unless
    ``kl_diagnostics=False``; ``kl_diagnostics=True`` stores and logs them for the window alone too.
    With a prioritized buffer (``PERReplayBuffer``) it weights the critic loss by the IS weights,
    feeds ``mean_i |Q_i - y|`` back as priorities and anneals ``beta`` to 1 over the run. With a
    ``LAPReplayBuffer`` it takes LAP's Huber loss (halved, as SB3's SAC halves its squared loss), no
    weights, and feeds back ``max_i |Q_i - y|`` (docs/algorithm.md 9). CUER, ERE, CER and ``tgeom``
    need nothing from the algorithm: SAC's update stays stock's.

    Parameters
    ----------
    policy, env, learning_rate, buffer_size, ...
        Those of ``stable_baselines3.SAC``, in its order and with its defaults, passed on to it
        unchanged (``inspect.signature(sb3_fer.SAC)`` and ``help()`` list them). SAC-FER's options
        follow, by keyword only: the fields of ``sb3_fer.sac_fer_options.SACFEROptions``, kept as
        attributes of the same names (saved with the model, as SB3's arguments are).
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        options = SACFEROptions.from_mapping(kwargs)  # checked here, before SB3 builds anything
        for name, value in options.as_kwargs().items():
            setattr(self, name, value)
        super().__init__(*args, **{key: value for key, value in kwargs.items() if key not in options.names()})

    @property
    def fer_options(self) -> SACFEROptions:
        """The SAC-FER options in force: the attributes, which ``SAC.load`` sets from the saved model."""
        return SACFEROptions.from_mapping(vars(self))

    def _setup_model(self) -> None:
        super()._setup_model()
        buffer = self.replay_buffer
        if not isinstance(buffer, (FERReplayBuffer, FERDictReplayBuffer)):
            self._warn_unused_kl_arguments()
            return
        options = self.fer_options
        needs_kl = options.has_kl_term or buffer.window.d_kl_mid is not None or options.kl_diagnostics is True
        if needs_kl and isinstance(buffer, FERDictReplayBuffer):
            raise ValueError(
                "FERDictReplayBuffer stores no behaviour policy, so the KL term cannot be computed: pass "
                "kl_coef=0 and replay_buffer_kwargs={'d_kl_mid': None}, and no kl_diagnostics=True, to use "
                "it with sb3_fer.SAC"
            )
        if needs_kl and self.use_sde:
            raise ValueError(
                "use_sde=True is not supported with FER's KL term (docs/algorithm.md section 5): pass "
                "use_sde=False, or kl_coef=0 and replay_buffer_kwargs={'d_kl_mid': None}, and no "
                "kl_diagnostics=True"
            )
        # Only then: storing it costs an actor forward per env step and two gathers per sample.
        if needs_kl and isinstance(buffer, FERReplayBuffer) and not buffer.stores_behaviour_policy:
            buffer.enable_behaviour_policy()
        self._mark_kl_reporter()

    def _start_updates(self) -> None:
        super()._start_updates()
        # Again here: the buffer may have been replaced since _setup_model (load_replay_buffer, a resumed
        # checkpoint), and its flag is not pickled.
        self._mark_kl_reporter()

    def _mark_kl_reporter(self) -> None:
        if self._uses_kl:  # _actor_loss reports one per gradient step when eq. 17 is live
            cast(FERReplayBuffer, self.replay_buffer).kls_reported = True

    def _warn_unused_kl_arguments(self) -> None:
        """Warn once (at construction) about SAC-FER options set away from their defaults without a FER buffer."""
        changed = [f"{key}={value!r}" for key, value in self.fer_options.changed().items()]
        if changed:
            warnings.warn(
                f"{', '.join(changed)} has no effect: the KL arguments of sb3_fer.SAC act only with a "
                f"FERReplayBuffer, not {type(self.replay_buffer).__name__}",
                UserWarning,
                stacklevel=5,  # the user's sb3_fer.SAC(...): past _setup_model and SB3's __init__ and ours
            )

    @property
    def _uses_kl(self) -> bool:
        return isinstance(self.replay_buffer, FERReplayBuffer) and self.replay_buffer.stores_behaviour_policy

    def _kl_options(self) -> SACFEROptions | None:
        """The options for one ``train()``, or None where it computes no KL (then its update is stock's).

        A KL is computed for eq. 18's term, for eq. 17's report, or for the diagnostics, and only with a
        buffer that stores the behaviour policy (one loaded from a model that stored it still does).
        Built once per ``train()``: the attributes do not change within it.
        """
        if not self._uses_kl:
            return None
        options = self.fer_options
        if options.has_kl_term or self._reports_kl or options.kl_diagnostics is not False:
            return options
        return None

    @property
    def _reports_kl(self) -> bool:
        return cast(FERReplayBuffer, self.replay_buffer).window.d_kl_mid is not None

    def _store_transition(self, replay_buffer: ReplayBuffer, buffer_action: np.ndarray, *args: Any) -> None:
        if isinstance(replay_buffer, FERReplayBuffer) and replay_buffer.stores_behaviour_policy:
            # The policy that acted on _last_obs, stored with the transition: the paper's (mu, sigma).
            assert self._last_obs is not None  # set by _setup_learn before any transition is stored
            with th.no_grad():
                obs_tensor, _ = self.policy.obs_to_tensor(self._last_obs)
                mean, log_std, _ = self.actor.get_action_dist_params(obs_tensor)
            replay_buffer.record_behaviour_policy(mean.cpu().numpy(), log_std.cpu().numpy())
        super()._store_transition(replay_buffer, buffer_action, *args)

    def train(self, gradient_steps: int, batch_size: int = 64) -> None:
        # SB3's SAC.train (2.7 to 2.9.2 alike), step by step; our additions are the ReplayHooks and eq. 18.
        self.policy.set_training_mode(True)
        optimizers = [self.actor.optimizer, self.critic.optimizer]
        if self.ent_coef_optimizer is not None:
            optimizers += [self.ent_coef_optimizer]
        self._update_learning_rate(optimizers)
        self._start_updates()
        options = self._kl_options()  # once per train(), not per gradient step

        metrics: dict[str, list[float]] = defaultdict(list)
        for gradient_step in range(gradient_steps):
            replay_data = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)  # type: ignore[union-attr]
            discounts = replay_data.discounts if replay_data.discounts is not None else self.gamma
            if self.use_sde:
                self.actor.reset_noise()

            # Current policy on the sampled states: its Gaussian (for eq. 18) and a reparametrised action.
            mean, log_std, dist_kwargs = self.actor.get_action_dist_params(replay_data.observations)
            actions_pi, log_prob = self.actor.action_dist.log_prob_from_params(mean, log_std, **dist_kwargs)
            log_prob = log_prob.reshape(-1, 1)

            ent_coef = self._entropy_step(log_prob, metrics)

            # Critic, J_Q: soft Bellman target from the target critics and the current policy.
            with th.no_grad():
                next_actions, next_log_prob = self.actor.action_log_prob(replay_data.next_observations)
                next_q_values = th.cat(self.critic_target(replay_data.next_observations, next_actions), dim=1)
                next_q_values, _ = th.min(next_q_values, dim=1, keepdim=True)
                next_q_values = next_q_values - ent_coef * next_log_prob.reshape(-1, 1)
                target_q_values = replay_data.rewards + (1 - replay_data.dones) * discounts * next_q_values
            current_q_values = self.critic(replay_data.observations, replay_data.actions)
            critic_loss, td_errors = self._critic_loss(current_q_values, target_q_values, replay_data)
            critic_loss = 0.5 * critic_loss
            metrics["train/critic_loss"].append(critic_loss.item())
            self.critic.optimizer.zero_grad()
            critic_loss.backward()
            self.critic.optimizer.step()
            self._after_critic_step(replay_data, td_errors)

            # Actor, J_pi (eq. 18 with a FER buffer).
            actor_loss = self._actor_loss(replay_data, mean, log_std, actions_pi, log_prob, ent_coef, metrics, options)
            metrics["train/actor_loss"].append(actor_loss.item())
            self.actor.optimizer.zero_grad()
            actor_loss.backward()
            self.actor.optimizer.step()

            if gradient_step % self.target_update_interval == 0:
                polyak_update(self.critic.parameters(), self.critic_target.parameters(), self.tau)
                polyak_update(self.batch_norm_stats, self.batch_norm_stats_target, 1.0)

        self._n_updates += gradient_steps
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        for key, values in metrics.items():
            self.logger.record(key, np.mean(values))
        self._record_replay()

    def _entropy_step(self, log_prob: th.Tensor, metrics: dict[str, list[float]]) -> th.Tensor:
        """One step of the temperature alpha (when it is learnt); returns the alpha to use, detached."""
        ent_coef_loss = None
        if self.ent_coef_optimizer is not None and self.log_ent_coef is not None:
            ent_coef = th.exp(self.log_ent_coef.detach())
            assert isinstance(self.target_entropy, float)
            ent_coef_loss = -(self.log_ent_coef * (log_prob + self.target_entropy).detach()).mean()
            metrics["train/ent_coef_loss"].append(ent_coef_loss.item())
        else:
            ent_coef = self.ent_coef_tensor
        metrics["train/ent_coef"].append(ent_coef.item())
        if ent_coef_loss is not None and self.ent_coef_optimizer is not None:
            self.ent_coef_optimizer.zero_grad()
            ent_coef_loss.backward()
            self.ent_coef_optimizer.step()
        return ent_coef

    def _actor_loss(
        self,
        replay_data: Any,
        mean: th.Tensor,
        log_std: th.Tensor,
        actions_pi: th.Tensor,
        log_prob: th.Tensor,
        ent_coef: th.Tensor,
        metrics: dict[str, list[float]],
        options: SACFEROptions | None = None,
    ) -> th.Tensor:
        """Eq. 18: ``mean(alpha log pi(a~|s) - min_i Q_i(s, a~) - kl_coef * min(KL(pi || pi_old), D_max))``.

        With ``options`` None (``_kl_options``) no KL is computed: SAC's own ``J_pi``. Otherwise the
        KL part is there with ``kl_coef > 0``; with the buffer's ``d_kl_mid`` set a statistic of the
        batch's KLs (``window_kl``; the paper's is the mean) is reported to the buffer, which sizes its
        next window from it (eq. 17); and unless ``kl_diagnostics=False`` the ``fer/kl_*`` are logged.
        """
        q_values_pi = th.cat(self.critic(replay_data.observations, actions_pi), dim=1)
        min_qf_pi, _ = th.min(q_values_pi, dim=1, keepdim=True)
        per_sample_loss = ent_coef * log_prob - min_qf_pi
        if options is not None:
            kl = diagonal_gaussian_kl(mean, log_std, replay_data.behaviour_mean, replay_data.behaviour_log_std)
            detached = kl.detach()
            diagnostics = options.kl_diagnostics is not False
            if self._reports_kl:
                if options.window_kl == "median":
                    reported = detached.median().item()
                elif options.window_kl == "clamped_mean":
                    reported = detached.clamp(max=options.d_kl_max).mean().item()
                else:
                    reported = detached.mean().item()
                self.replay_buffer.report_kl(max(reported, 0.0))  # float rounding can take a zero KL below 0
            if diagnostics:
                for key, value in _kl_statistics(detached, log_std.detach(), options.d_kl_max).items():
                    metrics[key].append(value)
            if options.kl_coef > 0:
                distance = kl
                if options.kl_form == "mean_only":
                    distance = mean_shift_kl(mean, replay_data.behaviour_mean, replay_data.behaviour_log_std)
                coef = options.kl_coef if options.kl_scale == "none" else options.kl_coef * ent_coef.item()
                # Clamped per sample, then averaged: no gradient pushes a sample past D_max.
                kl_term = kl_distance_term(distance, coef, options.d_kl_max)
                per_sample_loss = per_sample_loss - kl_term
                if diagnostics:
                    metrics["fer/kl_term"].append(kl_term.mean().item())
        return per_sample_loss.mean()


# help(sb3_fer.SAC) and inspect.signature would otherwise show (*args, **kwargs). SB3's parameters,
# read from the installed SB3 at import so that they cannot drift from it, then SAC-FER's options;
# were a name in both, or SB3's __init__ to take **kwargs, inspect.Signature would raise ValueError here.
SAC.__init__.__signature__ = inspect.Signature(  # type: ignore[attr-defined]
    [*inspect.signature(StockSAC.__init__).parameters.values(), *SACFEROptions.keyword_parameters()],
    return_annotation=None,
)
# ... and the options' documentation, kept with their definition, closes its Parameters section.
SAC.__doc__ = f"{(SAC.__doc__ or '').rstrip()}\n{SACFEROptions.documentation()}"


def _kl_statistics(kl: th.Tensor, log_std: th.Tensor, d_kl_max: float) -> dict[str, float]:
    """Diagnostics of one batch: its per-sample KL distribution and the current policy's width.

    ``kl`` has shape ``(batch,)``; ``log_std`` ``(batch, action_dim)``. The mean is what eq. 17 sees;
    the median and the clamped fraction show how much of it is outliers and how much of the batch
    the eq. 18 clamp has already switched off.
    """
    return {
        "fer/kl_mean": max(kl.mean().item(), 0.0),  # float rounding can take a zero KL below 0
        "fer/kl_median": kl.median().item(),
        "fer/kl_clamped_fraction": (kl >= d_kl_max).float().mean().item(),
        "fer/log_std_mean": log_std.mean().item(),
    }
