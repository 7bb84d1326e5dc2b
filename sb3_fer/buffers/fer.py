"""Focused Experience Replay buffers: SB3 replay buffers whose ``sample()`` draws from the FER window."""

from __future__ import annotations

import math
import warnings
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
import torch as th
from stable_baselines3.common.buffers import DictReplayBuffer, ReplayBuffer
from stable_baselines3.common.type_aliases import DictReplayBufferSamples, ReplayBufferSamples
from stable_baselines3.common.vec_env import VecNormalize

from sb3_fer.buffers.focused_window import (
    DEFAULT_BETA1,
    DEFAULT_D_KL_MID,
    DEFAULT_KL_SMOOTHING,
    DEFAULT_RATIO_BOUNDS,
    FocusedWindow,
    truncated_half_normal_ages,
)
from sb3_fer.buffers.gather import flat_indices, gather_transitions, take_flat, to_tensor
from sb3_fer.buffers.rows import check_not_empty, n_valid_rows, rows_from_ages
from sb3_fer.buffers.sampling import DrawReplayBuffer, Fields, caller_stacklevel, integers
from sb3_fer.validation import check_buffer_arguments, check_int, check_number


class FERReplayBufferSamples(NamedTuple):
    """SB3's ``ReplayBufferSamples`` plus the behaviour policy that collected each transition.

    ``behaviour_mean`` and ``behaviour_log_std`` have shape ``(batch, action_dim)``: the pre-tanh
    Gaussian of the SAC actor at collection time (the paper's ``mu`` and ``sigma``).
    """

    observations: th.Tensor
    actions: th.Tensor
    next_observations: th.Tensor
    dones: th.Tensor
    rewards: th.Tensor
    discounts: th.Tensor | None
    behaviour_mean: th.Tensor
    behaviour_log_std: th.Tensor


if TYPE_CHECKING:
    # To the type checker the mixin is the ReplayBuffer it is mixed into (DictReplayBuffer is one too).
    _BufferBase = ReplayBuffer
else:
    _BufferBase = object


class _FocusedSampling(_BufferBase):
    """What both FER buffers share: the window, its parameters and the FER row draw of ``sample()``.

    Attributes
    ----------
    kls_reported : bool
        Whether whoever samples the buffer reports batch KLs (``report_kl``), without which
        ``d_kl_mid`` (eq. 17) gets no new KL; set by ``sb3_fer.SAC`` before each round of updates and by
        ``report_kl``. False, with ``d_kl_mid`` set, makes the first ``sample()`` warn. Not pickled: a
        buffer saved under one algorithm and loaded by another is told again by its new sampler.
    """

    window: FocusedWindow
    # Class attributes, so that a buffer pickled before they existed loads with them.
    uniform_share: float = 0.0
    kls_reported: bool = False
    _warned_inert_d_kl_mid: bool = False

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state.pop("kls_reported", None)
        state.pop("_warned_inert_d_kl_mid", None)
        return state

    @property
    def beta1(self) -> float:
        """General sizing factor of the window (Section IV-B.1)."""
        return self.window.beta1

    @property
    def sigma(self) -> float:
        """Current standard deviation of the window in rows, ``beta1 * N + beta2``."""
        return self.window.sigma(self._n_valid_rows())

    @property
    def beta2(self) -> float:
        """Current local offset (eq. 17); 0 until a KL is reported."""
        return self.window.beta2(self._n_valid_rows())

    def report_kl(self, batch_kl: float) -> None:
        """Report the mean ``KL(pi_current || pi_old)`` over the last sampled batch (eq. 17)."""
        self.window.report_kl(batch_kl)
        self.kls_reported = True

    def _n_valid_rows(self) -> int:
        return n_valid_rows(self)

    def _draw_ages(self, batch_size: int, n_rows: int, rng: np.random.Generator | None) -> np.ndarray:
        """Ages from the truncated half-normal window (docs/algorithm.md section 2), and with a
        ``uniform_share`` s the last ``floor(s * batch_size + 1/2)`` of them uniform over all rows."""
        self._warn_if_d_kl_mid_is_inert()
        n_uniform = math.floor(self.uniform_share * batch_size + 0.5)
        ages = truncated_half_normal_ages(n_rows, self.window.sigma(n_rows), batch_size - n_uniform, rng)
        if n_uniform == 0:  # no draw at all: the window alone consumes the generator as it always has
            return ages
        return np.concatenate([ages, integers(n_rows, n_uniform, rng)])

    def _warn_if_d_kl_mid_is_inert(self) -> None:
        """Warn once that ``d_kl_mid`` does nothing when the sampler never reports KLs (stock SAC, any TD3)."""
        if self.window.d_kl_mid is None or self.kls_reported or self._warned_inert_d_kl_mid:
            return
        self._warned_inert_d_kl_mid = True
        warnings.warn(
            f"{type(self).__name__} has d_kl_mid={self.window.d_kl_mid!r} but is sampled by an algorithm that "
            "never reports batch KLs (report_kl): eq. 17's local adjustment gets no new KL (beta2 stays at its "
            "last value, 0 if none: sigma = beta1 * N). Only sb3_fer.SAC reports them (not stock SB3, nor "
            "TD3, DDPG or DQN); pass d_kl_mid=None to sample with the window alone.",
            UserWarning,
            stacklevel=caller_stacklevel(),  # the line of the algorithm's train() that called sample()
        )


