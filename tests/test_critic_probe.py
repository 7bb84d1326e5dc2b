"""The critic probe measures without touching the run, and measures what its docstring says."""

import csv

import numpy as np
import pytest
import torch as th
from scipy import stats
from stable_baselines3 import SAC, TD3
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecNormalize

from sb3_fer import FERReplayBuffer
from sb3_fer.diagnostics.critic_probe import CriticProbe, discounted_returns


def small():
    """Fresh each time: SB3 adds to the policy_kwargs dict it is given."""
    return dict(learning_starts=100, batch_size=32, buffer_size=2000, policy_kwargs=dict(net_arch=[16]), seed=0)


KEYS = {
    "probe/q_bias",
    "probe/q_bias_relative",
    "probe/critic_loss_recent",
    "probe/critic_loss_old",
    "probe/age",
    "probe/saturation",
}


def td3(**kwargs):
    return TD3("MlpPolicy", "Pendulum-v1", device="cpu", **small(), **kwargs)


def test_discounted_returns_are_the_sums_written_out():
    rewards = np.random.default_rng(0).normal(size=40)
    gamma = 0.9
    expected = [sum(gamma**k * rewards[t + k] for k in range(40 - t)) for t in range(40)]
    np.testing.assert_allclose(discounted_returns(rewards, gamma), expected, rtol=1e-12)


@pytest.mark.parametrize("buffer", [None, FERReplayBuffer])
def test_the_probed_run_trains_exactly_as_without_it(buffer):
    kwargs = {} if buffer is None else {"replay_buffer_class": buffer}
    plain = td3(**kwargs)  # built and trained before the other: SB3 seeds the global generators when it builds one
    plain.learn(400)
    probed = td3(**kwargs)
    probe = CriticProbe("Pendulum-v1", probe_freq=150, horizon=50, tail=20, batch_size=64)
    probed.learn(400, callback=probe)
    for a, b in zip(plain.policy.parameters(), probed.policy.parameters()):
        assert th.equal(a, b)
    assert probe.n_probes == 2 and KEYS <= set(probed.logger.name_to_value)


def test_the_values_are_their_definitions():
    model = td3(replay_buffer_class=FERReplayBuffer, replay_buffer_kwargs={"beta1": 1 / 3})
    model.learn(600)
    probe = CriticProbe("Pendulum-v1", probe_freq=10**9, horizon=100, tail=100, batch_size=20_000)
    probe.init_callback(model)
    values = probe.probe()
    # q_bias: Q_1(s, pi(s)) against the returns of the same deterministic episode, replayed here.
    import gymnasium as gym

    env = gym.make("Pendulum-v1")
    obs, _ = env.reset(seed=0)
    states, rewards = [], []
    for _ in range(200):
        states.append(obs)
        obs, reward, terminated, truncated, _ = env.step(model.predict(obs, deterministic=True)[0])
        rewards.append(reward)
        if terminated or truncated:
            break
    returns = np.array([sum(0.99**k * r for k, r in enumerate(rewards[t:])) for t in range(100)])
    with th.no_grad():
        obs_t = th.as_tensor(np.array(states[:100]), dtype=th.float32)
        q = model.critic.q1_forward(obs_t, model.actor(obs_t)).numpy().ravel()
    assert values["probe/q_bias"] == pytest.approx(np.mean(q - returns), rel=1e-5)
    assert values["probe/q_bias_relative"] == pytest.approx(values["probe/q_bias"] / np.mean(np.abs(returns)))
    # age: FER's window, sigma = N / 3 truncated at N; the mean of floor(|Z| sigma) / N, against scipy.
    n_rows = 600
    sigma = n_rows / 3
    ages = np.arange(n_rows)
    pmf = np.diff(stats.halfnorm.cdf(np.arange(n_rows + 1) / sigma))
    expected_age = float((ages * pmf).sum() / pmf.sum()) / n_rows
    assert values["probe/age"] == pytest.approx(expected_age, abs=0.01)
    assert 0.0 <= values["probe/saturation"] <= 1.0
    assert values["probe/critic_loss_recent"] >= 0.0 and values["probe/critic_loss_old"] >= 0.0


def test_uniform_age_is_one_half_and_eres_counter_does_not_move():
    model = td3()
    model.learn(300)
    probe = CriticProbe("Pendulum-v1", probe_freq=10**9, horizon=10, tail=0, batch_size=50_000)
    probe.init_callback(model)
    assert probe.probe()["probe/age"] == pytest.approx(0.5, abs=0.01)
    from sb3_fer import EREReplayBuffer

    ere = td3(replay_buffer_class=EREReplayBuffer)
    ere.learn(300)
    before = ere.replay_buffer.n_sampled
    probe = CriticProbe("Pendulum-v1", probe_freq=10**9, horizon=10, tail=0)
    probe.init_callback(ere)
    assert "probe/age" in probe.probe() and ere.replay_buffer.n_sampled == before


def test_sac_and_vecnormalize_are_refused():
    sac = SAC("MlpPolicy", "Pendulum-v1", device="cpu", **small())
    with pytest.raises(TypeError, match="TD3 or DDPG"):
        CriticProbe("Pendulum-v1", 100).init_callback(sac)
    normalized = TD3("MlpPolicy", VecNormalize(make_vec_env("Pendulum-v1")), device="cpu", **small())
    with pytest.raises(TypeError, match="VecNormalize"):
        CriticProbe("Pendulum-v1", 100).init_callback(normalized)


def test_bench_writes_the_probe_beside_unchanged_results(tmp_path):
    from sb3_fer.cli.main import main

    argv = ["bench", "--algo", "td3", "--env", "Pendulum-v1", "--buffers", "fer", "--seeds", "1", "-n", "400"]
    argv += ["--eval-freq", "200", "--eval-episodes", "1", "-params", "learning_starts:100", "batch_size:32"]
    argv += ["policy_kwargs:dict(net_arch=[16])", "buffer_size:2000"]
    tables = {}
    for case, extra in (("plain", []), ("probed", ["--critic-probe"])):
        assert main([*argv, *extra, "-o", str(tmp_path / case)]) == 0
        tables[case] = {
            name: list(csv.DictReader(open(tmp_path / case / f"{name}.csv", newline="")))
            for name in ("results", "diagnostics")
        }
    strip = [{k: v for k, v in row.items() if k != "wall"} for row in tables["plain"]["results"]]
    assert strip == [{k: v for k, v in row.items() if k != "wall"} for row in tables["probed"]["results"]]
    probed = {(row["step"], row["name"]) for row in tables["probed"]["diagnostics"] if row["name"].startswith("probe/")}
    assert {name for _, name in probed} == KEYS and {step for step, _ in probed} == {"0", "200", "400"}
    assert not any(row["name"].startswith("probe/") for row in tables["plain"]["diagnostics"])
    # The report draws them per method.
    from sb3_fer.benchmark.diagnostics_plots import plot_env_diagnostics
    from sb3_fer.benchmark.schema import load_diagnostics, load_results

    results = load_results([tmp_path / "probed"])[0].assign(method="td3/fer")
    figure = plot_env_diagnostics(results, load_diagnostics([tmp_path / "probed"]), "Pendulum-v1", ["td3/fer"])
    titles = {axis.get_title() for axis in figure.axes if axis.get_visible()}
    assert KEYS - {"probe/q_bias"} <= titles
