"""Row bookkeeping shared by the recency samplers: how many rows are valid and which row has which age.

SB3 stores transitions as ``(buffer_size, n_envs)`` arrays filled circularly at ``pos``. A *row* is one
time index (``n_envs`` transitions). The newest row is ``pos - 1`` (mod ``buffer_size``). With
``optimize_memory_usage`` the row at ``pos`` of a full buffer is invalid (its observation was
overwritten by the newest ``next_obs``), so it is never counted nor returned.
"""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.buffers import BaseBuffer


def n_valid_rows(buffer: BaseBuffer) -> int:
    """Number of rows that can be sampled (``N`` of docs/algorithm.md section 2)."""
    if not buffer.full:
        return buffer.pos
    return buffer.buffer_size - 1 if getattr(buffer, "optimize_memory_usage", False) else buffer.buffer_size


def rows_from_ages(buffer: BaseBuffer, ages: np.ndarray) -> np.ndarray:
    """Row indices of the given ages (0 = newest), correct after the circular buffer wraps.

    Parameters
    ----------
    ages : np.ndarray
        Integer ages in ``[0, n_valid_rows(buffer))``, any shape.

    Returns
    -------
    np.ndarray
        Row indices, same shape as ``ages``.
    """
    rows = np.subtract(buffer.pos - 1, ages)
    if buffer.full:
        np.remainder(rows, buffer.buffer_size, out=rows)
    return rows


def check_not_empty(buffer: BaseBuffer) -> int:
    """Return ``n_valid_rows(buffer)``, raising a clear error when nothing can be sampled."""
    n_rows = n_valid_rows(buffer)
    if n_rows == 0:
        raise ValueError(f"{type(buffer).__name__}: buffer is empty, add transitions before calling sample()")
    return n_rows
