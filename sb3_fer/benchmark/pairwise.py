"""Per-env comparison of each method with its algo's baseline: seed pairs won and one-sided Mann-Whitney tests.

The aggregate P(X > Y) (:mod:`sb3_fer.benchmark.aggregate`) averages over envs; a claim about one env
rests on that env's runs alone. With ``n`` seeds of X against ``m`` of the baseline Y there are
``n m`` seed pairs; X *wins* a pair when its final return is higher (a tie counts one half), and the
count is the Mann-Whitney ``U`` of X. Its one-sided p-values test "X above Y" and "X below Y", exactly:
the share of all ``C(n + m, n)`` ways to split the pooled finals into groups of ``n`` and ``m`` whose
``U`` is at least (at most) the observed one. Without ties that is scipy's exact distribution of
``U``; with ties (returns capped at a maximum) it is the permutation distribution of the tied values,
enumerated, while ``C(n + m, n) <= EXACT_SPLITS_MAX``; beyond that, scipy's normal approximation with
tie and continuity corrections. With 3 seeds against 3, winning all 9 pairs gives ``p = 1 / 20 =
0.05``, the least that design allows; 21 of 25 with 5 against 5 gives ``p = 0.048``.

Invariants
----------
- One row per (env, method) with a final return on both sides, the baseline itself excluded;
  ``pairs_won + pairs_lost = n m`` with ties split evenly, and ``P = pairs_won / (n m)``.
- ``p_above`` and ``p_below`` come from the same test, so with an exact one they sum to
  ``1 + P(U = u)``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pandas as pd
from scipy import stats

COLUMNS = ("env", "method", "baseline", "n", "m", "pairs_won", "pairs", "P", "p_above", "p_below", "test")


# Splits enumerated for an exact test with ties: 10 seeds against 10 (184,756) still are.
EXACT_SPLITS_MAX = 200_000


def pairs_won(x: np.ndarray, y: np.ndarray) -> float:
    """Pairs ``(x_i, y_j)`` with ``x_i > y_j``, ties one half: the Mann-Whitney ``U`` of ``x``.

    Compares values directly rather than their differences, so infinities (a run that never reached
    a threshold) tie with each other.
    """
    x, y = np.asarray(x, dtype=float)[:, None], np.asarray(y, dtype=float)[None, :]
    return float((x > y).sum() + 0.5 * (x == y).sum())


def _test(x: np.ndarray, y: np.ndarray) -> tuple[str, object]:
    """The test's name in the table and scipy's ``method`` for it."""
    if np.unique(np.concatenate([x, y])).size == x.size + y.size:
        return "exact", "exact"
    if math.comb(x.size + y.size, x.size) <= EXACT_SPLITS_MAX:
        return "exact (ties)", stats.PermutationMethod(n_resamples=np.inf)
    return "normal approximation (ties)", "asymptotic"


def pairwise_table(runs: pd.DataFrame, methods: Sequence[str], baseline: str) -> pd.DataFrame:
    """Seed pairs won and one-sided Mann-Whitney p-values of every method against its algo's baseline, per env.

    Parameters
    ----------
    runs : pd.DataFrame
        One row per run with ``env``, ``method`` (``algo/buffer``) and ``final``; runs with a ``nan``
        final (an env without a common grid) are left out.
    methods : sequence of str
        Methods in report order.
    baseline : str
        Buffer name of the baseline within each algo.

    Returns
    -------
    pd.DataFrame
        Columns :data:`COLUMNS`; empty when no method has a baseline to compare with.
    """
    rows = []
    scored = runs[runs["final"].notna()]
    for env in sorted(scored["env"].unique()):
        env_runs = scored[scored["env"] == env]
        finals = {method: env_runs.loc[env_runs["method"] == method, "final"].to_numpy() for method in methods}
        for method in methods:
            base = f"{method.split('/', 1)[0]}/{baseline}"
            x, y = finals[method], finals.get(base, np.empty(0))
            if method == base or not x.size or not y.size:
                continue
            name, scipy_method = _test(x, y)
            above = stats.mannwhitneyu(x, y, alternative="greater", method=scipy_method)
            below = stats.mannwhitneyu(x, y, alternative="less", method=scipy_method)
            won = pairs_won(x, y)
            rows.append(
                {"env": env, "method": method, "baseline": base, "n": x.size, "m": y.size}
                | {"pairs_won": won, "pairs": x.size * y.size, "P": won / (x.size * y.size)}
                | {"p_above": float(above.pvalue), "p_below": float(below.pvalue), "test": name}
            )
    return pd.DataFrame(rows, columns=list(COLUMNS))