class FERReplayBuffer(_FocusedSampling, DrawReplayBuffer):
    """Replay buffer sampling from a half-normal window centred on the newest transition.

    Drop-in for SB3's ``ReplayBuffer``: ``SAC("MlpPolicy", env, replay_buffer_class=FERReplayBuffer)``.

    Parameters
    ----------
    buffer_size, observation_space, action_space, device, n_envs, optimize_memory_usage,
    handle_timeout_termination
        As in ``stable_baselines3.common.buffers.ReplayBuffer``.
    beta1 : float
        General sizing factor, ``sigma = beta1 * N + beta2`` (default 1/3, the paper's choice).
    d_kl_mid : float or "auto" or None
        ``D_KL,mid`` of the local adjustment (eq. 17); ``None`` (the default since 0.2.0) turns it
        off; the paper's is 1.0. It only acts when an algorithm reports batch KLs (``sb3_fer.SAC``);
        with stock SB3 algorithms ``beta2`` stays 0.
    ratio_bounds : tuple of float
        Clipping range of ``D_KL,mid / D_KL``.
    kl_smoothing : float
        EMA coefficient applied to reported batch KLs.
    uniform_share : float
        Share of each batch drawn uniformly over all stored rows instead of from the window, in
        ``[0, 1]``: ``floor(uniform_share * batch_size + 1/2)`` rows (default 0, the window alone; 1 is
        uniform replay).
    n_steps, gamma
        n-step returns (``sb3_fer.buffers.gather.FlatGather``); default 1-step.
    """

    def __init__(
        self,
        *args: Any,
        beta1: float = DEFAULT_BETA1,
        d_kl_mid: float | str | None = DEFAULT_D_KL_MID,
        ratio_bounds: tuple[float, float] = DEFAULT_RATIO_BOUNDS,
        kl_smoothing: float = DEFAULT_KL_SMOOTHING,
        uniform_share: float = 0.0,
        **kwargs: Any,
    ) -> None:
        check_buffer_arguments("FERReplayBuffer", args, kwargs)
        self.window = FocusedWindow(beta1, d_kl_mid, ratio_bounds, kl_smoothing)
        self.uniform_share = check_number("uniform_share", uniform_share, 0.0, 1.0)
        super().__init__(*args, **kwargs)
        self.behaviour_mean: np.ndarray | None = None
        self.behaviour_log_std: np.ndarray | None = None

    @property
    def stores_behaviour_policy(self) -> bool:
        return self.behaviour_mean is not None

    def enable_behaviour_policy(self) -> None:
        """Allocate per-transition storage for the behaviour policy's ``(mean, log_std)``."""
        shape = (self.buffer_size, self.n_envs, self.action_dim)
        self.behaviour_mean = np.zeros(shape, dtype=np.float32)
        self.behaviour_log_std = np.zeros(shape, dtype=np.float32)

    def record_behaviour_policy(self, mean: np.ndarray, log_std: np.ndarray) -> None:
        """Store the acting policy for the transition that the next ``add()`` writes.

        Parameters
        ----------
        mean, log_std : np.ndarray
            Shape ``(n_envs, action_dim)``: the actor's pre-tanh Gaussian on the current observation.
        """
        if self.behaviour_mean is None or self.behaviour_log_std is None:
            raise RuntimeError("call enable_behaviour_policy() before record_behaviour_policy()")
        self.behaviour_mean[self.pos] = mean
        self.behaviour_log_std[self.pos] = log_std

    def sample(  # type: ignore[override]
        self, batch_size: int, env: VecNormalize | None = None
    ) -> FERReplayBufferSamples | ReplayBufferSamples:
        """Sample ``batch_size`` transitions from the FER window (docs/algorithm.md section 2).

        Rows are drawn by age from the truncated half-normal window; the env column is drawn
        uniformly and the batch gathered by ``sb3_fer.buffers.gather``, as SB3 does for uniform replay.

        Returns
        -------
        FERReplayBufferSamples or ReplayBufferSamples
            ``FERReplayBufferSamples`` (with the behaviour policy) once ``enable_behaviour_policy()``
            was called, SB3's ``ReplayBufferSamples`` otherwise.
        """
        return super().sample(batch_size, env)

    def _get_samples(  # type: ignore[override]
        self, batch_inds: np.ndarray, env: VecNormalize | None = None
    ) -> FERReplayBufferSamples | ReplayBufferSamples:
        indices = flat_indices(self, batch_inds)
        return self._batch(indices, gather_transitions(self, indices, env))

    def _batch(self, indices: np.ndarray, fields: Fields) -> FERReplayBufferSamples | ReplayBufferSamples:
        """SB3's batch, with the behaviour policy of each transition once it is stored."""
        if self.behaviour_mean is None or self.behaviour_log_std is None:
            return ReplayBufferSamples(*fields)
        return FERReplayBufferSamples(
            *fields,
            behaviour_mean=to_tensor(self, take_flat(self, self.behaviour_mean, indices)),
            behaviour_log_std=to_tensor(self, take_flat(self, self.behaviour_log_std, indices)),
        )


