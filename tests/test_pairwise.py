"""The report's per-env comparison with the baseline, against counts and p-values enumerated by hand."""

import itertools

import numpy as np
import pandas as pd
import pytest

from sb3_fer.benchmark import ReportConfig, build_report, pairwise, schema, write_report
from sb3_fer.benchmark.pairwise import pairwise_table

STEPS = (0, 1000, 2000, 3000)
# Flat curves after step 0, so a run's final return is its level. EnvB has no lap runs.
LEVELS = {
    "EnvA-v0": {
        "uniform": [1.0, 4.0, 7.0],
        "lap": [8.0, 9.0, 10.0],
        "cuer": [2.0, 5.0, 6.0],
        "tgeom": [4.0, 7.0, 11.0],
    },
    "EnvB-v0": {"uniform": [3.0, 1.0], "cuer": [0.5, 2.0, 4.0]},
}


# A second algo whose baseline must be its own uniform: td3/lap is above sac/uniform but below td3/uniform.
TD3_LEVELS = {"uniform": [20.0, 21.0, 22.0], "lap": [10.0, 11.0, 12.0]}


def results():
    levels = [("sac", env, buffers) for env, buffers in LEVELS.items()] + [("td3", "EnvA-v0", TD3_LEVELS)]
    rows = [
        (env, algo, buffer, seed, step, 0.0 if step == 0 else level, step / 100)
        for algo, env, buffers in levels
        for buffer, values in buffers.items()
        for seed, level in enumerate(values)
        for step in STEPS
    ]
    return pd.DataFrame(rows, columns=list(schema.RESULT_COLUMNS))


def pairs_won(x, y):
    return sum(1.0 if a > b else 0.5 if a == b else 0.0 for a, b in itertools.product(x, y))


def exact_p_above(x, y):
    """Share of all splits of the pooled finals into groups of len(x), len(y) with at least as many pairs won."""
    pooled, observed = list(x) + list(y), pairs_won(x, y)
    splits = list(itertools.combinations(range(len(pooled)), len(x)))
    hits = 0
    for chosen in splits:
        xs = [pooled[i] for i in chosen]
        ys = [pooled[i] for i in range(len(pooled)) if i not in chosen]
        hits += pairs_won(xs, ys) >= observed
    return hits / len(splits)


@pytest.fixture(scope="module")
def table():
    return build_report(results(), ReportConfig(n_resamples=200)).pairwise


def test_one_row_per_env_and_method_with_its_algos_baseline(table):
    assert sorted(zip(table["env"], table["method"], table["baseline"])) == [
        ("EnvA-v0", "sac/cuer", "sac/uniform"),
        ("EnvA-v0", "sac/lap", "sac/uniform"),
        ("EnvA-v0", "sac/tgeom", "sac/uniform"),
        ("EnvA-v0", "td3/lap", "td3/uniform"),
        ("EnvB-v0", "sac/cuer", "sac/uniform"),
    ]
    td3 = table[table["method"] == "td3/lap"].iloc[0]
    assert (td3["pairs_won"], td3["p_above"], td3["p_below"]) == (0.0, 1.0, pytest.approx(0.05))


def test_pairs_won_and_exact_p_values_match_enumeration(table):
    for env, buffers in LEVELS.items():
        y = buffers["uniform"]
        for buffer, x in buffers.items():
            if buffer == "uniform":
                continue
            got = table[(table["env"] == env) & (table["method"] == f"sac/{buffer}")].iloc[0]
            assert (got["n"], got["m"], got["pairs"]) == (len(x), len(y), len(x) * len(y))
            assert got["pairs_won"] == pairs_won(x, y)
            assert got["P"] == pytest.approx(pairs_won(x, y) / (len(x) * len(y)))
            ties = len(set(x) | set(y)) < len(x) + len(y)
            assert got["test"] == ("exact (ties)" if ties else "exact")
            assert got["p_above"] == pytest.approx(exact_p_above(x, y))
            assert got["p_below"] == pytest.approx(exact_p_above(y, x))
    lap = table[table["method"] == "sac/lap"].iloc[0]
    # All 9 pairs: 1 of the C(6, 3) = 20 splits, the least p 3 seeds against 3 allow.
    assert (lap["pairs_won"], lap["p_above"]) == (9.0, pytest.approx(0.05))


def test_pairs_won_counts_ties_and_never_reached_thresholds_one_half():
    rng = np.random.default_rng(0)
    for _ in range(20):
        x, y = rng.integers(0, 4, size=rng.integers(1, 6)), rng.integers(0, 4, size=rng.integers(1, 6))
        assert pairwise.pairs_won(x, y) == pairs_won(x, y)
    # Steps to a threshold, negated: two runs that never reach it (inf) tie; reaching it beats never.
    never = float("inf")
    assert pairwise.pairs_won(-np.array([never, 3000.0]), -np.array([never, 5000.0])) == 0.5 + 0.0 + 1.0 + 1.0


def test_ties_count_one_half_and_keep_the_test_exact(table):
    tgeom = table[table["method"] == "sac/tgeom"].iloc[0]
    # 4 ties 4 and 7 ties 7 (half each); 4 > 1, 7 > 1, 7 > 4, 11 beats all three.
    assert tgeom["pairs_won"] == 6.0 + 2 * 0.5
    # A capped return: every seed of X at the cap beats Y in all 9 pairs, and p is no smaller than
    # without ties (1 / 20), which a normal approximation would undercut (0.032).
    capped = pd.DataFrame(
        {"env": "E", "method": ["sac/uniform"] * 3 + ["sac/lap"] * 3, "final": [200.0, 300.0, 400.0] + [500.0] * 3}
    )
    row = pairwise_table(capped, ["sac/uniform", "sac/lap"], "uniform").iloc[0]
    assert (row["test"], row["pairs_won"], row["p_above"]) == ("exact (ties)", 9.0, pytest.approx(0.05))


def test_written_as_csv_and_markdown(tmp_path):
    directory = tmp_path / "bench"
    directory.mkdir()
    results().to_csv(directory / "results.csv", index=False)
    markdown, report = write_report([directory], tmp_path / "out", ReportConfig(n_resamples=200))
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "out" / "pairwise.csv"), report.pairwise, check_dtype=False)
    assert "## Per-env comparison with uniform (final return)" in markdown
    assert "| EnvA-v0 | sac/lap | 9 / 9 | 1.000 | 0.050 | 1.000 | exact |" in markdown


def test_baseline_other_than_uniform():
    table = build_report(results(), ReportConfig(n_resamples=200, baseline="cuer", require_baseline=True)).pairwise
    uniform = table[(table["env"] == "EnvB-v0") & (table["method"] == "sac/uniform")].iloc[0]
    assert uniform["baseline"] == "sac/cuer"
    assert uniform["pairs_won"] == pairs_won([3.0, 1.0], [0.5, 2.0, 4.0]) == 3.0
    assert np.isclose(uniform["p_above"], exact_p_above([3.0, 1.0], [0.5, 2.0, 4.0]))
    assert np.isclose(uniform["p_below"], exact_p_above([0.5, 2.0, 4.0], [3.0, 1.0]))
