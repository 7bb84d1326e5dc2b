"""``sb3-fer bench --status`` on directories written by hand: each state, and rows being appended."""

import json

from sb3_fer.benchmark.results_dir import FINISHED, NOT_STARTED, RESTART, ResultsDir
from sb3_fer.benchmark.runner import plan_runs
from sb3_fer.cli.main import main

HEADER = "env,algo,buffer,seed,step,return,wall\n"


def specs():
    return plan_runs("sac", ["Pendulum-v1"], ["uniform", "fer"], 2, 1000, 500)


def test_finished_to_restart_and_not_started(tmp_path):
    (tmp_path / "runs").mkdir()
    finished = "Pendulum-v1__sac__uniform__seed0"
    (tmp_path / "runs" / f"{finished}.json").write_text(json.dumps({"run_id": finished, "final_return": -150.25}))
    (tmp_path / "results.csv").write_text(
        HEADER
        + "".join(f"Pendulum-v1,sac,uniform,0,{step},-150.0,1.0\n" for step in (0, 500, 1000))
        + "Pendulum-v1,sac,fer,0,0,-1200.0,0.5\nPendulum-v1,sac,fer,0,500,-900.0,1.0\n"
        + "Pendulum-v1,sac,uniform,1,x,-1.0,1.0\n"  # a malformed step: not a row of that run
        + "Pendulum-v1,sac,fer,1,0,-1200.0,0.5"  # being appended: no newline yet
    )
    got = {status.run_id: status for status in ResultsDir(tmp_path).status(specs())}
    assert [status.state for status in got.values()] == [FINISHED, RESTART, NOT_STARTED, NOT_STARTED]
    assert (got[finished].last_evaluation, got[finished].last_step) == (-150.25, 1000)
    assert got["Pendulum-v1__sac__fer__seed0"].last_step == 500
    assert got["Pendulum-v1__sac__fer__seed1"].last_step is None


def test_a_directory_that_does_not_exist_is_all_not_started(tmp_path, capsys):
    assert {status.state for status in ResultsDir(tmp_path / "missing").status(specs())} == {NOT_STARTED}
    argv = ["bench", "--env", "Pendulum-v1", "--buffers", "uniform", "fer", "--seeds", "2", "-n", "1000"]
    assert main([*argv, "--eval-freq", "500", "-o", str(tmp_path / "missing"), "--status"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[-1] == f"{tmp_path / 'missing'}: 4 runs; 4 not started"
    assert not (tmp_path / "missing").exists()


def test_finished_runs_show_their_last_evaluation_by_that_name_in_old_and_new_summaries(tmp_path, capsys):
    (tmp_path / "runs").mkdir()
    old, new = "Pendulum-v1__sac__uniform__seed0", "Pendulum-v1__sac__fer__seed0"
    # Summaries written before the field had its name call the last evaluation final_return.
    (tmp_path / "runs" / f"{old}.json").write_text(json.dumps({"run_id": old, "final_return": -150.25}))
    (tmp_path / "runs" / f"{new}.json").write_text(json.dumps({"run_id": new, "last_evaluation_return": -99.5}))
    got = {status.run_id: status.last_evaluation for status in ResultsDir(tmp_path).status(specs())}
    assert (got[old], got[new]) == (-150.25, -99.5)
    argv = ["bench", "--env", "Pendulum-v1", "--buffers", "uniform", "fer", "--seeds", "1", "-n", "1000"]
    assert main([*argv, "--eval-freq", "500", "-o", str(tmp_path), "--status"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[:2] == [
        f"{old}  finished     last evaluation -150.2",
        f"{new}      finished     last evaluation -99.5",
    ]
    assert "final return" not in "\n".join(lines)  # the report's name for the mean of the last evaluations


def test_a_results_dir_pickles_as_it_is_for_spawned_runs_and_ray_tasks(tmp_path, monkeypatch):
    import pickle

    for results in (ResultsDir(tmp_path / "out"), ResultsDir(tmp_path / "out", tmp_path / "ckpt")):
        again = pickle.loads(pickle.dumps(results))
        assert again == results and again.checkpoints == results.checkpoints
    assert ResultsDir(tmp_path / "out").checkpoints == tmp_path / "out" / "checkpoints"
    monkeypatch.chdir(tmp_path)
    # Under a checkpoint root, a run's checkpoints are ROOT/<name of DIR>, however DIR is spelt.
    assert ResultsDir("out", "ckpt").checkpoint_dir("r") == ResultsDir(tmp_path / "out", "ckpt").checkpoint_dir("r")
    assert ResultsDir(".", tmp_path / "ckpt").checkpoints == tmp_path / "ckpt" / tmp_path.name
