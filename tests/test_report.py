"""``sb3-fer report`` on synthetic results whose answers are known in closed form."""

import dataclasses
import itertools
import json
import math
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from sb3_fer.benchmark import ReportConfig, build_report, load_results, plot_env_curves, schema, write_report
from sb3_fer.benchmark import efficiency as eff
from sb3_fer.benchmark import statistics as st
from sb3_fer.benchmark.results_dir import ResultsDir
from sb3_fer.cli.main import main

COLUMNS = list(schema.RESULT_COLUMNS)
STEPS = np.arange(0, 10_001, 1000)
# env -> (fer plateau B, seed spread delta, seed offsets); uniform plateaus at A = 0.9 B.
ENVS = {"EnvA-v0": (100.0, 1.0, [-2, -1, 0, 1, 2]), "EnvB-v0": (1000.0, 15.0, [-3, -1, 0, 1, 3])}
FAST = {"n_resamples": 2000}


def synthetic(steps=STEPS, seeds=range(5)):
    """uniform: A min(t/8000, 1) + offset; fer: B min(t/4000, 1) + offset (fer reaches 0.8 B exactly 2x sooner)."""
    rows = []
    for env, (plateau, delta, offsets) in ENVS.items():
        for seed in seeds:
            offset = offsets[seed] * delta
            for t in steps:
                rows.append((env, "sac", "uniform", seed, t, 0.9 * plateau * min(t / 8000, 1) + offset, t / 100))
                rows.append((env, "sac", "fer", seed, t, plateau * min(t / 4000, 1) + offset, t / 100))
    return pd.DataFrame(rows, columns=COLUMNS)


def write(directory, frame):
    directory.mkdir(parents=True, exist_ok=True)
    frame.to_csv(directory / "results.csv", index=False)
    return directory


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    results, notes = load_results([write(tmp_path_factory.mktemp("bench"), synthetic())])
    return build_report(results, ReportConfig(**FAST), notes)


def row(frame, **where):
    mask = np.logical_and.reduce([frame[key] == value for key, value in where.items()])
    assert mask.sum() == 1, where
    return frame[mask].iloc[0]


def test_final_auc_and_threshold_match_closed_form(report):
    for env, (plateau, delta, offsets) in ENVS.items():
        offsets = np.array(offsets) * delta
        uniform_plateau = 0.9 * plateau
        # Final = mean of the evals at steps 8000, 9000, 10000: every curve is flat there.
        for method, level, auc in (
            ("sac/uniform", uniform_plateau, 0.6 * uniform_plateau),
            ("sac/fer", plateau, 0.8 * plateau),
        ):
            final = row(report.final, env=env, method=method)
            assert final["n"] == 5
            assert final["mean"] == pytest.approx(level)
            assert final["low"] < level < final["high"]
            assert level + offsets.min() <= final["low"] and final["high"] <= level + offsets.max()
            runs = report.runs[(report.runs["env"] == env) & (report.runs["method"] == method)].sort_values("seed")
            np.testing.assert_allclose(runs["final"], level + offsets)
            np.testing.assert_allclose(runs["last_step"], 10_000)
            # Ramp to the plateau then flat: area / span = (T/2 + (10000 - T)) / 10000 of the plateau.
            np.testing.assert_allclose(runs["auc"], auc + offsets)
            assert row(report.efficiency, env=env, method=method)["auc"] == pytest.approx(auc)
        uniform = row(report.efficiency, env=env, method="sac/uniform")
        fer = row(report.efficiency, env=env, method="sac/fer")
        assert fer["threshold"] == pytest.approx(0.8 * plateau)
        assert (uniform["steps_to_threshold"], fer["steps_to_threshold"]) == (8000, 4000)
        assert uniform["speed_up_relation"] == "baseline"
        assert (fer["speed_up"], fer["speed_up_relation"]) == (2.0, "=")


def test_versus_baseline_joins_pairs_won_and_the_auc_ratio(report):
    table = report.versus_baseline()
    assert set(table["method"]) == {"sac/fer"}  # the baseline is not compared with itself
    for env, (plateau, delta, offsets) in ENVS.items():
        fer = row(table, env=env, method="sac/fer")
        # FER's finals plateau + offsets against 0.9 plateau + offsets: pairs counted by hand.
        finals = plateau + np.array(offsets) * delta, 0.9 * plateau + np.array(offsets) * delta
        won = sum((a > b) + 0.5 * (a == b) for a, b in itertools.product(*finals))
        assert (fer["pairs_won"], fer["pairs"]) == (won, 25)
        assert fer["auc_ratio"] == pytest.approx((0.8 * plateau) / (0.6 * 0.9 * plateau))
        assert fer["baseline_auc"] == pytest.approx(0.6 * 0.9 * plateau)


