"""n-step returns at sample time, for every buffer of the package (as SB3's ``NStepReplayBuffer``).

Invariants
----------
- A window starts at the sampled transition (flat index ``row * n_envs + env``) and runs forward in
  time over the same env column: rows ``row, row + 1, ...`` (mod ``buffer_size``), at most ``n_steps``.
- It stops, inclusively, at the first transition that is done or timed out, and at the newest stored
  row (``pos - 1``): past it lie unwritten rows or the oldest transitions of a wrapped buffer.
- ``return = sum_k gamma^k r_k`` over the window, ``discount = gamma^len`` for the bootstrap, and the
  next observation and done flag are those of the window's last transition, ``done * (1 - timeout)``:
  a window cut by a timeout or by the newest row bootstraps, one ended by a true terminal does not.
- Nothing extra is stored: the windows are read from SB3's own arrays, vectorised over the batch.
  ``optimize_memory_usage`` (whose next observations live in the following row) is not supported.
"""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.vec_env import VecNormalize


def n_step_windows(
    buffer: ReplayBuffer, indices: np.ndarray, n_steps: int, gamma: float, env: VecNormalize | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The n-step windows that start at the flat ``indices``.

    Parameters
    ----------
    buffer : ReplayBuffer
        An SB3 replay buffer; its ``rewards``, ``dones`` and ``timeouts`` are read.
    indices : np.ndarray
        Shape ``(batch,)``, flat indices ``row * n_envs + env`` of valid transitions.
    n_steps : int
        Longest window.
    gamma : float
        Discount factor.
    env : VecNormalize, optional
        Normalises the rewards, as SB3 does at sample time.

    Returns
    -------
    last : np.ndarray
        Shape ``(batch,)``, int64: flat index of each window's last transition.
    returns : np.ndarray
        Shape ``(batch, 1)``, float32: discounted reward sums.
    discounts : np.ndarray
        Shape ``(batch, 1)``, float32: ``gamma ** window_length``.
    """
    n_envs, size = buffer.n_envs, buffer.buffer_size
    rows, envs = np.divmod(indices, n_envs)
    offsets = np.arange(n_steps)
    window_rows = (rows[:, None] + offsets) % size  # (batch, n_steps)
    window = window_rows * n_envs + envs[:, None]
    ends = buffer.dones.reshape(-1)[window] > 0
    ends |= buffer.timeouts.reshape(-1)[window] > 0
    ends |= window_rows == (buffer.pos - 1) % size
    length = np.where(ends.any(axis=1), ends.argmax(axis=1), n_steps - 1) + 1
    mask = offsets < length[:, None]
    rewards = buffer._normalize_reward(buffer.rewards.reshape(-1)[window], env)
    powers = np.float32(gamma) ** offsets.astype(np.float32)
    returns = (rewards * powers * mask).sum(axis=1, keepdims=True, dtype=np.float32)
    discounts = (np.float32(gamma) ** length.astype(np.float32)).reshape(-1, 1)
    return window[np.arange(len(indices)), length - 1], returns, discounts
