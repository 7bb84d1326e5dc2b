"""SAC-FER variants: each builds what it names, the paper preset stays the paper, diagnostics in range."""

import csv
from pathlib import Path

import gymnasium as gym
import pytest
import torch as th

from sb3_fer import SAC, TD3, FERReplayBuffer
from sb3_fer.benchmark.schema import load_diagnostics
from sb3_fer.benchmark.writer import write_report
from sb3_fer.cli.main import main
from sb3_fer.zoo.builder import build_model, make_env_pair
from sb3_fer.zoo.resolve import resolve_config
from sb3_fer.zoo.variants import VARIANTS, variant_kwargs

TINY = {"n_timesteps": 300, "learning_starts": 64, "batch_size": 32, "buffer_size": 1000}
TINY_POLICY = {"net_arch": [16]}

# What each variant must put into the model and the buffer: (kl_coef, d_kl_max, d_kl_mid, beta1).
EXPECTED = {
    "fer-paper": (1.0, 5.0, 1.0, 1 / 3),
    "fer-window": (0.0, 5.0, None, 1 / 3),
    "fer-eq17": (0.0, 5.0, 1.0, 1 / 3),
    "fer-eq18": (1.0, 5.0, None, 1 / 3),
    "fer-window-narrow": (0.0, 5.0, None, 1 / 9),
    "fer-robust": (1.0, 5.0, 1.0, 1 / 3),
    "fer-weak-kl": (0.1, 5.0, 1.0, 1 / 3),
    "fer-mix50": (0.0, 5.0, None, 1 / 3),
    "fer-mix25": (0.0, 5.0, None, 1 / 3),
    "fer-tuned": (0.0, 5.0, None, 0.19),
}
UNIFORM_SHARE = {"fer-mix50": 0.5, "fer-mix25": 0.25}
# And the repair options of the candidates: (window_kl, kl_form, kl_scale).
REPAIR = {"fer-robust": ("median", "mean_only", "ent_coef"), "fer-weak-kl": ("median", "full", "none")}


def pendulum_config(buffer: str):
    params = [f"{key}:{value}" for key, value in TINY.items() if key != "n_timesteps"]
    return resolve_config("sac", "Pendulum-v1", buffer=buffer, params=[*params, "policy_kwargs:dict(net_arch=[16])"])


def build(buffer: str, seed: int = 0):
    config = pendulum_config(buffer)
    env, _ = make_env_pair("Pendulum-v1", config, seed, with_eval=False)
    return build_model("sac", env, config, seed=seed, device="cpu")


def test_every_variant_is_listed():
    assert set(EXPECTED) == set(VARIANTS)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_variant_builds_the_configuration_it_names(name):
    kl_coef, d_kl_max, d_kl_mid, beta1 = EXPECTED[name]
    model = build(name)
    buffer = model.replay_buffer
    assert type(buffer).__name__ == "FERReplayBuffer"
    assert (model.kl_coef, model.d_kl_max) == (kl_coef, d_kl_max)
    assert buffer.window.d_kl_mid == d_kl_mid
    assert buffer.beta1 == pytest.approx(beta1)
    assert (model.window_kl, model.kl_form, model.kl_scale) == REPAIR.get(name, ("mean", "full", "none"))
    assert buffer.uniform_share == UNIFORM_SHARE.get(name, 0.0)
    # The same through the train/tune path, and -params still wins over the variant.
    config = resolve_config("sac", "Pendulum-v1", buffer=name, params=["kl_coef:0.25", "beta1:0.5"])
    assert config.buffer == "fer" and config.model_kwargs["kl_coef"] == 0.25
    assert config.buffer_kwargs["beta1"] == 0.5 and config.buffer_kwargs["d_kl_mid"] == d_kl_mid


def test_default_entry_is_bit_identical_to_the_window_variant():
    # The package's default SAC-FER since issue #11 is FER's window alone (benchmarks/RESULTS.md 5.8).
    runs = []
    for name in ("fer", "fer-window"):  # built and trained one after the other: SB3 seeds globally
        model = build(name, seed=5)
        model.learn(300)
        runs.append(model)
    default, paper = runs
    for (key, p), q in zip(default.policy.state_dict().items(), paper.policy.state_dict().values()):
        assert th.equal(p, q), key
    assert default.replay_buffer.sigma == paper.replay_buffer.sigma


def _trained_sac(seed: int, **kwargs):
    model = SAC(
        "MlpPolicy",
        gym.make("Pendulum-v1"),
        learning_starts=64,
        batch_size=32,
        buffer_size=1000,
        policy_kwargs=TINY_POLICY,
        seed=seed,
        device="cpu",
        **kwargs,
    )
    model.learn(300)
    return model