def test_aggregates_match_independent_numpy(report):
    scores = {}
    for env, (plateau, delta, offsets) in ENVS.items():
        finals = {
            "sac/uniform": 0.9 * plateau + np.array(offsets) * delta,
            "sac/fer": plateau + np.array(offsets) * delta,
        }
        low, high = min(map(np.min, finals.values())), max(map(np.max, finals.values()))
        norm = row(report.normalization, env=env)
        assert (norm["low"], norm["high"]) == pytest.approx((low, high))
        for method, values in finals.items():
            scores.setdefault(method, []).append((values - low) / (high - low))
    assert report.aggregate_envs == {"sac": list(ENVS)}
    for method, per_env in scores.items():
        pooled = np.sort(np.concatenate(per_env))
        cut = int(0.25 * pooled.size)
        aggregate = row(report.aggregate, method=method)
        assert aggregate["iqm"] == pytest.approx(pooled[cut:-cut].mean())
        assert aggregate["iqm_low"] < aggregate["iqm"] < aggregate["iqm_high"]
    fer = row(report.aggregate, method="sac/fer")
    # Every fer run beats every uniform run on both envs.
    assert (fer["poi"], fer["poi_low"], fer["poi_high"]) == (1.0, 1.0, 1.0)
    assert math.isnan(row(report.aggregate, method="sac/uniform")["poi"])
    from rliable import metrics as rliable_metrics  # a development requirement: the cross-check must not skip

    matrix = np.stack(scores["sac/fer"], axis=1)  # runs x tasks
    assert fer["iqm"] == pytest.approx(rliable_metrics.aggregate_iqm(matrix))
    assert rliable_metrics.probability_of_improvement(matrix, np.stack(scores["sac/uniform"], axis=1)) == 1.0


def resample(rng, sample, reps):
    """``reps`` bootstrap resamples of a 1-D sample, shape ``(reps, n)``, drawn with numpy only."""
    return sample[rng.integers(0, sample.size, size=(reps, sample.size))]


def test_bootstrap_intervals_agree_with_numpy_resampling():
    rng = np.random.default_rng(1)
    strata = [rng.normal(size=5), rng.normal(1.0, 2.0, size=8)]
    reps = 20_000
    # Stratified: resample seeds within each stratum, pool, 25% trimmed mean (sort, drop 3 of 13 each end).
    pooled = np.sort(np.concatenate([resample(rng, s, reps) for s in strata], axis=1), axis=1)
    replicates = pooled[:, 3:-3].mean(axis=1)
    estimate = st.iqm_estimate(strata, n_resamples=reps, seed=3)
    np.testing.assert_allclose([estimate.low, estimate.high], np.percentile(replicates, [2.5, 97.5]), atol=0.05)
    assert estimate == st.iqm_estimate(strata, n_resamples=reps, seed=3)
    x, y = strata[0] + 0.5, strata[0]
    mean = st.mean_estimate(x, n_resamples=reps)
    np.testing.assert_allclose(
        [mean.low, mean.high], np.percentile(resample(rng, x, reps).mean(axis=1), [2.5, 97.5]), atol=0.05
    )
    a, b = resample(rng, x, reps)[:, :, None], resample(rng, y, reps)[:, None, :]
    poi = (a > b).mean(axis=(1, 2)) + 0.5 * (a == b).mean(axis=(1, 2))
    improvement = st.improvement_estimate([x], [y], n_resamples=reps)
    assert improvement.value == pytest.approx(np.mean(x[:, None] > y[None, :]))
    np.testing.assert_allclose([improvement.low, improvement.high], np.percentile(poi, [2.5, 97.5]), atol=0.05)
    single = st.mean_estimate(np.array([3.0]))
    assert single.value == 3.0 and math.isnan(single.low) and math.isnan(single.high)


def test_collapse_flags_follow_the_written_rule():
    """Each run's flags against final < peak - 0.2 (peak - first) and peak - first <= 1% of (max - min).

    final = mean of the last 3 evaluations, peak = best mean of 3 consecutive ones."""
    curves = np.array(
        [
            [0.0, 100.0, 100.0, 100.0, 79.7, 80.0, 80.0],  # peak 100, floor 80, final 79.9: collapsed
            [0.0, 100.0, 100.0, 100.0, 80.0, 80.0, 80.0],  # final 80 = the floor: kept
            [0.0, 100.0, 100.0, 100.0, 30.0, 30.0, 30.0],  # final 30: collapsed
            # Ant-like: the untrained 980 is the peak (980.33), a 0.05% rise on a range of 980.5: no gain.
            [980.0, 980.5, 980.5, 0.0, 300.0, 300.0, 300.0],
            # Pendulum-like: peak -100, first -1300: the floor is -340, so a final -400 collapsed.
            [-1300.0, -100.0, -100.0, -100.0, -400.0, -400.0, -400.0],
        ]
    )
    collapsed, no_gain = eff.collapse_flags(curves)
    assert collapsed.tolist() == [True, False, True, False, True]
    assert no_gain.tolist() == [False, False, False, True, False]
    # f = 0.5 moves the first floor to 50: 79.9 is kept, 30 is not.
    assert eff.collapse_flags(curves, fraction=0.5)[0].tolist() == [False, False, True, False, False]


