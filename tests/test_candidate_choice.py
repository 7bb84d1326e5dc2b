"""benchmarks/candidate_choice.py: RESULTS 8.5's rule on directories written by hand, against counts by hand."""

import pytest

from tests.helpers import load_benchmark_script, write_finished_runs

STEPS = (0, 10000, 20000, 30000)


@pytest.fixture(scope="module")
def choice():
    return load_benchmark_script("candidate_choice")


def write_runs(directory, curves):
    """``curves[(env, buffer, seed)]`` = returns at :data:`STEPS`."""
    write_finished_runs(directory, curves, STEPS)


def flat(value):
    return (0.0, value, value, value)  # final = value; AUC = (0.5 + 1 + 1) * value / 3 = 5/6 value


def test_pairs_ratios_and_the_choice(tmp_path, choice, capsys):
    uniform = {("A", "uniform", s): flat(10.0 + s) for s in range(3)}  # finals 10, 11, 12
    uniform |= {("B", "uniform", s): flat(20.0) for s in range(3)}
    write_runs(tmp_path / "base", uniform)
    candidates = {}
    for seed in range(3):
        # fer-mix25: above every uniform seed on A (9 of 9), level on B (4.5 of 9): eligible, ratio (1.5 + 1) / 2.
        candidates[("A", "fer-mix25", seed)] = flat(16.5)
        candidates[("B", "fer-mix25", seed)] = flat(20.0)
        # fer-mix50: ratios 1.5045 and 1, a higher mean that ties fer-mix25's at 2 decimals.
        candidates[("A", "fer-mix50", seed)] = flat(16.55)
        candidates[("B", "fer-mix50", seed)] = flat(20.0)
        # fer-tuned: the best ratio, but below every uniform seed on B (0 of 9): not eligible.
        candidates[("A", "fer-tuned", seed)] = flat(100.0)
        candidates[("B", "fer-tuned", seed)] = flat(19.0)
    write_runs(tmp_path / "cand", candidates)
    dirs = [str(tmp_path / "base"), str(tmp_path / "cand")]
    assert choice.main([*dirs, "--envs", "A", "B"]) == 0
    out = capsys.readouterr().out
    assert "| fer-mix25 | A | 9 of 9 | 13.8 | 9.2 | 1.50 |" in out  # 5/6 of 16.5 and of the mean 11
    assert "| fer-mix25 | B | 4.5 of 9 |" in out
    assert "| fer-tuned | B | 0 of 9 |" in out
    assert "| fer-tuned | no | 5.02 |" in out  # (100/11 + 0.95) / 2, yet not eligible
    assert "| fer-mix50 | yes | 1.25 |" in out
    assert out.rstrip().endswith("chosen: fer-mix25")  # a tie at 2 decimals: the smaller change
    # The tie goes to the first of --candidates, whatever their names' order.
    assert choice.main([*dirs, "--envs", "A", "B", "--candidates", "fer-mix50", "fer-mix25", "fer-tuned"]) == 0
    assert capsys.readouterr().out.rstrip().endswith("chosen: fer-mix50")


def test_none_eligible_is_a_result(tmp_path, choice, capsys):
    runs = {("A", "uniform", s): flat(10.0 + s) for s in range(3)}
    runs |= {("A", name, s): flat(10.5) for name in choice.CANDIDATES for s in range(3)}
    write_runs(tmp_path, runs)
    assert choice.main([str(tmp_path), "--envs", "A", "--min-pairs", "4"]) == 0
    # 10.5 beats only uniform's 10: 3 of 9 pairs, under 4.
    out = capsys.readouterr().out
    assert "| fer-mix25 | A | 3 of 9 |" in out
    assert out.rstrip().endswith("chosen: none (no candidate is eligible)")
    # At the rule's 3, exactly 3 of 9 is eligible.
    assert choice.main([str(tmp_path), "--envs", "A"]) == 0
    out = capsys.readouterr().out
    assert "| fer-mix25 | yes |" in out and out.rstrip().endswith("chosen: fer-mix25")


def test_the_baseline_is_no_candidate(tmp_path, choice, capsys):
    assert choice.main([str(tmp_path), "--candidates", "uniform", "fer-mix25"]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_unfinished_runs_are_named_and_nothing_is_chosen(tmp_path, choice, capsys):
    runs = {("A", name, s): flat(10.0) for name in ("uniform", *choice.CANDIDATES) for s in range(3)}
    del runs[("A", "fer-tuned", 2)]
    write_runs(tmp_path, runs)
    assert choice.main([str(tmp_path), "--envs", "A"]) == 1
    captured = capsys.readouterr()
    assert "chosen" not in captured.out
    assert "1 td3 runs of the design not finished (not in these directories: A fer-tuned seed 2)" in captured.err
