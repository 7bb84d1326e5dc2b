"""The report's per-env comparison with the baseline, against counts and p-values enumerated by hand."""

import itertools

import numpy as np
import pandas as pd
import pytest

from sb3_fer.benchmark import ReportConfig, build_report, schema, write_report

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


def results():
    rows = [
        (env, "sac", buffer, seed, step, 0.0 if step == 0 else level, step / 100)
        for env, buffers in LEVELS.items()
        for buffer, levels in buffers.items()
        for seed, level in enumerate(levels)
        for step in STEPS
    ]
    return pd.DataFrame(rows, columns=list(schema.RESULT_COLUMNS))


def pairs_won(x, y):
    return sum(1.0 if a > b else 0.5 if a == b else 0.0 for a, b in itertools.product(x, y))


def exact_p_above(x, y):
    """Share of all splits of the pooled finals into groups of len(x), len(y) with as many pairs won."""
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


def test_one_row_per_env_and_method_with_a_baseline(table):
    assert sorted(zip(table["env"], table["method"])) == [
        ("EnvA-v0", "sac/cuer"),
        ("EnvA-v0", "sac/lap"),
        ("EnvA-v0", "sac/tgeom"),
        ("EnvB-v0", "sac/cuer"),
    ]
    assert set(table["baseline"]) == {"sac/uniform"}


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
            if len(set(x) | set(y)) == len(x) + len(y):
                assert got["test"] == "exact"
                assert got["p_above"] == pytest.approx(exact_p_above(x, y))
                assert got["p_below"] == pytest.approx(exact_p_above(y, x))
            else:
                assert got["test"] == "normal approximation (ties)"
    lap = table[table["method"] == "sac/lap"].iloc[0]
    # All 9 pairs: 1 of the C(6, 3) = 20 splits, the least p 3 seeds against 3 allow.
    assert (lap["pairs_won"], lap["p_above"]) == (9.0, pytest.approx(0.05))


def test_ties_count_one_half(table):
    tgeom = table[table["method"] == "sac/tgeom"].iloc[0]
    # 4 ties 4 and 7 ties 7 (half each); 4 > 1, 7 > 1, 7 > 4, 11 beats all three.
    assert tgeom["pairs_won"] == 6.0 + 2 * 0.5
    assert 0.0 < tgeom["p_above"] < 0.5 < tgeom["p_below"] < 1.0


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