def test_a_run_still_rising_is_not_collapsed():
    """Issue #24: 17.6 -> 33.9 -> 59.7 has a final 37.1 below 59.7 - 0.2 (59.7 - 17.6) = 51.3, the old rule's
    floor against its single best evaluation. Its only 3-evaluation window is both its final and its peak."""
    collapsed, no_gain = eff.collapse_flags(np.array([[17.6, 33.9, 59.7]]))
    assert collapsed.tolist() == [False] and no_gain.tolist() == [False]
    # Longer curves that rise to the end, each flagged by the old rule: doubling every evaluation, 1 -> 512
    # (final 298.7 < 512 - 0.2 x 511 = 409.8), and a noisy straight climb 0, 10, ..., 70, 65, 75, 115
    # (final 85 < 115 - 0.2 x 115 = 92). Each one's last window is its best.
    doubling = 2.0 ** np.arange(10)
    noisy = np.array([0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 65.0, 75.0, 115.0])
    assert not eff.collapse_flags(doubling[None, :])[0][0]
    assert not eff.collapse_flags(noisy[None, :])[0][0]
    # The curve through the report, 3 seeds: none collapsed.
    rows = [
        ("EnvR-v0", "sac", "uniform", seed, step, value + seed, 0.0)
        for seed in range(3)
        for step, value in zip(range(0, 2001, 1000), [17.6, 33.9, 59.7], strict=True)
    ]
    final = row(build_report(pd.DataFrame(rows, columns=COLUMNS), ReportConfig(**FAST)).final, method="sac/uniform")
    assert (final.collapsed, final.no_gain) == (0, 0)


def test_a_run_that_peaks_and_falls_back_is_still_collapsed():
    """0 -> 100 in steps of 10, then 90, 70, 55, 45, 40: peak (90 + 100 + 90) / 3 = 93.3, floor 74.7, final 46.7.

    The same run cut at its peak (0 -> 100) is still rising and is not flagged."""
    peaked = np.concatenate([np.linspace(0.0, 100.0, 11), [90.0, 70.0, 55.0, 45.0, 40.0]])
    assert eff.window_means(peaked, 3).max() == pytest.approx(280.0 / 3)
    collapsed, no_gain = eff.collapse_flags(peaked[None, :])
    assert collapsed.tolist() == [True] and no_gain.tolist() == [False]
    assert not eff.collapse_flags(peaked[None, :11])[0][0]
    # One high evaluation on a plateau: 0, 50, 60, 90, 60, 70, 70, 70. The old rule, against the single 90,
    # flagged it (final 70 < 72); its best window (90 + 60 + 70) / 3 = 73.3 sets a floor of 58.7.
    assert not eff.collapse_flags(np.array([[0.0, 50.0, 60.0, 90.0, 60.0, 70.0, 70.0, 70.0]]))[0][0]


def test_window_means_are_the_final_return_and_the_peak():
    means = eff.window_means(np.array([[1.0, 2.0, 6.0, 3.0], [0.0, 0.0, 3.0, 3.0]]), 3)
    np.testing.assert_allclose(means, [[3.0, 11.0 / 3], [1.0, 2.0]])
    # Fewer evaluations than the window: one mean of all of them, as the final return is then.
    np.testing.assert_allclose(eff.window_means(np.array([[1.0, 3.0]]), 3), [[2.0]])
    with pytest.raises(ValueError, match="window must be >= 1"):
        eff.window_means(np.array([[1.0]]), 0)


def test_threshold_and_speed_up_definitions():
    assert eff.default_threshold(200.0) == pytest.approx(160.0)
    assert eff.default_threshold(-200.0) == pytest.approx(-240.0)  # below the best, so reachable
    assert eff.first_step_reaching(np.array([0, 10, 20]), np.array([1.0, 5.0, 9.0]), 5.0) == 10
    assert eff.first_step_reaching(np.array([0, 10]), np.array([1.0, 2.0]), 5.0) is None
    # Starting above the threshold (the untrained policy) does not count: from the first value below it.
    assert eff.first_step_reaching(np.array([0, 10, 20, 30]), np.array([9.0, 6.0, 1.0, 5.0]), 5.0) == 30
    assert eff.first_step_reaching(np.array([0, 10]), np.array([9.0, 6.0]), 5.0) is None
    assert eff.first_step_reaching(np.array([]), np.array([]), 5.0) is None
    assert str(eff.speed_up(8000, 4000, 10_000)) == "2.00"
    assert str(eff.speed_up(None, 4000, 10_000)) == ">2.50"
    assert str(eff.speed_up(5000, None, 10_000)) == "<0.50"
    assert str(eff.speed_up(None, None, 10_000)) == "—"


