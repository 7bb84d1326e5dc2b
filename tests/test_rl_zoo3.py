"""rl_zoo3 itself trains through the ``-conf sb3_fer.zoo.<algo>[_<buffer>]`` modules (FER, PER and ERE here;
tests/test_zoo.py builds every module's entries with stock SB3), and the round trip works: ``rl_zoo3.enjoy``
replays rl_zoo3's and ``sb3-fer train``'s runs with their VecNormalize statistics, a run's config.yml is a
``-conf`` again, and a failed run leaves no folder. SAC, TD3 (Pendulum-v1) and DQN (CartPole-v1)."""

import os
import pickle
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
import yaml
from stable_baselines3 import DQN, SAC, TD3
from stable_baselines3.common.vec_env import VecNormalize

from sb3_fer import EREReplayBuffer, FERReplayBuffer, PERReplayBuffer
from sb3_fer.algorithms import ALGOS
from sb3_fer.cli.main import main
from sb3_fer.zoo.resolve import resolve_config

ENV = {**os.environ, "OMP_NUM_THREADS": "1", "MPLBACKEND": "Agg", "SDL_VIDEODRIVER": "dummy"}


@pytest.mark.parametrize(
    ("module", "buffer_class"),
    [
        ("sb3_fer.zoo.sac", FERReplayBuffer),
        ("sb3_fer.zoo.sac_per", PERReplayBuffer),
        ("sb3_fer.zoo.sac_ere", EREReplayBuffer),
    ],
)
def test_rl_zoo3_trains_with_the_buffer_module(tmp_path, module, buffer_class):
    command = [sys.executable, "-m", "rl_zoo3.train", "--algo", "sac", "--env", "Pendulum-v1", "-conf", module]
    command += ["-n", "200", "-f", str(tmp_path), "--eval-freq", "-1", "--seed", "0", "--gym-packages", "sb3_fer"]
    command += ["-params", "learning_starts:100", "batch_size:32", "policy_kwargs:dict(net_arch=[16])"]
    done = subprocess.run(command, env=ENV, capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    model = SAC.load(tmp_path / "sac" / "Pendulum-v1_1" / "Pendulum-v1.zip", device="cpu")
    assert model.replay_buffer_class is buffer_class
    assert model.num_timesteps == 200
    if buffer_class is EREReplayBuffer:
        assert model.replay_buffer_kwargs == {"anneal_timesteps": 20000}  # the entry's run length


TINY = ["learning_starts:100", "batch_size:32", "policy_kwargs:dict(net_arch=[16])", "normalize:True"]


class FailAfter(gym.Wrapper):
    """An env that raises mid-training, after the run folder exists (as a crashing simulator would)."""

    def __init__(self, env, steps):
        super().__init__(env)
        self.left = steps

    def step(self, action):
        self.left -= 1
        if self.left < 0:
            raise ValueError("the simulator diverged")
        return self.env.step(action)


def enjoy(monkeypatch, folder, *flags, algo="sac", env="Pendulum-v1"):
    """Run ``rl_zoo3.enjoy`` in-process on the newest ``algo``/``env`` run of ``folder``; the VecNormalize
    files it loaded, as ``(path, loaded env)``."""
    from rl_zoo3.enjoy import enjoy as rl_zoo3_enjoy

    loads = []
    load = VecNormalize.load

    def recording_load(path, venv):
        loaded = load(path, venv)
        loads.append((path, loaded))
        return loaded

    monkeypatch.setattr(VecNormalize, "load", staticmethod(recording_load))
    argv = ["enjoy", "--algo", algo, "--env", env, "-f", str(folder), "--no-render", "-n", "50"]
    monkeypatch.setattr(sys, "argv", [*argv, "--device", "cpu", "--gym-packages", "sb3_fer", *flags])
    rl_zoo3_enjoy()
    return loads


def assert_enjoy_uses_the_saved_statistics(loads, run_dir, env="Pendulum-v1", steps=300):
    assert loads, "rl_zoo3.enjoy loaded no VecNormalize statistics: it replays on raw observations"
    (path, loaded), *_ = loads  # enjoy loads them once, for its test env
    assert path == os.path.join(run_dir, env, "vecnormalize.pkl")
    assert not loaded.training and not loaded.norm_reward  # frozen, raw rewards: rl_zoo3's test setup
    with open(path, "rb") as stream:
        saved = pickle.load(stream)
    assert saved.obs_rms.count > steps  # the training run's statistics, not fresh ones
    assert np.array_equal(loaded.obs_rms.mean, saved.obs_rms.mean) and np.any(loaded.obs_rms.mean != 0)


def test_rl_zoo3_enjoy_replays_a_normalized_rl_zoo3_run_and_sb3_fer_reads_its_config(tmp_path, monkeypatch):
    command = [sys.executable, "-m", "rl_zoo3.train", "--algo", "sac", "--env", "Pendulum-v1"]
    command += ["-conf", "sb3_fer.zoo.sac", "-n", "300", "-f", str(tmp_path), "--eval-freq", "-1", "--seed", "0"]
    command += ["--gym-packages", "sb3_fer"]
    done = subprocess.run([*command, "-params", *TINY], env=ENV, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    run_dir = tmp_path / "sac" / "Pendulum-v1_1"
    # config.yml keeps the buffer as the string rl_zoo3 evaluated (enjoy tests `"HerReplayBuffer" in` it)
    assert_enjoy_uses_the_saved_statistics(enjoy(monkeypatch, tmp_path), run_dir)
    # ... and its config.yml (an OrderedDict of one entry) is a valid -conf for sb3-fer.
    config = resolve_config("sac", "Pendulum-v1", str(run_dir / "Pendulum-v1" / "config.yml"))
    assert (config.buffer, config.buffer_kwargs, config.normalize) == ("fer", {"beta1": 1 / 3, "d_kl_mid": None}, {})
    assert config.model_kwargs["learning_starts"] == 100 and config.model_kwargs["batch_size"] == 32


# TD3 and DQN through the whole round trip: rl_zoo3 trains with the package's entry, enjoy replays that
# run, its config.yml drives ``sb3-fer train -conf``, and enjoy replays that run too. The entries' own
# buffer arguments are the ones both runs must end up with. DQN's CartPole entry trains every 256 steps,
# which would stretch 300 steps to 512 (SB3 finishes a rollout): train_freq 4 keeps the count exact.
ROUND_TRIPS = {
    "td3": ("Pendulum-v1", TD3, {"beta1": 1 / 3, "d_kl_mid": None, "uniform_share": 0.5}, []),  # TD3: fer-mix50
    "dqn": ("CartPole-v1", DQN, {"beta1": 1 / 3, "d_kl_mid": None}, ["train_freq:4", "gradient_steps:1"]),
}


@pytest.fixture(scope="module", params=sorted(ROUND_TRIPS))
def rl_zoo3_run(request, tmp_path_factory):
    """One normalized ``rl_zoo3.train`` run of the package's ``-conf sb3_fer.zoo.<algo>`` module: ``(algo, log
    folder)``."""
    algo, (env, _, _, params) = request.param, ROUND_TRIPS[request.param]
    folder = tmp_path_factory.mktemp(f"rl-zoo3-{algo}")
    command = [sys.executable, "-m", "rl_zoo3.train", "--algo", algo, "--env", env, "-conf", f"sb3_fer.zoo.{algo}"]
    command += ["-n", "300", "-f", str(folder), "--eval-freq", "-1", "--seed", "0", "--gym-packages", "sb3_fer"]
    done = subprocess.run([*command, "-params", *TINY, *params], env=ENV, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    return algo, folder


def test_rl_zoo3_trains_td3_and_dqn_with_fer_and_enjoy_replays_the_run(rl_zoo3_run, monkeypatch):
    algo, folder = rl_zoo3_run
    env, algorithm, buffer_kwargs, _ = ROUND_TRIPS[algo]
    run_dir = folder / algo / f"{env}_1"
    model = algorithm.load(run_dir / f"{env}.zip", device="cpu")
    assert model.replay_buffer_class is FERReplayBuffer and model.replay_buffer_kwargs == buffer_kwargs
    assert (model.batch_size, model.learning_starts, model.num_timesteps) == (32, 100, 300)
    assert_enjoy_uses_the_saved_statistics(enjoy(monkeypatch, folder, algo=algo, env=env), run_dir, env)


def test_an_rl_zoo3_td3_or_dqn_config_yml_trains_sb3_fer_and_enjoy_replays_that_run(rl_zoo3_run, tmp_path, monkeypatch):
    algo, folder = rl_zoo3_run
    env, _, buffer_kwargs, _ = ROUND_TRIPS[algo]
    conf = folder / algo / f"{env}_1" / env / "config.yml"
    argv = ["train", "--algo", algo, "--env", env, "-conf", str(conf), "-n", "300", "-f", str(tmp_path)]
    assert main([*argv, "--eval-freq", "0", "--no-progress-bar", "-v", "0"]) == 0
    run_dir = tmp_path / algo / f"{env}_1"
    # Saved by sb3-fer's algorithm class; enjoy below loads the same file with stock SB3's.
    model = ALGOS[algo].load(run_dir / f"{env}.zip", device="cpu")
    assert model.replay_buffer_class is FERReplayBuffer and model.replay_buffer_kwargs == buffer_kwargs
    assert (model.batch_size, model.learning_starts, model.num_timesteps) == (32, 100, 300)
    assert model.policy_kwargs["net_arch"] == [16]
    again = resolve_config(algo, env, str(run_dir / env / "config.yml"))
    assert (again.buffer, again.buffer_kwargs, again.normalize) == ("fer", buffer_kwargs, {})
    assert_enjoy_uses_the_saved_statistics(enjoy(monkeypatch, tmp_path, algo=algo, env=env), run_dir, env)


@pytest.fixture(scope="module")
def sb3_fer_run(tmp_path_factory):
    """One ``sb3-fer train`` run with VecNormalize: its log folder."""
    folder = tmp_path_factory.mktemp("sb3-fer-train")
    argv = ["train", "--algo", "sac", "--env", "Pendulum-v1", "-n", "300", "-f", str(folder), "--eval-freq", "0"]
    assert main([*argv, "--no-progress-bar", "-v", "0", "-params", *TINY, "beta1:0.25"]) == 0
    return folder


def test_rl_zoo3_enjoy_replays_an_sb3_fer_run_with_its_vecnormalize_statistics(sb3_fer_run, monkeypatch):
    run_dir = sb3_fer_run / "sac" / "Pendulum-v1_1"
    assert sorted(p.name for p in (run_dir / "Pendulum-v1").iterdir()) == ["args.yml", "config.yml", "vecnormalize.pkl"]
    assert_enjoy_uses_the_saved_statistics(enjoy(monkeypatch, sb3_fer_run), run_dir)


def test_a_runs_config_yml_is_a_conf_that_reproduces_its_hyperparameters(sb3_fer_run, tmp_path):
    params = sb3_fer_run / "sac" / "Pendulum-v1_1" / "Pendulum-v1"
    argv = ["train", "--algo", "sac", "--env", "Pendulum-v1", "-conf", str(params / "config.yml"), "-f", str(tmp_path)]
    assert main([*argv, "--eval-freq", "0", "--no-progress-bar", "-v", "0"]) == 0
    again = tmp_path / "sac" / "Pendulum-v1_1" / "Pendulum-v1"
    assert yaml.safe_load((again / "config.yml").read_text()) == yaml.safe_load((params / "config.yml").read_text())
    first, second = (SAC.load(p.parent / "Pendulum-v1.zip", device="cpu") for p in (params, again))
    assert second.replay_buffer_kwargs == first.replay_buffer_kwargs == {"beta1": 0.25, "d_kl_mid": None}
    assert (second.batch_size, second.learning_starts, second.num_timesteps) == (32, 100, 300)
    assert (again / "vecnormalize.pkl").exists()


def test_a_config_yml_of_another_env_is_refused(sb3_fer_run, capsys):
    conf = str(sb3_fer_run / "sac" / "Pendulum-v1_1" / "Pendulum-v1" / "config.yml")
    assert main(["train", "--algo", "sac", "--env", "MountainCarContinuous-v0", "-conf", conf]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "config of a Pendulum-v1 run, not of --env MountainCarContinuous-v0" in err


@pytest.mark.parametrize(
    ("params", "message"),
    [
        (["policy_kwargs:dict(no_such_argument=1)"], "no_such_argument"),  # while the model is built
        ([f"env_wrapper:{{{__name__}.FailAfter: {{steps: 50}}}}"], "the simulator diverged"),  # while it trains
    ],
)
def test_a_failed_train_leaves_no_run_folder(tmp_path, capsys, params, message):
    argv = ["train", "--algo", "sac", "--env", "Pendulum-v1", "-n", "200", "-f", str(tmp_path), "--eval-freq", "0"]
    assert main([*argv, "--no-progress-bar", "-v", "0", "-params", "learning_starts:100", *params]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and message in err
    assert list(tmp_path.glob("sac/Pendulum-v1_*")) == []


def test_a_cut_run_in_the_old_layout_is_not_resumed_without_a_word(tmp_path, capsys):
    from sb3_fer.checkpoint.store import write_checkpoint

    run_dir = tmp_path / "sac" / "Pendulum-v1_1"  # sb3-fer 0.2.0's layout: args.yml beside the checkpoints
    write_checkpoint(run_dir / "checkpoints", 100, lambda directory: None)
    (run_dir / "args.yml").write_text("algo: sac\n")
    argv = ["train", "--algo", "sac", "--env", "Pendulum-v1", "-n", "200", "-f", str(tmp_path), "--eval-freq", "0"]
    assert main([*argv, "--no-progress-bar", "-v", "0", "-params", "learning_starts:100", "batch_size:32"]) == 0
    assert f"not resuming {run_dir}: it has the run-folder layout of sb3-fer 0.2.0" in capsys.readouterr().err
    assert (tmp_path / "sac" / "Pendulum-v1_2" / "Pendulum-v1.zip").exists()