def test_paper_variant_is_the_paper_method_written_out():
    # The paper's method with every argument spelled out: the preset must stay this whatever the
    # package's defaults are.
    by_hand = _trained_sac(
        3,
        replay_buffer_class=FERReplayBuffer,
        replay_buffer_kwargs={"beta1": 1 / 3, "d_kl_mid": 1.0},
        kl_coef=1.0,
        d_kl_max=5.0,
        window_kl="mean",
        kl_form="full",
        kl_scale="none",
    )
    preset = _trained_sac(3, **variant_kwargs("fer-paper"))
    for (key, p), q in zip(by_hand.policy.state_dict().items(), preset.policy.state_dict().values()):
        assert th.equal(p, q), key
    assert by_hand.replay_buffer.sigma == preset.replay_buffer.sigma


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_variant_kwargs_build_the_variant_in_python(name):
    kl_coef, d_kl_max, d_kl_mid, beta1 = EXPECTED[name]
    model = SAC("MlpPolicy", gym.make("Pendulum-v1"), buffer_size=100, device="cpu", **variant_kwargs(name))
    assert (model.kl_coef, model.d_kl_max, model.replay_buffer.window.d_kl_mid) == (kl_coef, d_kl_max, d_kl_mid)
    assert model.replay_buffer.beta1 == pytest.approx(beta1)
    assert (model.window_kl, model.kl_form, model.kl_scale) == REPAIR.get(name, ("mean", "full", "none"))
    assert model.replay_buffer.uniform_share == UNIFORM_SHARE.get(name, 0.0)


def test_variant_kwargs_refuses_an_unknown_name():
    with pytest.raises(ValueError, match="'fer-nope'"):
        variant_kwargs("fer-nope")


def test_diagnostics_are_logged_and_in_range():
    model = build("fer-paper", seed=1)
    model.learn(300)
    values = model.logger.name_to_value
    keys = ("fer/sigma_over_n", "fer/kl_mean", "fer/kl_median", "fer/kl_clamped_fraction", "fer/log_std_mean")
    assert set(keys) <= set(values)
    window = model.replay_buffer.window
    low, high = window.ratio_bounds
    assert window.beta1 * low - 1e-12 <= values["fer/sigma_over_n"] <= window.beta1 * high + 1e-12
    assert 0.0 <= values["fer/kl_clamped_fraction"] <= 1.0
    assert values["fer/kl_median"] >= 0.0 and values["fer/kl_mean"] >= 0.0
    assert -20.0 <= values["fer/log_std_mean"] <= 2.0  # SB3's LOG_STD_MIN/MAX clamp


def test_bench_records_diagnostics_per_evaluation_and_report_draws_them(tmp_path):
    conf = tmp_path / "tiny.yml"
    conf.write_text(
        "Pendulum-v1:\n  n_timesteps: 300\n  policy: MlpPolicy\n  learning_starts: 64\n  batch_size: 32\n"
        "  buffer_size: 1000\n  policy_kwargs: 'dict(net_arch=[16])'\n  replay_buffer_class: fer\n"
        "  replay_buffer_kwargs: 'dict(beta1=1/3, d_kl_mid=1.0)'\n  kl_coef: 1.0\n  d_kl_max: 5.0\n"
    )
    out = tmp_path / "out"
    argv = ["bench", "--env", "Pendulum-v1", "--buffers", "uniform", "fer-eq17", "--seeds", "1", "-n", "300"]
    assert main([*argv, "--eval-freq", "150", "--eval-episodes", "1", "-conf", str(conf), "-o", str(out)]) == 0
    with open(out / "diagnostics.csv", newline="") as stream:
        rows = list(csv.DictReader(stream))
    by_buffer = {buffer: {r["name"] for r in rows if r["buffer"] == buffer} for buffer in ("uniform", "fer-eq17")}
    assert "train/ent_coef" in by_buffer["uniform"] and not any(k.startswith("fer/") for k in by_buffer["uniform"])
    assert {"fer/sigma_over_n", "fer/kl_median", "fer/kl_clamped_fraction"} <= by_buffer["fer-eq17"]
    assert {r["step"] for r in rows} == {"150", "300"}  # one row per evaluation after training started
    sigma = [float(r["value"]) for r in rows if r["name"] == "fer/sigma_over_n"]
    assert all(1 / 9 - 1e-9 <= s <= 1.0 + 1e-9 for s in sigma)

    # Resuming drops the diagnostics of an interrupted run together with its results.
    (out / "runs" / "Pendulum-v1__sac__fer-eq17__seed0.json").unlink()
    from sb3_fer.benchmark.results_dir import ResultsDir

    ResultsDir(out).prune_unfinished()
    assert set(load_diagnostics([out])["buffer"]) == {"uniform"}
    assert main([*argv, "--eval-freq", "150", "--eval-episodes", "1", "-conf", str(conf), "-o", str(out)]) == 0
    assert len(load_diagnostics([out])) == len(rows)

    markdown, _ = write_report([out], tmp_path / "report")
    assert (tmp_path / "report" / "diagnostics_Pendulum-v1.png").stat().st_size > 10_000
    assert "diagnostics_Pendulum-v1.png" in markdown