def test_speed_up_interval_is_the_bootstrap_of_two_seeds_each_enumerated():
    # Two seeds a side, so every resample is one of 3 equally spaced mean curves (1/4, 1/2, 1/4).
    steps = np.arange(5)
    baseline = np.array([[0, 6, 6, 6, 6], [0, 0, 0, 0, 0]], dtype=float)  # AA at 1; AB, BB never (-> 4)
    method = np.array([[0, 0, 6, 6, 6], [0, 0, 0, 0, 12]], dtype=float)  # CC at 2; CD [0 0 3 3 9] at 4; DD at 4
    np.testing.assert_array_equal(eff.steps_reaching(steps, baseline.T, 5.0, censor=-1.0), [1.0, -1.0])
    # Ratios baseline/method: 1/2 (p 1/16), 1/4 (3/16), 2 (3/16), 1 (9/16); both tails hold more than 2.5%.
    assert eff.speed_up_interval(steps, baseline, method, 5.0, **FAST) == (0.25, 2.0)
    assert eff.speed_up_interval(steps, method, baseline, 5.0, **FAST) == (0.5, 4.0)
    # The point estimate compares the two mean curves: the baseline's never gets there, the method's at 4.
    point = eff.speed_up(
        eff.first_step_reaching(steps, baseline.mean(axis=0), 5.0),
        eff.first_step_reaching(steps, method.mean(axis=0), 5.0),
        4,
    )
    assert str(point) == ">1.00"
    assert all(math.isnan(bound) for bound in eff.speed_up_interval(steps, baseline[:1], method, 5.0))


