"""DQN through the zoo and the command line: classic control and Atari entries, n_steps from -params."""

import json

import gymnasium as gym
from stable_baselines3.common.atari_wrappers import AtariWrapper
from stable_baselines3.common.monitor import Monitor

from sb3_fer import DQN, PERReplayBuffer
from sb3_fer.cli.main import main
from sb3_fer.zoo.builder import make_env_pair
from sb3_fer.zoo.resolve import resolve_config

TINY = ["learning_starts:64", "batch_size:32", "buffer_size:1000", "policy_kwargs:dict(net_arch=[16])"]


def test_train_dqn_with_per_and_n_step_returns_from_params(tmp_path):
    argv = ["train", "--algo", "dqn", "--env", "CartPole-v1", "--buffer", "per", "-n", "300", "-f", str(tmp_path)]
    argv += ["--eval-freq", "150", "--eval-episodes", "1", "--no-progress-bar", "-v", "0"]
    assert main([*argv, "-params", *TINY, "n_steps:3", "train_freq:4", "gradient_steps:1"]) == 0
    model = DQN.load(tmp_path / "dqn" / "CartPole-v1_1" / "CartPole-v1.zip", device="cpu")
    assert model.replay_buffer_class is PERReplayBuffer and model.n_steps == 3
    assert model.replay_buffer_kwargs["n_steps"] == 3 and model.replay_buffer_kwargs["gamma"] == model.gamma


def test_bench_runs_dqn(tmp_path):
    out = tmp_path / "out"
    argv = ["bench", "--algo", "dqn", "--env", "CartPole-v1", "--buffers", "uniform", "fer", "--seeds", "1"]
    argv += ["-n", "200", "--eval-freq", "100", "--eval-episodes", "1", "-o", str(out), "-params", *TINY]
    assert main(argv) == 0
    summary = json.loads((out / "runs" / "CartPole-v1__dqn__fer__seed0.json").read_text())
    assert summary["settings"]["hyperparameters"]["replay_buffer_class"] == "fer"


def test_atari_entry_wraps_outside_the_monitor_and_stacks_frames():
    config = resolve_config("dqn", "PongNoFrameskip-v4", params=["buffer_size:100"])
    env, eval_env = make_env_pair("PongNoFrameskip-v4", config, seed=0)
    try:
        assert env.observation_space.shape == (84, 84, 4)  # VecFrameStack of AtariWrapper's grey frames
        outer = env.unwrapped.envs[0] if hasattr(env, "unwrapped") else env.venv.envs[0]
        assert isinstance(outer, AtariWrapper)
        inner, monitors = outer, []
        while isinstance(inner, gym.Wrapper):
            monitors += [inner] if isinstance(inner, Monitor) else []
            inner = inner.env
        assert len(monitors) == 1  # below AtariWrapper: it sees unclipped rewards and whole games
        observation = env.reset()
        assert observation.shape == (1, 84, 84, 4) and observation.dtype.name == "uint8"
        env.step([0])
    finally:
        env.close()
        eval_env.close()
