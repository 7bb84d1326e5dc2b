"""benchmarks/ant_speed_reading.py: RESULTS 8.2's reading on Ant-like curves written by hand."""

import math

import numpy as np
import pytest

from tests.helpers import load_benchmark_script, write_finished_runs

STEPS = tuple(range(0, 10_001, 1000))


@pytest.fixture(scope="module")
def reading():
    return load_benchmark_script("ant_speed_reading")


def curve(reach):
    """The untrained score 1000 until step ``reach``, then 1600 rising by 10 per 1000 steps (T1 = 1500)."""
    return tuple(1000.0 if t < reach else 1600.0 + (t - reach) / 100 for t in STEPS)


REACH = {"fer": (2000, 3000, 4000), "per": (4000, 5000, 6000), "uniform": (6000, 8000, math.inf)}


@pytest.fixture
def directory(tmp_path):
    runs = {("Ant-v5", b, s): curve(r) for b, reaches in REACH.items() for s, r in enumerate(reaches)}
    write_finished_runs(tmp_path, runs, STEPS)
    return tmp_path


def test_thresholds_steps_pairs_and_the_verdict(directory, reading, capsys):
    assert reading.main([str(directory)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("Ant-v5, steps 0-10000: U = 1000.0, T1 = 1.5 U = 1500.0, T2 = ")
    # Seed-mean curves: FER's reaches 1500 at 4000 (1620, 1610, 1600), uniform's never by 10000
    # (1640, 1620, 1000): a bound, 10000 / 4000. Every resample has FER at 4000 or sooner and uniform
    # at 6000 or later, so the interval lies above 1.
    row = next(line for line in out.splitlines() if line.startswith("| fer | uniform | >2.50 ["))
    low = float(row.split("[")[1].split(",")[0])
    assert low > 1 and "| the 2.5x is reproduced | 2000, 3000, 4000 | 9 of 9 | beats |" in row
    # PER against uniform: 4000 beats all three, 5000 too, 6000 ties 6000 and beats the rest: 8.5.
    assert "| 4000, 5000, 6000 | 8.5 of 9 | ahead, not shown |" in out
    assert "uniform's steps to T1 per seed: 6000, 8000, never" in out
    # Finals: the mean of the last 3 evaluations, computed here independently.
    finals = {b: [np.mean(curve(r)[-3:]) for r in reaches] for b, reaches in REACH.items()}
    assert f"fer {', '.join(f'{v:.1f}' for v in finals['fer'])}" in out
    # On finals (1670, 1660, 1650; PER 1650, 1640, 1630; uniform 1630, 1610, 1000), PER's 1630 ties uniform's.
    assert "| fer | uniform | 9 of 9 | beats |" in out and "| per | uniform | 8.5 of 9 | ahead, not shown |" in out
    # On the mean return over training the seeds are strictly ordered by how early they rise: PER's 6000
    # against uniform's 6000 is now a tie of equal curves, the rest as on steps.
    assert "| per | uniform | 8.5 of 9 | ahead, not shown | 8.5 of 9 | ahead, not shown |" in out
    assert "(the record: sb3-fer report DIR --finished-only --threshold Ant-v5=1500.0 ...)" in out


def test_max_step_reads_the_runs_as_they_stood(directory, reading, capsys):
    assert reading.main([str(directory), "--max-step", "5000"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("Ant-v5, steps 0-5000: U = 1000.0")
    assert "uniform's steps to T1 per seed: never, never, never" in out
    # PER: 4000 and 5000 beat every uniform seed (none reaches T1 by 5000); its third ties all three: 7.5.
    assert "| 4000, 5000, never | 7.5 of 9 | ahead, not shown |" in out


def test_a_threshold_neither_curve_reaches_is_named_without_a_ratio(directory, reading, capsys):
    # By 3000 no PER or uniform seed has risen: both seed-mean curves stay at 1000, below T1.
    assert reading.main([str(directory), "--max-step", "3000"]) == 0
    out = capsys.readouterr().out
    assert "| per | uniform | neither reached | not read: neither curve reaches it" in out
    assert "nan" not in out


@pytest.mark.parametrize(
    ("point", "low", "high", "words"),
    [
        (2.0, 1.01, 3.0, "the 2.5x is reproduced"),
        (1.99, 1.01, 3.0, "faster, less than the paper's"),
        (2.5, 1.0, 3.0, "no speed-up shown"),
        (0.5, 0.3, 0.99, "slower"),
        (math.nan, math.nan, math.nan, "not read: neither curve reaches it (8.2 has no word for that)"),
    ],
)
def test_speed_verdicts(reading, point, low, high, words):
    assert reading.speed_verdict(point, low, high) == words


@pytest.mark.parametrize(
    ("won", "words"),
    [(9, "beats"), (7, "ahead, not shown"), (6.5, "level"), (3, "level"), (2.5, "behind, not shown"), (0, "loses")],
)
def test_pair_words(reading, won, words):
    assert reading.pair_words(won, 9) == words


def test_unfinished_runs_are_named(directory, reading, capsys):
    (directory / "runs" / "Ant-v5__td3__per__seed1.json").unlink()
    assert reading.main([str(directory)]) == 1
    assert "1 td3 runs of the design not finished (in progress: Ant-v5 per seed 1)" in capsys.readouterr().err


def test_every_run_needs_its_untrained_evaluation(directory, reading, capsys):
    results = directory / "results.csv"
    lines = results.read_text().splitlines(keepends=True)
    results.write_text("".join(line for line in lines if not line.startswith("Ant-v5,td3,fer,1,0,")))
    assert reading.main([str(directory)]) == 1
    assert "8 step-0 evaluations, not one per run: no untrained score U" in capsys.readouterr().err
    assert reading.main([str(directory), "--max-step", "0"]) == 2