def test_shards_duplicates_truncated_rows_and_unfinished_run(tmp_path):
    full = synthetic()
    short = (full["env"] == "EnvA-v0") & (full["buffer"] == "fer") & (full["seed"] == 3) & (full["step"] > 7000)
    frame = full[~short].reset_index(drop=True)
    write(tmp_path / "a", frame.iloc[: len(frame) // 2 + 40])  # 40 rows also in shard b
    write(tmp_path / "b", frame.iloc[len(frame) // 2 :])
    with open(tmp_path / "b" / "results.csv", "a") as file:
        file.write("EnvA-v0,sac,fer,4,11000,12")  # a row cut off mid-write
    results, notes = load_results([tmp_path / "a", tmp_path / "b"])
    assert len(results) == len(frame)
    assert any("dropped 40 repeated" in note for note in notes)
    assert any("malformed last row" in note for note in notes)
    report = build_report(results, ReportConfig(**FAST), notes)
    grid = row(report.grids, env="EnvA-v0")
    assert (grid["last_step"], grid["max_step_reached"]) == (7000, 10_000)
    assert "sac/fer seed 3 (7000)" in grid["limited_by"]
    assert row(report.grids, env="EnvB-v0")["last_step"] == 10_000
    plateau, delta, offsets = ENVS["EnvA-v0"]
    # EnvA compared on steps <= 7000: uniform finals average 0.9 B t / 8000 over t = 5000, 6000, 7000.
    assert row(report.final, env="EnvA-v0", method="sac/uniform")["mean"] == pytest.approx(0.9 * plateau * 0.75)
    assert row(report.final, env="EnvA-v0", method="sac/fer")["mean"] == pytest.approx(plateau)
    runs = report.runs.set_index(["env", "method", "seed"])
    assert runs.loc[("EnvA-v0", "sac/fer", 3), "last_step"] == 7000
    # Threshold 80 on EnvA: uniform's mean curve peaks at 78.75 (t = 7000), so only a bound on the speed-up.
    fer = row(report.efficiency, env="EnvA-v0", method="sac/fer")
    assert pd.isna(row(report.efficiency, env="EnvA-v0", method="sac/uniform")["steps_to_threshold"])
    assert (fer["speed_up"], fer["speed_up_relation"]) == (pytest.approx(7000 / 4000), ">")


def test_single_seed_has_no_band_and_says_n1(tmp_path):
    results, notes = load_results([write(tmp_path / "one", synthetic(seeds=[2]))])
    report = build_report(results, ReportConfig(**FAST), notes)
    final = row(report.final, env="EnvA-v0", method="sac/fer")
    assert final["n"] == 1 and math.isnan(final["low"])
    figure = plot_env_curves(report, "EnvA-v0")
    axis = figure.axes[0]
    labels = [text.get_text() for text in axis.get_legend().get_texts()]
    assert "sac/fer (n=1)" in labels and "sac/uniform (n=1)" in labels
    assert not axis.collections  # no fill_between band
    assert any("single seed" in note for note in report.notes)


def test_write_report_files(tmp_path):
    markdown, report = write_report([write(tmp_path / "bench", synthetic())], tmp_path / "out", ReportConfig(**FAST))
    out = tmp_path / "out"
    for env in ENVS:
        png = out / f"curves_{env}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
        assert f"]({png.name})" in markdown
    assert (out / "summary.md").read_text() == markdown
    for header in (
        "| env | method | n | final return | 95% CI |",
        "speed-up vs uniform",
        "| method | envs | runs | IQM",
    ):
        assert header in markdown
    assert "| EnvA-v0 | sac/fer | 5 | 80.00 | [" in markdown  # AUC row
    assert "| 4000 | 2.00 |" in markdown
    # fer's resampled mean curve always reaches 0.8 B at 4000; uniform's at 8000, or at 7000 when the mean of
    # its 5 resampled offsets is >= 0.8 B - 0.9 B * 7/8: 1.8% of the 5^5 resamples on EnvA (below the 2.5%
    # tail), 16.2% on EnvB.
    for env, lower in (("EnvA-v0", 2.0), ("EnvB-v0", 1.75)):
        plateau, delta, offsets = ENVS[env]
        means = np.array([sum(c) for c in itertools.product(offsets, repeat=5)]) * delta / 5
        assert (np.mean(means >= 0.8 * plateau - 0.9 * plateau * 7 / 8) > 0.025) == (lower == 1.75)
        fer = row(report.efficiency, env=env, method="sac/fer")
        assert (fer["speed_up_low"], fer["speed_up_high"]) == (lower, 2.0)
    assert "| sac/fer | 2 | 10 |" in markdown and "| 1.000 | [1.000, 1.000] |" in markdown
    assert "common step grid" in markdown
    runs = pd.read_csv(out / "runs.csv")
    assert len(runs) == 20 and {"final", "auc", "score", "last_step"} <= set(runs.columns)
    assert len(pd.read_csv(out / "final_returns.csv")) == len(pd.read_csv(out / "sample_efficiency.csv")) == 4
    pd.testing.assert_frame_equal(pd.read_csv(out / "aggregate.csv"), report.aggregate, check_dtype=False)


def test_cli_end_to_end(tmp_path):
    bench = write(tmp_path / "bench", synthetic())
    command = [sys.executable, "-m", "sb3_fer.cli.main", "report", bench, "-o", tmp_path / "out"]
    options = ["--threshold", "EnvA-v0=85", "--normalize", "EnvB-v0=0:1000", "--n-resamples", "1000"]
    result = subprocess.run(command + options, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("# Benchmark report")
    assert result.stdout.strip() == (tmp_path / "out" / "summary.md").read_text().strip()
    assert "85.00 (given)" in result.stdout and "| EnvB-v0 | 0.00 | 1000.00 | given |" in result.stdout


@pytest.mark.parametrize(
    ("setup", "extra", "message"),
    [
        ("missing", [], "no such directory"),
        ("empty_dir", [], "has no results.csv"),
        ("bad_columns", [], "columns must be exactly"),
        ("bad_row", [], "malformed data row 1"),
        ("good", ["--threshold", "EnvC-v0=3"], "unknown env 'EnvC-v0'"),
        ("good", ["--normalize", "EnvA-v0=5"], "ENV=LOW:HIGH"),
        ("good", ["--max-step", "0"], "--max-step must be a positive env step, got 0"),
    ],
)
def test_cli_user_errors_are_one_line(tmp_path, capsys, setup, extra, message):
    directory = tmp_path / "d"
    if setup != "missing":
        directory.mkdir()
    if setup == "bad_columns":
        (directory / "results.csv").write_text("env,algo,buffer,seed,step,reward,wall\nA,sac,fer,0,0,1.0,0.1\n")
    elif setup == "bad_row":
        frame = synthetic().head(3).astype(object)
        frame.loc[0, "step"] = "abc"
        write(directory, frame)
    elif setup == "good":
        write(directory, synthetic())
    assert main(["report", str(directory), "-o", str(tmp_path / "out"), "--n-resamples", "200", *extra]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("sb3-fer report: error:") and message in err


def test_point_estimates_are_rliables_whatever_is_installed():
    """One backend, scipy: the same numbers with rliable importable or not, and equal to rliable.metrics'."""
    from rliable import metrics  # a development requirement: the cross-check must not skip

    rng = np.random.default_rng(2)
    strata, baseline = [rng.normal(size=4), rng.normal(size=6)], [rng.normal(size=4), rng.normal(size=5)]
    iqm = st.iqm_estimate(strata, n_resamples=500)
    poi = st.improvement_estimate(strata, baseline, n_resamples=500)
    assert iqm.value == pytest.approx(float(metrics.aggregate_iqm(np.concatenate(strata)[:, None])), rel=1e-12)
    expected = np.mean([metrics.probability_of_improvement(x[:, None], y[:, None]) for x, y in zip(strata, baseline)])
    assert poi.value == pytest.approx(float(expected), rel=1e-12)
    script = (
        "import dataclasses, json, sys\n"
        "import numpy as np\n"
        "sys.modules['rliable'] = None  # unimportable\n"
        "from sb3_fer.benchmark import statistics as st\n"
        "rng = np.random.default_rng(2)\n"
        "strata, baseline = [rng.normal(size=4), rng.normal(size=6)], [rng.normal(size=4), rng.normal(size=5)]\n"
        "iqm = st.iqm_estimate(strata, n_resamples=500)\n"
        "estimates = iqm, st.improvement_estimate(strata, baseline, n_resamples=500)\n"
        "print(json.dumps([dataclasses.astuple(e) for e in estimates] + [st.statistics_backend()]))\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True, timeout=120)
    *without, backend = json.loads(done.stdout)
    assert without == [list(dataclasses.astuple(iqm)), list(dataclasses.astuple(poi))]
    assert backend == st.statistics_backend()


def test_methods_are_aggregated_per_algo():
    extra = synthetic()
    extra = extra[(extra["env"] == "EnvA-v0") & (extra["buffer"] == "fer")].assign(algo="td3")
    report = build_report(pd.concat([synthetic(), extra], ignore_index=True), ReportConfig(**FAST))
    assert report.aggregate_envs == {"sac": ["EnvA-v0", "EnvB-v0"], "td3": ["EnvA-v0"]}
    td3 = row(report.aggregate, method="td3/fer")
    assert td3["n_envs"] == 1 and td3["n_runs"] == 5 and math.isnan(td3["poi"])
    assert row(report.efficiency, env="EnvA-v0", method="td3/fer")["speed_up_relation"] == "no baseline"
    assert row(report.aggregate, method="sac/fer")["poi"] == 1.0


def test_collapse_counts_runs_that_end_below_their_own_best():
    """From 0 up to 100, then down to 50 (seeds 0, 1) or 95 (seed 2): 2 of 3 runs collapse.

    Seeds 0, 1: peak (80 + 100 + 90) / 3 = 90, floor 72, final 60. Seed 2: peak (100 + 99 + 98) / 3 = 99, floor
    79.2, final 96. uniform gains 10 (-200 -> -190) and keeps it: negative returns do not count as a collapse."""
    rows = []
    for seed, end in enumerate([50.0, 50.0, 95.0]):
        for t in STEPS:
            peaked = 100.0 * min(t / 5000, 1) if t <= 5000 else 100.0 + (end - 100.0) * (t - 5000) / 5000
            rows.append(("EnvC-v0", "sac", "fer", seed, t, peaked, t / 100))
            rows.append(("EnvC-v0", "sac", "uniform", seed, t, -200.0 + 10 * min(t / 5000, 1), t / 100))
    results = pd.DataFrame(rows, columns=COLUMNS)
    final = build_report(results, ReportConfig(**FAST)).final
    fer, uniform = row(final, method="sac/fer"), row(final, method="sac/uniform")
    assert fer.collapsed == 2 and uniform.collapsed == 0
    # Final return = mean of the last 3 evaluations (8000, 9000, 10000) of the straight decline.
    expected = [np.mean([100 + (end - 100) * k / 5 for k in (3, 4, 5)]) for end in (50.0, 50.0, 95.0)]
    assert fer.per_seed == ", ".join(f"{value:.1f}" for value in expected)


def test_a_run_never_above_its_first_evaluation_is_no_gain_not_collapsed(tmp_path):
    """Ant-like: the untrained policy scores 980; seeds 0, 1 score 983 once more before learning starts (1000),
    then drop to 280 and climb to 600: their peak, (980 + 983 + 280) / 3 = 747.7, is below their first, so
    they are no gain, not collapsed. Seed 2 climbs to 1500 and falls back to a final 1100, keeping 27% of its
    gain from 980 to its peak (1396 + 1500 + 1400) / 3 = 1432: collapsed."""
    rows = []
    for seed in range(3):
        for t in STEPS:
            if seed < 2:
                value = {0: 980.0, 1000: 983.0}.get(t, 200.0 + 400.0 * t / STEPS[-1])
            else:
                value = 980.0 + 520.0 * min(t / 5000, 1) if t <= 5000 else 1500.0 - 500.0 * (t - 5000) / 5000
            rows.append(("EnvE-v0", "sac", "uniform", seed, t, value, t / 100))
    results = pd.DataFrame(rows, columns=COLUMNS)
    report = build_report(results, ReportConfig(**FAST))
    uniform = row(report.final, method="sac/uniform")
    assert (uniform.collapsed, uniform.no_gain) == (1, 2)
    # Threshold 0.8 x mean final 740 = 592. The seed mean starts above it (980 at 0, 1016.3 at 1000, seeds 0 and
    # 1 still untrained), which says nothing of learning; then (2 (200 + 0.04 t) + 980 + 0.104 t) / 3 is
    # 582.7 at 2000, the first value below, and 644 at 3000.
    efficiency = row(report.efficiency, method="sac/uniform")
    assert efficiency.threshold == pytest.approx(592.0) and efficiency.steps_to_threshold == 3000
    assert any("sac/uniform's curve starts at 980.00, at or above the threshold 592.00" in n for n in report.notes)
    write_report([write(tmp_path / "bench", results)], tmp_path / "r", ReportConfig(**FAST))
    assert "| 1/3 (2 no gain) |" in (tmp_path / "r" / "summary.md").read_text()


def test_report_keeps_only_the_buffers_asked_for(tmp_path, capsys):
    directory = write(tmp_path / "bench", synthetic())
    assert main(["report", str(directory), "-o", str(tmp_path / "r"), "--buffers", "fer", "--n-resamples", "200"]) == 0
    final = pd.read_csv(tmp_path / "r" / "final_returns.csv")
    assert set(final["method"]) == {"sac/fer"}
    assert main(["report", str(directory), "-o", str(tmp_path / "r"), "--buffers", "per"]) == 2
    assert "no runs of buffer 'per'" in capsys.readouterr().err


def test_collapse_is_measured_against_the_gain_for_negative_returns():
    """Pendulum-like: -1300 -> -100 -> -140 (peak -108, final -132) keeps 98% of its gain from -1300 to the peak;
    -> -600 (peak -200, final -500) keeps 73% of it: collapsed."""
    rows = []
    for seed, end in enumerate([-140.0, -600.0]):
        for t in STEPS:
            value = -1300.0 + 1200.0 * min(t / 5000, 1) if t <= 5000 else -100.0 + (end + 100.0) * (t - 5000) / 5000
            rows.append(("EnvD-v0", "sac", "uniform", seed, t, value, t / 100))
    final = build_report(pd.DataFrame(rows, columns=COLUMNS), ReportConfig(**FAST)).final
    assert row(final, method="sac/uniform").collapsed == 1


def test_finished_only_leaves_out_runs_in_progress(tmp_path):
    directory = write(tmp_path / "bench", synthetic())
    (directory / "runs").mkdir()
    for seed in range(5):
        for env in ENVS:
            for buffer in ("uniform", "fer"):
                if (env, buffer, seed) != ("EnvA-v0", "fer", 3):  # this one is still running
                    ResultsDir(directory).summary_path(schema.run_id(env, "sac", buffer, seed)).write_text("{}")
    results, notes = load_results([directory], finished_only=True)
    left = results[(results["env"] == "EnvA-v0") & (results["buffer"] == "fer")]
    assert sorted(left["seed"].unique()) == [0, 1, 2, 4] and len(results) == len(synthetic()) - len(STEPS)
    assert any(f"left out {len(STEPS)} rows of unfinished runs" in note for note in notes)


def test_report_says_plainly_when_a_run_has_no_evaluation_after_learning_started(tmp_path, capsys):
    """EnvA-v0's sac/fer seed 4 is still running at step 5000 = its method's learning_starts: its returns, and
    every EnvA-v0 final on the common grid it cuts to 5000, are of policies that never trained."""
    results = synthetic()
    in_progress = (results["env"] == "EnvA-v0") & (results["buffer"] == "fer") & (results["seed"] == 4)
    directory = write(tmp_path / "bench", results[~in_progress | (results["step"] <= 5000)])
    (directory / "runs").mkdir()
    for (env, buffer, seed), _ in results.groupby(["env", "buffer", "seed"]):
        if (env, buffer, seed) == ("EnvA-v0", "fer", 4):
            continue  # no summary yet: it takes its method's learning_starts
        summary = {"env": env, "algo": "sac", "buffer": buffer, "seed": int(seed)}
        if buffer == "fer":
            summary["learning_starts"] = 5000
        else:  # written before the field: its resolved hyperparameters tell it
            summary["settings"] = {"hyperparameters": {"learning_starts": 100}}
        ResultsDir(directory).summary_path(schema.row_run_id(summary)).write_text(json.dumps(summary))
    out = tmp_path / "report"
    assert main(["report", str(directory), "-o", str(out), "--n-resamples", "200"]) == 0
    warnings = [line for line in capsys.readouterr().err.splitlines() if line.startswith("sb3-fer report: warning:")]
    assert warnings == [
        "sb3-fer report: warning: EnvA-v0 sac/fer seed 4 has no evaluation after learning started: its last is at "
        "step 5000, at or before learning_starts 5000, so its returns are the untrained policy's (a run in progress?)",
        "sb3-fer report: warning: EnvA-v0: its common grid ends at step 5000, at or before learning_starts of 5 of "
        "its 10 runs, so their final returns and AUC are the untrained policies' (--finished-only leaves out runs "
        "in progress)",
    ]
    summary_md = (out / "summary.md").read_text()
    assert summary_md.index("## Warnings") < summary_md.index("## Definitions")
    assert "**EnvA-v0 sac/fer seed 4 has no evaluation after learning started" in summary_md

    # Without the run in progress nothing is wrong, and the report has no warnings section.
    assert main(["report", str(directory), "-o", str(out), "--n-resamples", "200", "--finished-only"]) == 0
    assert "warning" not in capsys.readouterr().err and "## Warnings" not in (out / "summary.md").read_text()


def test_cli_lists_every_file_it_writes(tmp_path, capsys):
    bench = write(tmp_path / "bench", synthetic())
    rows = [f"EnvA-v0,sac,fer,{seed},{step},fer/sigma_over_n,0.5" for seed in range(5) for step in STEPS]
    (bench / "diagnostics.csv").write_text(",".join(schema.DIAGNOSTIC_COLUMNS) + "\n" + "\n".join(rows) + "\n")
    out = tmp_path / "out"
    assert main(["report", str(bench), "-o", str(out), "--n-resamples", "200"]) == 0
    (line,) = [line for line in capsys.readouterr().err.splitlines() if line.startswith("wrote ")]
    written = sorted(path.name for path in out.iterdir())
    assert "diagnostics_EnvA-v0.png" in written and "curves_EnvB-v0.png" in written
    prefix, names = line.split(": ", 1)
    assert prefix == f"wrote {len(written)} files into {out}" and sorted(names.split(", ")) == written


def test_load_design_keeps_the_design_and_names_every_missing_run(tmp_path):
    from sb3_fer.benchmark.results import load_design
    from tests.helpers import write_finished_runs

    steps = (0, 1000)
    curves = {
        (env, buffer, seed): (0.0, 1.0) for env in ("A", "B") for buffer in ("uniform", "fer") for seed in (0, 1, 2)
    }
    del curves[("B", "fer", 1)]
    write_finished_runs(tmp_path / "td3", curves, steps)
    write_finished_runs(tmp_path / "sac", {("A", "uniform", 0): (5.0, 5.0)}, steps, algo="sac")
    dirs = [tmp_path / "td3", tmp_path / "sac"]
    kept = load_design(dirs, "td3", ["uniform", "fer"], ["A"], [0, 2])
    assert set(kept[["algo", "env", "seed"]].itertuples(index=False, name=None)) == {("td3", "A", 0), ("td3", "A", 2)}
    assert len(kept) == 2 * 2 * len(steps)
    absent = r"not in these directories: B fer seed 1; B per seed 0; B per seed 1\)$"
    with pytest.raises(schema.ResultsError, match=r"3 td3 runs of the design not finished \(" + absent):
        load_design(dirs, "td3", ["fer", "per"], ["B"], [0, 1])
    (tmp_path / "td3" / "runs" / "A__td3__fer__seed2.json").unlink()  # its rows stay: a run in progress
    with pytest.raises(
        schema.ResultsError, match=r"\(in progress: A fer seed 2; not in these directories: B fer seed 1\)$"
    ):
        load_design(dirs, "td3", ["fer"], ["A", "B"], [1, 2])


def test_max_step_reports_the_runs_as_they_stood_at_that_budget(tmp_path):
    bench = write(tmp_path / "bench", synthetic())
    markdown, report = write_report([bench], tmp_path / "out", ReportConfig(**FAST), max_step=4000)
    assert "evaluations up to step 4000 only (--max-step)" in markdown
    assert set(report.runs["last_step"]) == {4000}
    for env, (plateau, delta, offsets) in ENVS.items():
        runs = report.runs[report.runs["env"] == env].set_index(["method", "seed"]).sort_index()
        offsets = np.array(offsets) * delta
        # Final = mean of the evaluations at 2000, 3000, 4000 of each ramp.
        np.testing.assert_allclose(runs.loc["sac/fer", "final"], plateau * (0.5 + 0.75 + 1) / 3 + offsets)
        np.testing.assert_allclose(runs.loc["sac/uniform", "final"], 0.9 * plateau * (0.25 + 0.375 + 0.5) / 3 + offsets)
    with pytest.raises(schema.ResultsError, match="--max-step 5: no evaluation at or before that step"):
        write_report([write(tmp_path / "late", synthetic(steps=STEPS[1:]))], tmp_path / "out2", max_step=5)


def test_max_step_cuts_the_diagnostics_too(tmp_path, monkeypatch):
    from sb3_fer.benchmark import writer

    bench = write(tmp_path / "bench", synthetic())
    rows = [f"EnvA-v0,sac,fer,{seed},{step},fer/sigma_over_n,0.5" for seed in range(5) for step in STEPS]
    (bench / "diagnostics.csv").write_text(",".join(schema.DIAGNOSTIC_COLUMNS) + "\n" + "\n".join(rows) + "\n")
    seen = []
    monkeypatch.setattr(writer, "plot_diagnostics", lambda results, diagnostics, *a: seen.append(diagnostics) or {})
    writer.write_report([bench], tmp_path / "out", ReportConfig(**FAST), max_step=4000)
    (diagnostics,) = seen
    assert sorted(diagnostics["step"].unique()) == [0, 1000, 2000, 3000, 4000]


@pytest.mark.parametrize(("betas", "noted"), [((0.4, 0.7, 1.0), True), ((0.0, 0.0, 0.0), False)])
def test_max_step_notes_a_beta_annealed_over_the_whole_run(tmp_path, betas, noted):
    # PER's beta rises to 1 at each run's own n_timesteps: cut at 4000, a 10000-step run had a lower
    # beta throughout than a 4000-step run would. A beta that stays put (LAP's 0) is no schedule.
    bench = write(tmp_path / "bench", synthetic())
    steps = (2000, 6000, 10_000)
    rows = [f"EnvA-v0,sac,fer,{seed},{step},per/beta,{b}" for seed in range(5) for step, b in zip(steps, betas)]
    (bench / "diagnostics.csv").write_text(",".join(schema.DIAGNOSTIC_COLUMNS) + "\n" + "\n".join(rows) + "\n")
    markdown, _ = write_report([bench], tmp_path / "out", ReportConfig(**FAST), max_step=4000)
    note = "EnvA-v0 sac/fer: PER's beta anneals to 1 over each run's whole length, so up to step 4000"
    assert (note in markdown) is noted
    markdown, _ = write_report([bench], tmp_path / "full", ReportConfig(**FAST), max_step=10_000)
    assert "PER's beta anneals" not in markdown  # nothing cut: the runs are what they are
