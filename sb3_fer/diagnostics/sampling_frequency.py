"""Overall sampling frequency (paper Section III-A, eq. 13, Figures 2 and 4).

A buffer of ``n_rows`` rows is filled one row at a time; after each insertion one batch is drawn.
``simulate_draw_counts`` returns how often each row was drawn in total, for any ``AgeSampler`` of
``sb3_fer.diagnostics.age_samplers``.
"""

from __future__ import annotations

import numpy as np

from sb3_fer.diagnostics.age_samplers import AgeSampler


def simulate_draw_counts(
    sampler: AgeSampler, n_rows: int, batch_size: int = 32, seed: int = 0, chunk: int = 2048
) -> np.ndarray:
    """Per-row draw counts after filling ``n_rows`` rows with one batch drawn per insertion.

    Parameters
    ----------
    sampler : AgeSampler
        Draws ages given the number of filled rows.
    n_rows : int
        Final number of rows ``N``.
    batch_size : int
        Draws per insertion ``b``.
    seed : int
        Seed of the generator passed to ``sampler``.
    chunk : int
        Insertions whose draws are accumulated together (memory/speed trade-off only).

    Returns
    -------
    np.ndarray
        Shape ``(n_rows,)``, int64; index 0 is the oldest row (inserted first), as in the paper's plots.
    """
    if n_rows < 1 or batch_size < 1:
        raise ValueError(f"n_rows and batch_size must be >= 1, got n_rows={n_rows}, batch_size={batch_size}")
    rng = np.random.default_rng(seed)
    counts = np.zeros(n_rows, dtype=np.int64)
    for start in range(1, n_rows + 1, chunk):
        stop = min(start + chunk, n_rows + 1)
        # After inserting row n_filled - 1 (0-based), age a is row n_filled - 1 - a.
        rows = [n_filled - 1 - sampler(n_filled, batch_size, rng) for n_filled in range(start, stop)]
        counts += np.bincount(np.concatenate(rows), minlength=n_rows)
    return counts


def uniform_expected_counts(n_rows: int, batch_size: int) -> np.ndarray:
    """Exact expectation of eq. 13 for uniform sampling: ``f(m) = b * sum_{j=m}^{N} 1/j`` (1-based ``m``)."""
    harmonic_tail = np.cumsum(1.0 / np.arange(n_rows, 0, -1))[::-1]
    return batch_size * harmonic_tail


def imbalance(counts: np.ndarray, fraction: float = 0.1) -> dict[str, float]:
    """Old-vs-new imbalance: mean draws of the oldest ``fraction`` over the newest and the middle ones."""
    n_rows = len(counts)
    width = max(int(n_rows * fraction), 1)
    middle = (n_rows - width) // 2
    oldest = counts[:width].mean()
    newest = counts[-width:].mean()
    mid = counts[middle : middle + width].mean()
    return {"oldest/newest": float(oldest / newest), "oldest/middle": float(oldest / mid)}
