"""benchmarks/warmup_shift_reading.py: RESULTS 8.6's rule on directories written by hand, against counts by hand."""

import pytest

from tests.helpers import load_benchmark_script, write_finished_runs

STEPS = (0, 10000, 20000, 30000)


@pytest.fixture(scope="module")
def reading():
    return load_benchmark_script("warmup_shift_reading")


def flat(value):
    return (0.0, value, value, value)  # final = value; AUC = 5/6 value, so R is the ratio of the values


def design(fer_a, fer_b):
    """Uniform 10, 11, 12 on A and 10 on B; FER's finals per seed on A and on B."""
    runs = {("A", "uniform", s): flat(10.0 + s) for s in range(3)}
    runs |= {("B", "uniform", s): flat(10.0) for s in range(3)}
    runs |= {("A", "fer", s): flat(v) for s, v in enumerate(fer_a)}
    runs |= {("B", "fer", s): flat(v) for s, v in enumerate(fer_b)}
    return runs


def test_shifts_cross_pairs_and_the_mechanism(tmp_path, reading, capsys):
    # A: R 5.5/11 = 0.50 -> 3.3/11 = 0.30, a fall of exactly 0.2 with 0 pairs both times: toward uniform.
    # B: R 2.0 -> 2.1, 9 pairs both times: no clear shift. One of two: mixed.
    write_finished_runs(tmp_path / "long", design((4.5, 5.5, 6.5), (20.0, 20.0, 20.0)), STEPS)
    write_finished_runs(tmp_path / "short", design((3.3, 3.3, 3.3), (21.0, 21.0, 21.0)), STEPS)
    code = reading.main(["--short", str(tmp_path / "short"), "--long", str(tmp_path / "long"), "--envs", "A", "B"])
    assert code == 0
    out = capsys.readouterr().out
    assert "| A | 0 of 9 | 0 of 9 | 0.50 | 0.30 | toward uniform |" in out
    assert "| B | 9 of 9 | 9 of 9 | 2.00 | 2.10 | no clear shift |" in out
    assert "| A | uniform | 4.5 of 9 |" in out  # the same finals: 3 wins and 3 ties
    assert "| A | fer | 0 of 9 |" in out
    assert "| B | fer | 9 of 9 |" in out
    assert out.rstrip().endswith("mechanism: mixed")


@pytest.mark.parametrize(
    ("fer_a_short", "expected"),
    [((2.2, 2.2, 2.2), "toward uniform"), ((8.8, 8.8, 8.8), "toward FER"), ((12.0, 12.0, 12.0), "toward FER")],
)
def test_the_pairs_won_condition(tmp_path, reading, capsys, fer_a_short, expected):
    # Long: FER 5.5 on A (R 0.50, 0 pairs). 2.2: R 0.20, pairs not risen. 8.8: R 0.80 and pairs 0 -> 0 (not
    # fallen). 12.0: R 1.09 and 7.5 pairs (2 wins and a tie per seed).
    write_finished_runs(tmp_path / "long", design((5.5, 5.5, 5.5), (20.0,) * 3), STEPS)
    write_finished_runs(tmp_path / "short", design(fer_a_short, (20.0,) * 3), STEPS)
    assert reading.main(["--short", str(tmp_path / "short"), "--long", str(tmp_path / "long"), "--envs", "A"]) == 0
    out = capsys.readouterr().out
    assert f"| {expected} |" in out
    assert out.rstrip().endswith(
        "mechanism: " + ("holds beyond SAC Walker2d" if expected == "toward uniform" else "does not hold here")
    )


def test_rising_ratio_with_fewer_pairs_is_no_clear_shift(reading):
    assert reading.shift(pairs_long=6, pairs_short=5, ratio_long=1.0, ratio_short=1.5) == "no clear shift"
    assert reading.shift(pairs_long=3, pairs_short=4, ratio_long=1.0, ratio_short=0.7) == "no clear shift"


def test_unfinished_runs_are_named(tmp_path, reading, capsys):
    runs = design((5.0,) * 3, (20.0,) * 3)
    write_finished_runs(tmp_path / "long", runs, STEPS)
    del runs[("B", "fer", 1)]
    write_finished_runs(tmp_path / "short", runs, STEPS)
    assert reading.main(["--short", str(tmp_path / "short"), "--long", str(tmp_path / "long"), "--envs", "A", "B"]) == 1
    assert "1 td3 runs of the design not finished (not in these directories: B fer seed 1)" in capsys.readouterr().err


def test_swapped_settings_are_refused(tmp_path, reading, capsys):
    runs = design((5.0,) * 3, (20.0,) * 3)
    write_finished_runs(tmp_path / "long", runs, STEPS, learning_starts=10_000)
    write_finished_runs(tmp_path / "short", runs, STEPS, learning_starts=100)
    argv = ["--envs", "A", "B"]
    assert reading.main(["--short", str(tmp_path / "short"), "--long", str(tmp_path / "long"), *argv]) == 0
    assert capsys.readouterr().out.startswith("learning_starts: short [100], long [10000]")
    assert reading.main(["--short", str(tmp_path / "long"), "--long", str(tmp_path / "short"), *argv]) == 1
    assert "learning_starts [10000] of --short not below [100] of --long" in capsys.readouterr().err
