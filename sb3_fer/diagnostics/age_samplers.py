"""Age samplers: every registered buffer's draw as a function of how many rows are filled.

An ``AgeSampler`` is ``(n_filled, batch_size, rng) -> ages`` with ages in ``[0, n_filled)``, 0 being the
newest row: what a buffer's ``sample()`` draws for one batch after ``n_filled`` single-env insertions.
``sb3_fer.diagnostics.sampling_frequency`` simulates them.

:func:`buffer_age_sampler` makes one of any registered buffer from the buffer itself: a buffer of
``capacity`` rows with 1-dim observations, one row added per call, drawing by its own hook
(``sb3_fer.buffers.sampling``: ``_draw_ages`` for a row sampler, ``_draw`` for a sum tree) fed by
``rng`` instead of numpy's global state. Whatever a draw changes in the buffer (ERE's update counter,
CUER's decay) it changes here too, so a new buffer needs nothing in this module. Only the feedback of
PER and LAP is a model: there is no critic, so their ``update_priorities`` is fed i.i.d. TD errors.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer

from sb3_fer.buffers import get_buffer_class
from sb3_fer.buffers.sampling import DrawReplayBuffer
from sb3_fer.validation import check_int, check_number

AgeSampler = Callable[[int, int, np.random.Generator], np.ndarray]

_BOX = spaces.Box(-1.0, 1.0, (1,), np.float32)


def uniform_age_sampler(n_filled: int, batch_size: int, rng: np.random.Generator) -> np.ndarray:
    """SB3's uniform replay (the ``uniform`` buffer is SB3's own ``ReplayBuffer``, which has no hook)."""
    return rng.integers(0, n_filled, size=batch_size)


def buffer_age_sampler(name: str, capacity: int = 100_000, td_scale: float = 1.0, **buffer_kwargs: Any) -> AgeSampler:
    """The registered buffer ``name`` itself as an age sampler, over a run that fills ``capacity`` rows.

    Stateful, as the buffer: call it with ``n_filled`` = 1, 2, ... once each, as ``simulate_draw_counts``
    does; pass the simulated ``N`` as ``capacity``. A buffer whose schedule follows the run's length
    (``run_length_kwarg``: ERE anneals ``eta``) is given ``capacity`` as that length.

    Parameters
    ----------
    name : str
        A registered buffer (``sb3_fer.buffers.buffer_names()``).
    capacity : int
        ``buffer_size`` of the buffer, the simulated ``N``.
    td_scale : float
        Buffers fed back TD errors (PER, LAP) get ``|delta| ~ Exponential(td_scale)``, i.i.d. whatever
        the transition. A model, not a measurement: real TD errors shrink as the critic learns and
        differ by transition. What it isolates is the insertion rule: a new transition enters at
        ``max_priority`` and keeps it until its first draw.
    **buffer_kwargs
        The buffer's own arguments (``beta1`` for FER, ``c_min`` for ERE, ...).
    """
    capacity = check_int("capacity", capacity, 1)
    td_scale = check_number("td_scale", td_scale, 0.0, low_inclusive=False)
    buffer_class = get_buffer_class(name)
    if buffer_class is ReplayBuffer and not buffer_kwargs:
        return uniform_age_sampler
    if not issubclass(buffer_class, DrawReplayBuffer):
        raise ValueError(f"buffer {name!r} ({buffer_class.__name__}) has no draw hook (sb3_fer.buffers.sampling)")
    run_length = getattr(buffer_class, "run_length_kwarg", None)
    if run_length is not None:
        buffer_kwargs.setdefault(run_length, capacity)
    buffer = buffer_class(capacity, _BOX, _BOX, device="cpu", **buffer_kwargs)
    feeds_back = hasattr(buffer, "update_priorities")
    if feeds_back:
        buffer.priorities_fed_back = True  # type: ignore[attr-defined]
    row = np.zeros((1, 1), dtype=np.float32)

    def sample(n_filled: int, batch_size: int, rng: np.random.Generator) -> np.ndarray:
        if n_filled != buffer.pos + 1 or buffer.full:
            raise ValueError(f"a buffer's age sampler takes n_filled = 1, 2, ... <= {capacity}; got {n_filled}")
        buffer.add(row, row, row, np.zeros(1), np.zeros(1), [{}])
        if buffer.draws_ages():
            return buffer._draw_ages(batch_size, n_filled, rng)
        leaves = buffer._draw(batch_size, n_filled, rng)
        if feeds_back:
            buffer.update_priorities(buffer.ids_of(leaves), rng.exponential(td_scale, batch_size))  # type: ignore[attr-defined]
        return n_filled - 1 - leaves

    return sample
