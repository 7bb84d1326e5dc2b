"""Checkpoint and resume: a run cut anywhere and rerun ends exactly as an uninterrupted one.

The bench tests kill a real ``sb3-fer bench`` process (SIGKILL at a random moment after its first
checkpoint, SIGTERM likewise), rerun the same command and compare every results and diagnostics row
(the wall clock aside) and the final weights' digest with an uninterrupted run of that command.
"""

import csv
import json
import os
import pickle
import random
import re
import shutil
import signal
import subprocess
import sys
import time
import warnings

import numpy as np
import pytest
import torch as th
from stable_baselines3.common.callbacks import BaseCallback, EvalCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.noise import OrnsteinUhlenbeckActionNoise
from stable_baselines3.common.vec_env import VecNormalize

import sb3_fer
from sb3_fer.checkpoint import (
    UnsupportedEnvError,
    check_supported,
    latest_checkpoint,
    learn_resumable,
    list_checkpoints,
)
from sb3_fer.checkpoint.env_state import capture_vec_env, restore_vec_env
from sb3_fer.checkpoint.store import write_checkpoint
from sb3_fer.cli.main import main

SMALL = ["learning_starts:300", "batch_size:64", "buffer_size:5000", "policy_kwargs:dict(net_arch=[64, 64])"]
CASES = {
    "pendulum-sac-fer-paper": ["--algo", "sac", "--env", "Pendulum-v1", "--buffers", "fer-paper"],
    "hopper-td3-per": ["--algo", "td3", "--env", "Hopper-v5", "--buffers", "per"],
    "pendulum-sac-two-buffers": ["--algo", "sac", "--env", "Pendulum-v1", "--buffers", "uniform", "fer"],
}


def bench_argv(case, out, *params):
    return [
        "bench", *CASES[case], "--seeds", "1", "-n", "2000", "--eval-freq", "500", "--eval-episodes", "2",
        "--checkpoint-freq", "600", "-params", *SMALL, *params, "-o", str(out),
    ]  # fmt: skip


def read_csv(path, drop=("wall",)):
    with open(path, newline="") as stream:
        return [{k: v for k, v in row.items() if k not in drop} for row in csv.DictReader(stream)]


def summary(out):
    (path,) = (out / "runs").glob("*.json")
    return json.loads(path.read_text())