@pytest.mark.parametrize("algo", ["td3", "ddpg", "dqn"])
def test_a_variant_without_eq17_or_eq18_is_its_buffer_for_other_algorithms(algo):
    env = "CartPole-v1" if algo == "dqn" else "Pendulum-v1"
    narrow = resolve_config(algo, env, buffer="fer-window-narrow")
    plain = resolve_config(algo, env, buffer="fer")
    window_alone = {key: value for key, value in plain.buffer_kwargs.items() if key != "uniform_share"}  # TD3's 0.5
    assert narrow.buffer == "fer" and narrow.buffer_kwargs == {**window_alone, "beta1": 1 / 9, "d_kl_mid": None}
    assert narrow.model_kwargs == plain.model_kwargs  # no SAC-FER option reaches a non-SAC model
    model = build_model(algo, make_env_pair(env, narrow, 0, with_eval=False)[0], narrow, seed=0, device="cpu")
    assert isinstance(model.replay_buffer, FERReplayBuffer) and model.replay_buffer.beta1 == pytest.approx(1 / 9)
    for name in (name for name, variant in VARIANTS.items() if variant.needs_sac):
        with pytest.raises(ValueError, match=f"buffer '{name}' is a SAC-FER variant with eq. 17 or eq. 18"):
            resolve_config(algo, env, buffer=name)


def test_needs_sac_is_whether_eq17_or_eq18_is_on():
    window_only = {"fer-window", "fer-window-narrow", "fer-mix50", "fer-mix25", "fer-tuned"}
    assert {name for name, variant in VARIANTS.items() if not variant.needs_sac} == window_only


@pytest.mark.parametrize("params", [["beta1:0.2"], ["replay_buffer_kwargs:dict(beta1=0.2)"]])
def test_params_win_over_the_variant_in_either_form(params):
    # fer-window-narrow fixes beta1 = 1/9; a user's beta1, as a key or inside replay_buffer_kwargs, is theirs.
    config = resolve_config("sac", "Pendulum-v1", buffer="fer-window-narrow", params=params)
    assert config.buffer_kwargs["beta1"] == 0.2
    assert config.buffer_kwargs["d_kl_mid"] is None  # the variant's other keys still apply


TD3_TINY = ["policy_kwargs:dict(net_arch=[16])", "learning_starts:64", "batch_size:32", "buffer_size:1000"]
WINDOW_CONF = Path(__file__).resolve().parents[1] / "benchmarks" / "grids" / "conf" / "td3-window.yml"


def test_sb3_fer_train_builds_td3_fer_with_half_of_each_batch_uniform(tmp_path):
    # TD3's default FER since RESULTS 8.10 is fer-mix50's; --buffer fer-window is the window alone it was.
    argv = ["train", "--algo", "td3", "--env", "Pendulum-v1", "-n", "100", "-f", str(tmp_path), "--eval-freq", "0"]
    argv += ["--no-progress-bar", "-v", "0", "-params", *TD3_TINY]
    assert main(argv) == 0
    assert main([*argv, "--buffer", "fer-window"]) == 0
    default, window = (
        TD3.load(tmp_path / "td3" / f"Pendulum-v1_{n}" / "Pendulum-v1.zip", device="cpu") for n in (1, 2)
    )
    for model in (default, window):
        assert isinstance(model.replay_buffer, FERReplayBuffer)
        assert model.replay_buffer.beta1 == pytest.approx(1 / 3) and model.replay_buffer.window.d_kl_mid is None
    assert (default.replay_buffer.uniform_share, window.replay_buffer.uniform_share) == (0.5, 0.0)
    assert "uniform_share" not in window.replay_buffer_kwargs  # dropped, not set: the buffer's default
    # SAC's and DDPG's FER stay the window alone.
    for algo in ("sac", "ddpg"):
        assert "uniform_share" not in resolve_config(algo, "Hopper-v5").buffer_kwargs


def test_td3_fer_window_trains_bit_identically_to_td3_fer_as_it_was():
    models = []
    for conf, buffer in ((str(WINDOW_CONF), "fer"), (None, "fer-window")):  # the grids' record, the variant
        config = resolve_config("td3", "Pendulum-v1", conf=conf, buffer=buffer, params=TD3_TINY, n_timesteps=300)
        env, _ = make_env_pair("Pendulum-v1", config, 5, with_eval=False)
        model = build_model("td3", env, config, seed=5, device="cpu")
        model.learn(300)
        models.append(model)
    was, window = models
    for (key, p), q in zip(was.policy.state_dict().items(), window.policy.state_dict().values()):
        assert th.equal(p, q), key
    # The variant under a -params share keeps the user's: a key the user names is theirs.
    mixed = resolve_config("td3", "Pendulum-v1", buffer="fer-window", params=["uniform_share:0.25"])
    assert mixed.buffer_kwargs["uniform_share"] == 0.25
