"""``--checkpoint-dir``: checkpoints outside the results directory, which a run resumes from alone.

``train`` likewise: its checkpoints and a copy of its args.yml outlive a lost log folder.

A bench run killed by SIGKILL, whose results directory is then deleted (a fresh clone holds no rows of
unfinished runs), reruns with the same ``--checkpoint-dir`` to the rows and weights of an uninterrupted
run; a checkpoint there made with other settings is refused, naming them.
"""

import json
import random
import shutil
import signal

import torch as th

from sb3_fer.checkpoint import list_checkpoints
from sb3_fer.cli.main import main
from tests.test_checkpoint import SMALL, bench_argv, kill_after_first_checkpoint, read_csv, summary

CASE = "pendulum-sac-fer-paper"


def run_folders(checkpoints):
    """The run folders of a checkpoint folder, which also holds the bench's lock (``.bench.lock``)."""
    entries = sorted(checkpoints.iterdir())
    assert {entry.name for entry in entries if not entry.is_dir()} == {".bench.lock"}
    return [entry for entry in entries if entry.is_dir()]


def test_a_run_resumes_from_its_checkpoint_dir_alone_after_sigkill_and_a_lost_results_dir(tmp_path, capsys):
    reference = tmp_path / "reference"
    assert main(bench_argv(CASE, reference)) == 0
    ckpt = tmp_path / "scratch"
    out = tmp_path / "clone" / "grid"
    argv = [*bench_argv(CASE, out), "--checkpoint-dir", str(ckpt)]
    code, _, _ = kill_after_first_checkpoint(argv, ckpt, signal.SIGKILL, random.Random("ckpt-dir"), "*/*/step-*")
    assert code == -signal.SIGKILL
    assert not (out / "checkpoints").exists()  # nothing of the checkpoint is in the results directory
    (run_dir,) = run_folders(ckpt / "grid")
    ((step, _),) = list_checkpoints(run_dir)
    assert 0 < step < 2000

    shutil.rmtree(out.parent)  # a fresh clone: the unfinished run's rows are gone with the work tree
    capsys.readouterr()
    assert main([*argv, "--status"]) == 0
    status = capsys.readouterr().out
    assert f"resumable    resumes at step {step}" in status
    assert f"checkpoints in {ckpt / 'grid'}" in status
    assert main([*bench_argv(CASE, out), "--status"]) == 0  # without it, the run is not known
    assert "not started" in capsys.readouterr().out

    assert main(argv) == 0
    assert f"resuming at step {step} " in capsys.readouterr().out
    assert read_csv(out / "results.csv") == read_csv(reference / "results.csv")
    assert read_csv(out / "diagnostics.csv", drop=()) == read_csv(reference / "diagnostics.csv", drop=())
    assert summary(out)["params_sha256"] == summary(reference)["params_sha256"]
    assert summary(out)["resumed_at"] == [step]
    assert not run_dir.exists()  # removed once the run finished
    # The rows written before the cut keep their wall clock as it was, the later ones continue it.
    walls = [float(row["wall"]) for row in read_csv(out / "results.csv", drop=())]
    assert walls == sorted(walls)


def test_a_checkpoint_dir_holding_another_settings_checkpoint_is_refused_by_name(tmp_path, capsys):
    ckpt, out = tmp_path / "scratch", tmp_path / "grid"
    argv = [*bench_argv(CASE, out), "--checkpoint-dir", str(ckpt)]
    code, _, _ = kill_after_first_checkpoint(argv, ckpt, signal.SIGKILL, random.Random("refuse"), "*/*/step-*")
    assert code == -signal.SIGKILL
    shutil.rmtree(out)
    capsys.readouterr()
    assert main([*bench_argv(CASE, out, "gamma:0.9"), "--checkpoint-dir", str(ckpt)]) == 2
    err = capsys.readouterr().err
    assert "made with other settings" in err and "gamma" in err and err.count("\n") == 1
    assert not (out / "runs").exists() or not list((out / "runs").glob("*.json"))  # nothing was trained
    (run_dir,) = run_folders(ckpt / "grid")
    assert list_checkpoints(run_dir)  # refused, not deleted


def test_checkpoint_dir_with_checkpoints_off_is_refused(tmp_path, capsys):
    argv = [*bench_argv(CASE, tmp_path / "grid"), "--checkpoint-freq", "0", "--checkpoint-dir", str(tmp_path / "c")]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "--checkpoint-dir" in err and "--checkpoint-freq 0" in err
    assert not (tmp_path / "grid").exists() and not (tmp_path / "c").exists()


def test_a_finished_runs_summary_is_not_in_the_checkpoint_dir(tmp_path):
    ckpt, out = tmp_path / "scratch", tmp_path / "grid"
    assert main([*bench_argv(CASE, out), "--checkpoint-dir", str(ckpt)]) == 0
    assert json.loads(next((out / "runs").glob("*.json")).read_text())["resumed_at"] == []
    assert not any(ckpt.rglob("step-*"))


def test_train_resumes_from_its_checkpoint_dir_after_the_log_folder_is_lost(tmp_path, capsys):
    from stable_baselines3 import SAC

    def argv(folder, *extra):
        return [
            "train", "--algo", "sac", "--env", "Pendulum-v1", "--buffer", "fer", "-n", "2000", "--eval-freq", "500",
            "--eval-episodes", "2", "--checkpoint-freq", "600", "--no-progress-bar", "-v", "0", "-f", str(folder),
            "-params", *SMALL, *extra,
        ]  # fmt: skip

    assert main(argv(tmp_path / "reference")) == 0
    logs, ckpt = tmp_path / "logs", tmp_path / "scratch"
    cut = [*argv(logs), "--checkpoint-dir", str(ckpt)]
    code, _, stderr = kill_after_first_checkpoint(cut, ckpt, signal.SIGTERM, random.Random(5), "sac/*/step-*")
    assert code == 128 + signal.SIGTERM, stderr
    (run_ckpt,) = (ckpt / "sac").iterdir()
    assert not ((logs / "sac" / run_ckpt.name) / "checkpoints").exists()
    shutil.rmtree(logs)  # the log folder is lost; the checkpoints are not
    # Other hyperparameters do not resume it: a new run, numbered past the checkpointed one.
    capsys.readouterr()
    assert main([*argv(logs, "gamma:0.9"), "-n", "600", "--checkpoint-dir", str(ckpt)]) == 0
    assert [p.name for p in (logs / "sac").iterdir()] == ["Pendulum-v1_2"]
    capsys.readouterr()
    assert main(cut) == 0
    assert f"from {run_ckpt}/step-" in capsys.readouterr().out
    run_dir = logs / "sac" / run_ckpt.name
    reference = tmp_path / "reference" / "sac" / run_ckpt.name
    assert (run_dir / "evaluations.csv").read_text() == (reference / "evaluations.csv").read_text()
    assert (run_dir / "Pendulum-v1" / "config.yml").read_text() == (
        reference / "Pendulum-v1" / "config.yml"
    ).read_text()
    ours, theirs = (SAC.load(d / "Pendulum-v1.zip", device="cpu").policy.state_dict() for d in (run_dir, reference))
    assert all(th.equal(ours[name], theirs[name]) for name in theirs)
    assert not run_ckpt.exists()  # removed once the run finished