def kill_after_first_checkpoint(argv, out, signum, rng, pattern="checkpoints/*/step-*"):
    """Start ``sb3-fer bench``; once it has a checkpoint, wait a random moment and send ``signum``."""
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    process = subprocess.Popen(
        [sys.executable, "-m", "sb3_fer.cli.main", *argv], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    deadline = time.monotonic() + 240
    while not list(out.glob(pattern)):
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, "no checkpoint within 240 s"
        time.sleep(0.05)
    time.sleep(rng.uniform(0.0, 1.5))
    assert process.poll() is None, "the run ended before it could be interrupted"
    process.send_signal(signum)
    stdout, stderr = process.communicate(timeout=120)
    return process.returncode, stdout.decode(), stderr.decode()


@pytest.mark.parametrize("case", ["hopper-td3-per", "pendulum-sac-fer-paper"])
def test_bench_cut_by_sigkill_or_sigterm_resumes_to_identical_results(case, tmp_path, capsys):
    reference = tmp_path / "reference"
    assert main(bench_argv(case, reference)) == 0
    assert not (reference / "checkpoints" / summary(reference)["run_id"]).exists()  # removed when finished
    rng = random.Random(f"{case}-kill")

    for signum in (signal.SIGKILL, signal.SIGTERM):
        out = tmp_path / signal.Signals(signum).name
        code, _, stderr = kill_after_first_checkpoint(bench_argv(case, out), out, signum, rng)
        (run_dir,) = (out / "checkpoints").iterdir()
        ((step, _),) = list_checkpoints(run_dir)  # the older ones were pruned
        if signum == signal.SIGKILL:
            assert code == -signal.SIGKILL
            # The run was made with other settings: a rerun with others is refused, naming them.
            capsys.readouterr()
            assert main(bench_argv(case, out, "gamma:0.9")) == 2
            assert "made with other settings" in capsys.readouterr().err
            if case == "pendulum-sac-fer-paper":
                # Rerun without checkpoints: it starts at 0, and the cut attempt's rows all go.
                fresh = tmp_path / "fresh"
                shutil.copytree(out, fresh)
                assert main([*bench_argv(case, fresh), "--checkpoint-freq", "0"]) == 0
                assert read_csv(fresh / "results.csv") == read_csv(reference / "results.csv")
                assert summary(fresh)["params_sha256"] == summary(reference)["params_sha256"]
        else:
            # A clean stop: one line, exit 128 + 15, and a checkpoint at the step it stopped at.
            assert code == 128 + signal.SIGTERM, stderr
            assert "stopped by SIGTERM" in stderr.strip().splitlines()[-1]
            assert "rerun the same command to resume" in stderr
        capsys.readouterr()
        assert main(bench_argv(case, out)) == 0
        assert f"resuming at step {step} " in capsys.readouterr().out
        assert 0 < step < 2000
        assert read_csv(out / "results.csv") == read_csv(reference / "results.csv")
        assert read_csv(out / "diagnostics.csv", drop=()) == read_csv(reference / "diagnostics.csv", drop=())
        assert summary(out)["params_sha256"] == summary(reference)["params_sha256"]
        assert summary(out)["resumed_at"] == [step] and summary(reference)["resumed_at"] == []
        assert not run_dir.exists()


class Crash(BaseCallback):
    def __init__(self, at):
        super().__init__()
        self.at = at

    def _on_step(self):
        if self.num_timesteps == self.at:
            raise RuntimeError("simulated crash")
        return True


def build_sac_normalized():
    """SAC-FER with the KL term, 2 envs under VecNormalize and OU noise: every piece of restored state."""
    env = VecNormalize(make_vec_env("Pendulum-v1", n_envs=2, seed=0))
    eval_env = VecNormalize(make_vec_env("Pendulum-v1", n_envs=1, seed=50), training=False, norm_reward=False)
    noise = OrnsteinUhlenbeckActionNoise(np.zeros(1), 0.3 * np.ones(1))
    model = sb3_fer.SAC(
        "MlpPolicy", env, learning_starts=200, batch_size=32, policy_kwargs=dict(net_arch=[32]), action_noise=noise,
        replay_buffer_class=sb3_fer.FERReplayBuffer, replay_buffer_kwargs=dict(d_kl_mid=1.0), kl_coef=1.0,
        seed=1, device="cpu",
    )  # fmt: skip
    return model, EvalCallback(eval_env, eval_freq=150, n_eval_episodes=2)


def build_dqn_per():
    model = sb3_fer.DQN(
        "MlpPolicy", "CartPole-v1", learning_starts=200, batch_size=32, policy_kwargs=dict(net_arch=[32]),
        replay_buffer_class=sb3_fer.PERReplayBuffer, n_steps=3, target_update_interval=100, seed=2, device="cpu",
    )  # fmt: skip
    model.set_env(make_vec_env("CartPole-v1", n_envs=1, seed=2))
    return model, EvalCallback(make_vec_env("CartPole-v1", n_envs=1, seed=60), eval_freq=300, n_eval_episodes=2)


def build_stock_td3_fer():
    """Stock SB3 TD3 with FERReplayBuffer: the checkpoint knows no sb3_fer class."""
    from stable_baselines3 import TD3

    env = make_vec_env("Pendulum-v1", n_envs=1, seed=4)
    noise = OrnsteinUhlenbeckActionNoise(np.zeros(1), 0.2 * np.ones(1))
    model = TD3(
        "MlpPolicy", env, learning_starts=200, batch_size=32, policy_kwargs=dict(net_arch=[32]), action_noise=noise,
        replay_buffer_class=sb3_fer.FERReplayBuffer, seed=4, device="cpu",
    )  # fmt: skip
    return model, EvalCallback(make_vec_env("Pendulum-v1", n_envs=1, seed=70), eval_freq=400, n_eval_episodes=2)


def weights(model):
    return {name: tensor.clone() for name, tensor in model.policy.state_dict().items()}


@pytest.mark.parametrize(
    "build",
    [build_sac_normalized, build_dqn_per, build_stock_td3_fer],
    ids=["sac-vecnormalize", "dqn-per", "stock-td3"],
)
def test_learn_resumable_after_a_crash_ends_as_one_uninterrupted_learn(build, tmp_path):
    total = 1300
    plain, plain_eval = build()
    plain.learn(total, callback=plain_eval)

    model, evaluation = build()
    with pytest.raises(RuntimeError, match="simulated crash"):
        learn_resumable(model, total, tmp_path / "ckpt", save_freq=250, callback=[evaluation, Crash(778)])
    # The first rollout boundary at or after 750 steps (DQN collects 4 steps a rollout).
    ((step, _),) = list_checkpoints(tmp_path / "ckpt")
    assert 750 <= step < 778

    model, evaluation = build()  # a fresh process would construct it the same way
    with pytest.warns(UserWarning, match=r"gone \['Crash'\]"):  # stateless here: nothing is lost
        learn_resumable(model, total, tmp_path / "ckpt", save_freq=250, callback=evaluation)
    assert model.num_timesteps == plain.num_timesteps
    assert all(th.equal(a, b) for a, b in zip(weights(model).values(), weights(plain).values()))
    assert evaluation.evaluations_timesteps == plain_eval.evaluations_timesteps
    assert np.array_equal(evaluation.evaluations_results, plain_eval.evaluations_results)
    for name in ("observations", "actions", "rewards", "dones"):
        assert np.array_equal(getattr(model.replay_buffer, name), getattr(plain.replay_buffer, name))
    if isinstance(model.replay_buffer, sb3_fer.PERReplayBuffer):
        assert model.replay_buffer.beta == plain.replay_buffer.beta
    env, plain_env = model.get_env(), plain.get_env()
    if isinstance(env, VecNormalize):
        assert np.array_equal(env.obs_rms.mean, plain_env.obs_rms.mean)
        assert np.array_equal(env.returns, plain_env.returns)
    if isinstance(model, sb3_fer.DQN):
        assert model.exploration_rate == plain.exploration_rate


@pytest.mark.parametrize("env_id", ["Hopper-v5", "Ant-v5", "Pendulum-v1", "racetrack-v1"])
def test_env_state_restores_mid_episode_bit_for_bit(env_id):
    from sb3_fer.envs import ensure_registered

    ensure_registered(env_id)
    running = make_vec_env(env_id, n_envs=2, seed=3)
    running.reset()
    rng = np.random.default_rng(0)
    low, high = running.action_space.low, running.action_space.high
    actions = rng.uniform(low, high, size=(400, 2, *running.action_space.shape))
    for action in actions[:150]:
        running.step(action)
    restored = make_vec_env(env_id, n_envs=2, seed=3)
    restored.reset()
    restore_vec_env(restored, pickle.loads(pickle.dumps(capture_vec_env(running))))
    for action in actions[150:]:
        first, second = running.step(action), restored.step(action)
        for a, b in zip(first[:3], second[:3]):
            assert np.array_equal(a, b)
    assert running.envs[0].get_episode_rewards() == restored.envs[0].get_episode_rewards()


def test_envs_that_cannot_be_restored_are_refused_by_name():
    with pytest.raises(UnsupportedEnvError, match="LunarLander-v3"):
        check_supported(make_vec_env("LunarLander-v3", n_envs=1))


def test_a_checkpoint_cut_mid_write_is_never_loaded(tmp_path):
    def write(payload):
        return lambda directory: (directory / "data.bin").write_bytes(payload)

    first = write_checkpoint(tmp_path, 100, write(b"a" * 1000))
    assert latest_checkpoint(tmp_path) == first

    def fail_midway(directory):
        (directory / "data.bin").write_bytes(b"b" * 10)
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        write_checkpoint(tmp_path, 200, fail_midway)
    assert latest_checkpoint(tmp_path) == first and not list(tmp_path.glob(".partial-*"))

    # A process killed while writing leaves only its partial directory, which nothing reads.
    script = (
        "import sys, time, pathlib; from sb3_fer.checkpoint.store import write_checkpoint\n"
        "def slow(d):\n    (d / 'data.bin').write_bytes(b'c' * 100); print('writing', flush=True); time.sleep(60)\n"
        f"write_checkpoint(pathlib.Path({str(tmp_path)!r}), 300, slow)\n"
    )
    process = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE)
    assert process.stdout.readline().strip() == b"writing"
    process.kill()
    process.wait()
    assert len(list(tmp_path.glob(".partial-*"))) == 1
    assert list_checkpoints(tmp_path) == [(100, first)]

    # A damaged complete checkpoint (its file no longer matches the manifest) is skipped, with a warning.
    second = write_checkpoint(tmp_path, 400, write(b"d" * 1000), keep=2)
    assert not list(tmp_path.glob(".partial-*"))  # the next write clears what cut writes left
    (second / "data.bin").write_bytes(b"d" * 999)
    with pytest.warns(UserWarning, match="damaged checkpoint"):
        assert latest_checkpoint(tmp_path) == first

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        third = write_checkpoint(tmp_path, 500, write(b"e"), keep=1)
    assert list_checkpoints(tmp_path) == [(500, third)]


