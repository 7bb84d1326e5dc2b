"""rl-baselines3-zoo's ``env_wrapper`` key: parsed, applied inside the Monitor, honoured by bench."""

import csv

import numpy as np
import pytest
from stable_baselines3.common.evaluation import evaluate_policy

from sb3_fer.cli.main import main
from sb3_fer.zoo import parse_hyperparams
from sb3_fer.zoo.builder import build_model, make_env

TIME_LIMIT = "gymnasium.wrappers.TimeLimit"
BASE = {"n_timesteps": 100, "policy": "MlpPolicy"}
# Pendulum's reward per step lies in [-(pi^2 + 0.1 * 8^2 + 0.001 * 2^2), 0].
WORST_PENDULUM_STEP = -(np.pi**2 + 0.1 * 64 + 0.001 * 4)


@pytest.mark.parametrize(
    ("value", "expected"),
    [
        (TIME_LIMIT, [(TIME_LIMIT, {})]),
        ({TIME_LIMIT: {"max_episode_steps": 7}}, [(TIME_LIMIT, {"max_episode_steps": 7})]),
        (
            ["gymnasium.wrappers.RecordEpisodeStatistics", {TIME_LIMIT: {"max_episode_steps": 7}}],
            [("gymnasium.wrappers.RecordEpisodeStatistics", {}), (TIME_LIMIT, {"max_episode_steps": 7})],
        ),
        (None, []),
    ],
)
def test_the_three_zoo_forms_parse_and_round_trip(value, expected):
    config = parse_hyperparams({**BASE, "env_wrapper": value})
    assert config.env_wrapper == expected
    assert parse_hyperparams(config.to_dict()).env_wrapper == expected


@pytest.mark.parametrize("value", [["a", {"b.C": 1}], {"x.Y": {}, "z.W": {}}, 3, "NoModule"])
def test_malformed_entries_are_refused_by_name(value):
    with pytest.raises(ValueError, match="env_wrapper"):
        parse_hyperparams({**BASE, "env_wrapper": value})


def test_an_unimportable_wrapper_is_refused_by_name():
    config = parse_hyperparams({**BASE, "env_wrapper": "gymnasium.wrappers.NoSuchWrapper"})
    with pytest.raises(ValueError, match="env_wrapper.*'gymnasium.wrappers.NoSuchWrapper'"):
        make_env("Pendulum-v1", 1, 0, None, env_wrapper=config.env_wrapper)


def test_time_limit_ends_episodes_that_the_monitor_and_evaluation_see():
    config = parse_hyperparams({**BASE, "env_wrapper": {TIME_LIMIT: {"max_episode_steps": 13}}})
    env = make_env("Pendulum-v1", 2, 0, None, env_wrapper=config.env_wrapper)
    env.reset()
    lengths = []
    for _ in range(40):
        _, _, dones, infos = env.step(np.zeros((2, 1), dtype=np.float32))
        lengths += [info["episode"]["l"] for done, info in zip(dones, infos) if done]
    assert lengths == [13] * 6
    model = build_model("sac", env, parse_hyperparams({**BASE, "buffer_size": 100}), seed=0, device="cpu")
    _, episode_lengths = evaluate_policy(model, env, n_eval_episodes=4, return_episode_rewards=True)
    assert episode_lengths == [13] * 4


def test_bench_trains_and_evaluates_on_the_wrapped_env(tmp_path):
    conf = tmp_path / "short.yml"
    conf.write_text(
        "Pendulum-v1:\n  n_timesteps: 60\n  policy: 'MlpPolicy'\n  learning_starts: 20\n  batch_size: 8\n"
        "  buffer_size: 100\n  policy_kwargs: 'dict(net_arch=[8])'\n"
        f"  env_wrapper:\n    - {TIME_LIMIT}:\n        max_episode_steps: 5\n"
    )
    out = tmp_path / "out"
    argv = ["bench", "--env", "Pendulum-v1", "--buffers", "fer", "--seeds", "1", "-n", "60", "--eval-freq", "30"]
    assert main([*argv, "--eval-episodes", "3", "-conf", str(conf), "-o", str(out)]) == 0
    with open(out / "results.csv", newline="") as stream:
        returns = [float(row["return"]) for row in csv.DictReader(stream)]
    # A full 200-step Pendulum episode from a random start scores far below five worst steps.
    assert len(returns) == 3 and all(5 * WORST_PENDULUM_STEP <= r <= 0 for r in returns)
