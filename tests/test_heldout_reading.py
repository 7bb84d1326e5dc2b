"""benchmarks/heldout_reading.py: RESULTS 8.5's held-out rule on directories written by hand."""

import pytest

from tests.helpers import load_benchmark_script, write_finished_runs

STEPS = (0, 10000, 20000, 30000)


@pytest.fixture(scope="module")
def reading():
    return load_benchmark_script("heldout_reading")


def flat(value):
    return (0.0, value, value, value)


def arms(env, finals):
    """``finals[buffer]`` = the 3 seeds' final returns."""
    return {(env, buffer, seed): flat(v) for buffer, values in finals.items() for seed, v in enumerate(values)}


def write(tmp_path, hopper_candidate):
    uniform = (10.0, 11.0, 12.0)
    write_finished_runs(
        tmp_path / "td3", arms("Walker2d-v5", {"uniform": uniform, "fer": (5,) * 3, "cand": (10.5,) * 3}), STEPS
    )
    sac = arms("HalfCheetah-v5", {"uniform": uniform, "fer-window": (20,) * 3, "cand": (11.5,) * 3})
    sac |= arms("Hopper-v5", {"uniform": uniform, "fer-window": (20,) * 3, "cand": hopper_candidate})
    write_finished_runs(tmp_path / "sac", sac, STEPS, algo="sac")
    return ["--candidate", "cand", "--td3", str(tmp_path / "td3"), "--sac", str(tmp_path / "sac")]


def test_an_algorithm_fails_when_one_of_its_checks_does(tmp_path, reading, capsys):
    # Hopper: 11.5 three times beats 10 and 11 of uniform's finals: 6 of 9, under the 7 needed.
    assert reading.main(write(tmp_path, (11.5,) * 3)) == 0
    out = capsys.readouterr().out
    assert "| td3 | Walker2d-v5 | 3 of 9 | 3 | yes | 0.95 | 0 of 9 | 0.45 |" in out  # 10.5 beats only 10
    assert "| sac | HalfCheetah-v5 | 6 of 9 | 3 | yes |" in out
    assert "| sac | Hopper-v5 | 6 of 9 | 7 | no |" in out
    assert "td3: passes\nsac: fails\ncand: does not pass" in out


@pytest.mark.parametrize(("hopper", "won"), [((11.5, 12.5, 12.5), 8), ((11.5, 11.5, 12.5), 7)])
def test_it_passes_when_every_check_holds(tmp_path, reading, capsys, hopper, won):
    assert reading.main(write(tmp_path, hopper)) == 0  # 11.5 beats 2 of uniform's finals, 12.5 all 3
    out = capsys.readouterr().out
    assert f"| sac | Hopper-v5 | {won} of 9 | 7 | yes |" in out  # at least 7: 7 holds
    assert "td3: passes\nsac: passes\ncand: passes" in out


def test_missing_runs_are_named(tmp_path, reading, capsys):
    argv = write(tmp_path, (11.5,) * 3)
    (tmp_path / "sac" / "runs" / "Hopper-v5__sac__cand__seed2.json").unlink()  # still in progress
    assert reading.main(argv) == 1
    assert "1 sac runs of the design not finished (in progress: Hopper-v5 cand seed 2)" in capsys.readouterr().err


def test_one_algorithm_is_read_alone_without_an_overall_verdict(tmp_path, reading, capsys):
    argv = write(tmp_path, (11.5,) * 3)
    (tmp_path / "sac" / "runs" / "Hopper-v5__sac__cand__seed2.json").unlink()  # SAC not finished: not given
    assert reading.main(argv[: argv.index("--sac")]) == 0
    out = capsys.readouterr().out
    assert "| td3 | Walker2d-v5 | 3 of 9 | 3 | yes |" in out
    assert "| sac |" not in out
    assert out.endswith("td3: passes\nsac: not read\n")


def test_no_algorithm_given_is_a_usage_error(reading, capsys):
    with pytest.raises(SystemExit) as exit_info:
        reading.main(["--candidate", "cand"])
    assert exit_info.value.code == 2
    assert "give --td3 DIR..., --sac DIR..., or both" in capsys.readouterr().err