def _damaged_checkpoint(root, step=400):
    """A ``step-*`` directory whose file no longer matches its manifest."""
    path = write_checkpoint(root, step, lambda directory: (directory / "data.bin").write_bytes(b"d" * 100))
    (path / "data.bin").write_bytes(b"d" * 99)
    return path


def test_a_damaged_checkpoint_is_warned_of_once_in_one_line(tmp_path):
    damaged = _damaged_checkpoint(tmp_path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")  # no filter of Python's may hide a repeat
        for _ in range(3):  # a run lists its checkpoints to resume, to compare settings, to prune
            assert latest_checkpoint(tmp_path) is None and list_checkpoints(tmp_path) == []
    assert [str(w.message) for w in caught] == [
        f"skipping damaged checkpoint {damaged} (its files do not match MANIFEST.json)"
    ]
    (warning,) = caught
    shown = warnings.formatwarning(warning.message, warning.category, warning.filename, warning.lineno, warning.line)
    assert len(shown.splitlines()) == 1, shown  # no source line echoed under it
    other = _damaged_checkpoint(tmp_path, 500)  # another damaged one is warned of in turn
    with pytest.warns(UserWarning, match="damaged checkpoint") as again:
        list_checkpoints(tmp_path)
    assert [str(w.message) for w in again] == [
        f"skipping damaged checkpoint {other} (its files do not match MANIFEST.json)"
    ]


def test_a_parallel_bench_says_once_that_it_skips_a_damaged_checkpoint(tmp_path, capfd):
    out = tmp_path / "out"
    _damaged_checkpoint(out / "checkpoints" / "Pendulum-v1__sac__uniform__seed0")
    argv = [
        "bench", "--algo", "sac", "--env", "Pendulum-v1", "--buffers", "uniform", "--seeds", "1", "-n", "400",
        "--eval-freq", "200", "--eval-episodes", "1", "--checkpoint-freq", "150", "--jobs", "2", "-o", str(out),
        "-params", "learning_starts:100", "batch_size:32", "policy_kwargs:dict(net_arch=[16])",
    ]  # fmt: skip
    assert main(argv) == 0  # the planning process and the run's own both look for its checkpoints
    err = capfd.readouterr().err
    assert err.count("skipping damaged checkpoint") == 1, err
    assert "list_checkpoints(" not in err and "latest_checkpoint(" not in err  # no source line echoed


def test_train_rerun_resumes_the_unfinished_run_to_the_same_model(tmp_path, capsys):
    from stable_baselines3 import SAC

    def argv(folder):
        return [
            "train", "--algo", "sac", "--env", "Pendulum-v1", "--buffer", "fer", "-n", "2000", "--eval-freq", "500",
            "--eval-episodes", "2", "--checkpoint-freq", "600", "--no-progress-bar", "-v", "0", "-f", str(folder),
            "-params", *SMALL,
        ]  # fmt: skip

    assert main(argv(tmp_path / "reference")) == 0
    out = tmp_path / "cut"
    code, _, stderr = kill_after_first_checkpoint(
        argv(out), out, signal.SIGTERM, random.Random(3), "sac/*/checkpoints/step-*"
    )
    assert code == 128 + signal.SIGTERM, stderr
    (run_dir,) = (out / "sac").iterdir()
    assert not (run_dir / "Pendulum-v1.zip").exists()
    capsys.readouterr()
    assert main(argv(out)) == 0
    assert f"from {run_dir}/checkpoints/step-" in capsys.readouterr().out
    assert [p.name for p in (out / "sac").iterdir()] == [run_dir.name]  # the same run, not a new one
    assert not (run_dir / "checkpoints").exists()
    reference = tmp_path / "reference" / "sac" / run_dir.name
    assert (run_dir / "evaluations.csv").read_text() == (reference / "evaluations.csv").read_text()
    ours, theirs = (SAC.load(d / "Pendulum-v1.zip", device="cpu").policy.state_dict() for d in (run_dir, reference))
    assert all(th.equal(ours[name], theirs[name]) for name in theirs)


def test_sigterm_to_a_parallel_bench_reaches_every_run_and_starts_no_queued_one(tmp_path, capsys):
    def argv(out):
        return [*bench_argv("pendulum-sac-two-buffers", out), "--seeds", "2", "--jobs", "2"]

    def sorted_rows(path, drop=("wall",)):
        return sorted(tuple(row.values()) for row in read_csv(path, drop))

    reference = tmp_path / "reference"
    assert main(argv(reference)) == 0
    out = tmp_path / "cut"
    code, _, stderr = kill_after_first_checkpoint(argv(out), out, signal.SIGTERM, random.Random(5))
    assert code == 128 + signal.SIGTERM, stderr
    # The two running runs stopped where they were (a checkpoint each, or finished); the two queued
    # ones (seed 1) never started.
    cut = {p.name for p in (out / "checkpoints").iterdir() if list_checkpoints(p)}
    runs = {"Pendulum-v1__sac__uniform__seed0", "Pendulum-v1__sac__fer__seed0"}
    assert cut | {p.stem for p in (out / "runs").glob("*.json")} == runs and cut
    assert {row["seed"] for row in read_csv(out / "results.csv")} == {"0"}

    # --status says what the rerun will do, run by run, and writes nothing (not even the lock's mtime).
    def tree():
        return {p: (p.stat().st_mtime_ns, p.is_file() and p.read_bytes()) for p in out.rglob("*")}

    def status_lines(*flags):
        capsys.readouterr()
        assert main([*argv(out), "--status", *flags]) == 0
        return dict(line.split(maxsplit=1) for line in capsys.readouterr().out.splitlines()[:-1])

    before = tree()
    lines, restart = status_lines(), status_lines("--checkpoint-freq", "0")
    for run in runs:
        if run in cut:
            ((step, _),) = list_checkpoints(out / "checkpoints" / run)
            assert re.fullmatch(rf"resumable +resumes at step {step}(; .*)?", lines[run]), lines[run]
            assert re.fullmatch(r"to restart +evaluated to \d+; a rerun starts it at step 0", restart[run])
        else:
            assert lines[run].startswith("finished     last evaluation ") and restart[run] == lines[run]
    assert [lines[run] for run in sorted(lines) if "seed1" in run] == ["not started"] * 2
    assert tree() == before
    assert main(argv(out)) == 0
    assert sorted_rows(out / "results.csv") == sorted_rows(reference / "results.csv")
    assert sorted_rows(out / "diagnostics.csv", ()) == sorted_rows(reference / "diagnostics.csv", ())
    assert len(sorted_rows(out / "results.csv")) == 4 * 5


def test_a_finished_run_is_not_run_again(tmp_path):
    """A Ray task retried after its worker died past the summary returns that summary, untouched."""
    from sb3_fer.benchmark.execute import execute_run
    from sb3_fer.benchmark.results_dir import ResultsDir
    from sb3_fer.benchmark.runner import plan_runs

    out = tmp_path / "out"
    (out / "runs").mkdir(parents=True)
    (spec,) = plan_runs("sac", ["Pendulum-v1"], ["fer"], 1, 1000, 500)
    finished = {"run_id": spec.run_id, "final_return": -123.0}
    (out / "runs" / f"{spec.run_id}.json").write_text(json.dumps(finished))
    assert execute_run(spec, ResultsDir(out)) == finished
    assert not (out / "results.csv").exists()
