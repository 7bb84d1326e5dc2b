"""Recency baselines FER is compared with: ERE (Wang & Ross 2019) and CER (Zhang & Sutton 2017).

Both are drop-in SB3 ``ReplayBuffer`` subclasses that write only the ages they draw
(``sb3_fer.buffers.sampling``): the package's one ``sample()`` turns them into rows, draws the env
column uniformly, gathers and normalises exactly as SB3 does for uniform replay. Ages are counted back
from the newest row (``pos - 1``) with ``rows_from_ages``, so both stay correct after the circular
buffer wraps and never return the invalid row of ``optimize_memory_usage``.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from sb3_fer.buffers.rows import n_valid_rows
from sb3_fer.buffers.sampling import DrawReplayBuffer, integers
from sb3_fer.validation import check_buffer_arguments, check_int, check_number


def ere_window_size(n_transitions: int, k: int, n_updates: int, eta: float, c_min: int) -> int:
    """ERE's window ``c_k = max(int(N * eta ** (k * 1000 / K)), c_min)``, capped at ``N``.

    Parameters
    ----------
    n_transitions : int
        ``N``, the number of transitions that can be sampled.
    k : int
        Index of the update within its cycle, ``1 <= k <= K``.
    n_updates : int
        ``K``, updates per cycle.
    eta : float
        Current ``eta`` in ``(0, 1]``.
    c_min : int
        Smallest window, in transitions.

    Returns
    -------
    int
        The number of most recent transitions to sample from, in ``[0, N]``.
    """
    shrunk = int(n_transitions * eta ** (k * 1000.0 / n_updates))
    return min(max(shrunk, c_min), n_transitions)


def ere_eta(n_added: int, eta0: float, anneal_timesteps: int | None) -> float:
    """``eta`` annealed linearly from ``eta0`` to 1 over ``anneal_timesteps`` transitions, then held at 1.

    ``anneal_timesteps`` of ``None`` or 0 keeps ``eta = eta0``.
    """
    if not anneal_timesteps:
        return eta0
    return eta0 + (1.0 - eta0) * min(n_added / anneal_timesteps, 1.0)


class EREReplayBuffer(DrawReplayBuffer):
    """Emphasizing Recent Experience: the k-th of K updates samples uniformly from the newest ``c_k``.

    ``c_k = min(max(int(N * eta ** (k * 1000 / K)), c_min), N)`` with ``N`` the number of valid
    transitions (``n_valid_rows * n_envs``). Early updates of a cycle see almost the whole buffer,
    late ones only the newest ``c_min`` transitions, which is how ERE emphasises recent data.

    Mapping onto SB3's loop (the authors run all K updates at the end of an episode; SB3 updates after
    every environment step):

    - **K** is ``updates_per_cycle`` (default 1000: one 1000-step MuJoCo episode of single-step updates).
    - **k** counts ``sample()`` calls, i.e. gradient steps for SB3's SAC/TD3/DDPG:
      ``k = (number of earlier sample() calls) % K + 1``, so ``k`` runs ``1, 2, ..., K, 1, 2, ...``,
      the paper's ``1 <= k <= K``. The first call uses ``eta ** (1000 / K)``, the K-th ``eta ** 1000``.
    - **eta** is annealed linearly from ``eta0`` to 1 over the first ``anneal_timesteps`` transitions
      added to the buffer (``n_envs`` per ``add()``, the same unit as SB3's ``num_timesteps``), then
      held at 1. Set ``anneal_timesteps`` to the run's ``total_timesteps`` to anneal over training as
      the paper does; ``None`` or 0 keeps ``eta = eta0``. ``add()`` is overridden only to count them.

    Windows are whole rows of the ``(buffer_size, n_envs)`` layout: the newest ``c_k`` transitions are
    the newest ``ceil(c_k / n_envs)`` rows, ending at row ``pos - 1`` (also after the buffer wraps). Rows
    are drawn uniformly from that window and the env column uniformly by SB3's ``_get_samples``. Every
    random draw uses numpy's global state, so SB3's ``seed`` makes runs reproducible.

    Parameters
    ----------
    buffer_size, observation_space, action_space, device, n_envs, optimize_memory_usage,
    handle_timeout_termination
        As in ``stable_baselines3.common.buffers.ReplayBuffer``.
    eta0 : float
        Initial ``eta`` in ``(0, 1]`` (paper: 0.994).
    c_min : int
        Smallest window in transitions, ``>= 1`` (paper: 5000).
    updates_per_cycle : int
        ``K``, ``>= 1``.
    anneal_timesteps : int or None
        Transitions over which ``eta`` goes from ``eta0`` to 1 (``>= 0``); ``None`` or 0 = no annealing.
    n_steps, gamma
        n-step returns (``sb3_fer.buffers.gather.FlatGather``); default 1-step.
    """

    # sb3-fer's trainer fills this constructor argument with the run's length unless it is given.
    run_length_kwarg: ClassVar[str] = "anneal_timesteps"

    def __init__(
        self,
        *args: Any,
        eta0: float = 0.994,
        c_min: int = 5000,
        updates_per_cycle: int = 1000,
        anneal_timesteps: int | None = 1_000_000,
        **kwargs: Any,
    ) -> None:
        check_buffer_arguments("EREReplayBuffer", args, kwargs)
        self.eta0 = check_number("eta0", eta0, 0.0, 1.0, low_inclusive=False)
        self.c_min = check_int("c_min", c_min, 1)
        self.updates_per_cycle = check_int("updates_per_cycle", updates_per_cycle, 1)
        self.anneal_timesteps = None if anneal_timesteps is None else check_int("anneal_timesteps", anneal_timesteps, 0)
        super().__init__(*args, **kwargs)
        self.n_added = 0  # transitions added so far; drives the eta annealing
        self.n_sampled = 0  # sample() calls so far; k = n_sampled % K + 1
        self.last_window: int | None = None  # c_k of the last sample() call, in transitions

    @property
    def eta(self) -> float:
        """Current ``eta``, from the transitions added so far."""
        return ere_eta(self.n_added, self.eta0, self.anneal_timesteps)

    @property
    def update_index(self) -> int:
        """``k`` (``1..K``) of the next ``sample()`` call."""
        return self.n_sampled % self.updates_per_cycle + 1

    @property
    def current_window(self) -> int:
        """``c_k`` of the next ``sample()`` call, in transitions (0 while the buffer is empty)."""
        n_transitions = n_valid_rows(self) * self.n_envs
        return ere_window_size(n_transitions, self.update_index, self.updates_per_cycle, self.eta, self.c_min)

    @property
    def current_window_rows(self) -> int:
        """The next window in rows, ``ceil(current_window / n_envs)``."""
        return -(-self.current_window // self.n_envs)

    def add(self, *args: Any, **kwargs: Any) -> None:
        super().add(*args, **kwargs)
        self.n_added += self.n_envs

    def _draw_ages(self, batch_size: int, n_rows: int, rng: np.random.Generator | None) -> np.ndarray:
        """Ages uniform over the newest ``c_k`` transitions' rows; advances ``k``."""
        window = self.current_window
        ages = integers(-(-window // self.n_envs), batch_size, rng)
        self.n_sampled += 1
        self.last_window = window
        return ages


class CERReplayBuffer(DrawReplayBuffer):
    """Combined Experience Replay: ``batch_size - 1`` uniform draws plus the newest transition.

    The newest transition is taken from the newest row (``pos - 1``); with ``n_envs > 1`` that row holds
    ``n_envs`` equally new transitions and exactly one of them, with a uniformly drawn env column, is
    included. It is element 0 of the batch; elements ``1..batch_size-1`` are uniform over all valid
    transitions (the newest included), as SB3's ``ReplayBuffer`` draws them. All rows go through one
    ``_get_samples`` call, which draws every env column uniformly, so no fields are concatenated.

    Parameters
    ----------
    buffer_size, observation_space, action_space, device, n_envs, optimize_memory_usage,
    handle_timeout_termination
        As in ``stable_baselines3.common.buffers.ReplayBuffer``.
    n_steps, gamma
        n-step returns (``sb3_fer.buffers.gather.FlatGather``); default 1-step.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        check_buffer_arguments("CERReplayBuffer", args, kwargs)
        super().__init__(*args, **kwargs)

    def _draw_ages(self, batch_size: int, n_rows: int, rng: np.random.Generator | None) -> np.ndarray:
        """Age 0 (element 0) and ``batch_size - 1`` uniform ages."""
        return np.concatenate(([0], integers(n_rows, batch_size - 1, rng)))