class FERDictReplayBuffer(_FocusedSampling, DictReplayBuffer):
    """``FERReplayBuffer`` for Dict observation spaces (goal-conditioned tasks, HER-style users).

    Same parameters as ``FERReplayBuffer``. SB3's ``DictReplayBuffer`` has no
    ``optimize_memory_usage`` and stores no behaviour policy, so the KL term is not available here.
    """

    def __init__(
        self,
        *args: Any,
        beta1: float = DEFAULT_BETA1,
        d_kl_mid: float | str | None = DEFAULT_D_KL_MID,
        ratio_bounds: tuple[float, float] = DEFAULT_RATIO_BOUNDS,
        kl_smoothing: float = DEFAULT_KL_SMOOTHING,
        uniform_share: float = 0.0,
        n_steps: int = 1,
        **kwargs: Any,
    ) -> None:
        check_buffer_arguments("FERDictReplayBuffer", args, kwargs, dict_space=True)
        if check_int("n_steps", n_steps, 1) > 1:
            raise ValueError(f"n_steps={n_steps}: n-step returns are not supported for Dict observations (nor by SB3)")
        if kwargs.get("optimize_memory_usage") or (len(args) > 5 and args[5]):
            raise ValueError("optimize_memory_usage=True is not supported by FERDictReplayBuffer (nor by SB3's)")
        self.window = FocusedWindow(beta1, d_kl_mid, ratio_bounds, kl_smoothing)
        self.uniform_share = check_number("uniform_share", uniform_share, 0.0, 1.0)
        super().__init__(*args, **kwargs)

    stores_behaviour_policy = False

    def sample(  # type: ignore[override]
        self, batch_size: int, env: VecNormalize | None = None
    ) -> DictReplayBufferSamples:
        """Sample ``batch_size`` transitions from the FER window (docs/algorithm.md section 2).

        Rows are drawn by age from the truncated half-normal window; the env column uniformly and the
        batch gathered by SB3's ``DictReplayBuffer._get_samples``, as for uniform replay.
        """
        batch_size = check_int("batch_size", batch_size, 1)
        # SB3's DictReplayBuffer gathers (it draws the env column, as the array buffers do).
        rows = rows_from_ages(self, self._draw_ages(batch_size, check_not_empty(self), None))
        return self._get_samples(rows, env=env)
