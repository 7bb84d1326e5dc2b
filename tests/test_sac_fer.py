import csv
import warnings
from collections import Counter

import numpy as np
import pytest
import stable_baselines3 as sb3
import torch as th
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.type_aliases import ReplayBufferSamples
from stable_baselines3.sac.policies import Actor

import sb3_fer
from sb3_fer import FERReplayBuffer
from sb3_fer.algorithms.kl import diagonal_gaussian_kl, kl_distance_term, mean_shift_kl
from sb3_fer.sac_fer_options import SACFEROptions
from sb3_fer.zoo.variants import variant_kwargs


def small(**overrides):
    """Small-run settings, fresh each call (SB3 mutates the policy_kwargs it is given)."""
    settings = {"buffer_size": 1000, "learning_starts": 64, "batch_size": 32, "seed": 3}
    return {**settings, "policy_kwargs": {"net_arch": [32, 32]}, **overrides}


def pendulum(n_envs=1):
    return make_vec_env("Pendulum-v1", n_envs=n_envs, seed=0)


def trained(algo, steps, *args, **kwargs):
    """Build and train in one go: SB3 seeds numpy/torch globally, so models must not interleave."""
    model = algo(*args, **kwargs)
    model.learn(steps)
    return model


def assert_same_parameters(a, b):
    for (name, p), q in zip(a.policy.state_dict().items(), b.policy.state_dict().values()):
        assert th.equal(p, q), name


def test_closed_form_kl_matches_torch():
    gen = th.Generator().manual_seed(0)
    mean, other_mean = th.randn(64, 3, generator=gen), th.randn(64, 3, generator=gen)
    log_std, other_log_std = th.randn(64, 3, generator=gen) * 0.5, th.randn(64, 3, generator=gen) * 0.5
    ours = diagonal_gaussian_kl(mean, log_std, other_mean, other_log_std)
    current = th.distributions.Independent(th.distributions.Normal(mean, log_std.exp()), 1)
    old = th.distributions.Independent(th.distributions.Normal(other_mean, other_log_std.exp()), 1)
    th.testing.assert_close(ours, th.distributions.kl_divergence(current, old), rtol=1e-5, atol=1e-5)
    assert th.allclose(diagonal_gaussian_kl(mean, log_std, mean, log_std), th.zeros(64), atol=1e-6)


def test_clamp_stops_gradient_past_d_kl_max():
    mean = th.tensor([[0.0], [3.0], [10.0]], requires_grad=True)
    kl = diagonal_gaussian_kl(mean, th.zeros(3, 1), th.zeros(3, 1), th.zeros(3, 1))  # 0, 4.5, 50
    term = kl_distance_term(kl, kl_coef=2.0, d_kl_max=5.0)
    assert term.shape == (3, 1)
    th.testing.assert_close(term.squeeze(1), th.tensor([0.0, 9.0, 10.0]))
    term.sum().backward()
    # d/dmean of 2 * mean^2 / 2 = 2 * mean inside the clamp, 0 past it.
    th.testing.assert_close(mean.grad.squeeze(1), th.tensor([0.0, 6.0, 0.0]))


def test_with_stock_buffer_trains_exactly_like_stock_sac():
    ours = trained(sb3_fer.SAC, 300, "MlpPolicy", pendulum(), **small())
    stock = trained(sb3.SAC, 300, "MlpPolicy", pendulum(), **small())
    assert_same_parameters(ours, stock)


# What kl_diagnostics logs without eq. 18 (which adds fer/kl_term).
KL_DIAGNOSTICS = {"fer/kl_mean", "fer/kl_median", "fer/kl_clamped_fraction", "fer/log_std_mean"}
WINDOW_ALONE = {
    "defaults": {"replay_buffer_class": FERReplayBuffer},
    "fer-window": variant_kwargs("fer-window"),
    "kl_diagnostics=True": {"replay_buffer_class": FERReplayBuffer, "kl_diagnostics": True},
    "kl_diagnostics=False": {"replay_buffer_class": FERReplayBuffer, "kl_diagnostics": False},
}


@pytest.mark.parametrize("case", sorted(WINDOW_ALONE))
def test_window_alone_trains_exactly_like_stock_sac_with_fer(case):
    """The default is stock SAC + FERReplayBuffer bit for bit; the KL diagnostics, asked for, change nothing."""
    kwargs = WINDOW_ALONE[case]
    ours = trained(sb3_fer.SAC, 300, "MlpPolicy", pendulum(2), **small(), **kwargs)
    stock = trained(sb3.SAC, 300, "MlpPolicy", pendulum(2), **small(replay_buffer_class=FERReplayBuffer))
    assert_same_parameters(ours, stock)
    for key in ("train/actor_loss", "train/critic_loss", "train/ent_coef", "train/ent_coef_loss"):
        assert ours.logger.name_to_value[key] == stock.logger.name_to_value[key], key
    assert ours.replay_buffer.sigma == stock.replay_buffer.sigma
    asked = kwargs.get("kl_diagnostics") is True
    assert ours.replay_buffer.stores_behaviour_policy is asked
    logged = {key for key in ours.logger.name_to_value if key.startswith(("fer/kl", "fer/log_std"))}
    assert logged == (KL_DIAGNOSTICS if asked else set())
    if asked:
        assert ours.logger.name_to_value["fer/kl_mean"] > 0


def test_default_adds_no_actor_forward_gather_or_item_to_stock(monkeypatch):
    """Per env step and per gradient step the default calls the actor and ``.item()`` as often as stock SAC + FER."""
    counts: Counter = Counter()
    running = [""]
    forward, item = Actor.get_action_dist_params, th.Tensor.item

    def counted_forward(self, obs):
        counts[running[0], "actor"] += 1
        return forward(self, obs)

    def counted_item(self):
        counts[running[0], "item"] += 1
        return item(self)

    monkeypatch.setattr(Actor, "get_action_dist_params", counted_forward)
    monkeypatch.setattr(th.Tensor, "item", counted_item)
    models = {}
    for name, algo in (("stock", sb3.SAC), ("ours", sb3_fer.SAC)):
        running[0] = name
        models[name] = trained(algo, 300, "MlpPolicy", pendulum(), **small(replay_buffer_class=FERReplayBuffer))
    assert counts["ours", "actor"] == counts["stock", "actor"] > 0
    assert counts["ours", "item"] == counts["stock", "item"] > 0
    assert_same_parameters(models["ours"], models["stock"])
    buffer = models["ours"].replay_buffer
    assert not buffer.stores_behaviour_policy and buffer.behaviour_mean is None
    assert type(buffer.sample(8)) is ReplayBufferSamples  # no behaviour-policy gathers


@pytest.mark.parametrize(("name", "built"), [("fer-window", 0), ("fer-paper", 1)])
def test_options_are_built_once_per_train_not_per_gradient_step(name, built, monkeypatch):
    model = trained(sb3_fer.SAC, 100, "MlpPolicy", pendulum(), **small(), **variant_kwargs(name))
    seen = []
    post_init = SACFEROptions.__post_init__

    def counted(self):
        seen.append(self)
        post_init(self)

    monkeypatch.setattr(SACFEROptions, "__post_init__", counted)
    model.train(gradient_steps=10, batch_size=32)
    assert len(seen) == built


@pytest.mark.parametrize("name", ["fer-paper", "fer-eq17"])
def test_kl_diagnostics_off_change_no_learning_of_the_kl_variants(name):
    """``kl_diagnostics=False`` drops the ``fer/kl_*`` of eq. 17 and 18, and nothing they learn."""
    logged = trained(sb3_fer.SAC, 300, "MlpPolicy", pendulum(), **small(), **variant_kwargs(name))
    silent = trained(sb3_fer.SAC, 300, "MlpPolicy", pendulum(), **small(), **variant_kwargs(name), kl_diagnostics=False)
    assert_same_parameters(logged, silent)
    assert logged.replay_buffer.sigma == silent.replay_buffer.sigma
    assert silent.replay_buffer.stores_behaviour_policy
    assert "fer/kl_mean" in logged.logger.name_to_value
    assert not any(key.startswith(("fer/kl", "fer/log_std")) for key in silent.logger.name_to_value)


def test_default_rows_are_those_of_the_kl_storing_code_path(tmp_path):
    """``sb3-fer bench`` rows of the default (fer-window) equal those of ``-params kl_diagnostics:true``, the path
    every default run took before the flag (behaviour policy stored, KLs computed): only diagnostics differ."""
    from sb3_fer.cli.main import main

    conf = tmp_path / "tiny.yml"
    conf.write_text(
        "Pendulum-v1:\n  n_timesteps: 300\n  policy: MlpPolicy\n  learning_starts: 64\n  batch_size: 32\n"
        "  buffer_size: 1000\n  policy_kwargs: 'dict(net_arch=[16])'\n  replay_buffer_class: fer\n"
    )
    argv = ["bench", "--env", "Pendulum-v1", "--buffers", "fer-window", "--seeds", "1", "-n", "300", "-conf", str(conf)]
    argv += ["--eval-freq", "150", "--eval-episodes", "2"]
    tables = {}
    for case, params in (("default", []), ("asked", ["-params", "kl_diagnostics:true"])):
        assert main([*argv, *params, "-o", str(tmp_path / case)]) == 0
        tables[case] = {
            table: list(csv.DictReader(open(tmp_path / case / f"{table}.csv", newline="")))
            for table in ("results", "diagnostics")
        }
    rows = {case: [(r["step"], r["return"]) for r in tables[case]["results"]] for case in tables}
    assert rows["default"] == rows["asked"] and len(rows["default"]) == 3
    names = {case: {r["name"] for r in tables[case]["diagnostics"]} for case in tables}
    assert names["asked"] - names["default"] == KL_DIAGNOSTICS
    assert names["default"] <= names["asked"] and "fer/sigma_over_n" in names["default"]
    shared = {case: [r for r in tables[case]["diagnostics"] if r["name"] in names["default"]] for case in tables}
    assert shared["default"] == shared["asked"]


def test_kl_term_changes_training():
    kwargs = small(replay_buffer_class=FERReplayBuffer, replay_buffer_kwargs={"d_kl_mid": None})
    with_term = trained(sb3_fer.SAC, 200, "MlpPolicy", pendulum(), kl_coef=1.0, **kwargs)
    without = trained(sb3_fer.SAC, 200, "MlpPolicy", pendulum(), kl_coef=0.0, **kwargs)
    actor_a, actor_b = with_term.actor.state_dict(), without.actor.state_dict()
    assert any(not th.equal(actor_a[k], actor_b[k]) for k in actor_a)


def test_sigma_stays_within_ratio_bounds_and_moves():
    kwargs = small(replay_buffer_class=FERReplayBuffer)
    kwargs["replay_buffer_kwargs"] = {"beta1": 0.5, "d_kl_mid": 0.05, "ratio_bounds": (0.5, 2.0)}
    model = sb3_fer.SAC("MlpPolicy", pendulum(), kl_coef=1.0, **kwargs)  # the paper's eq. 18 drives the KL up
    ratios = []

    class Watch(BaseCallback):
        def _on_step(self):
            buffer = self.model.replay_buffer
            n_rows = buffer.pos if not buffer.full else buffer.buffer_size
            if n_rows:
                ratios.append(buffer.sigma / (0.5 * n_rows))
            return True

    model.learn(400, callback=Watch())
    ratios = np.array(ratios)
    assert np.all((ratios >= 0.5 - 1e-9) & (ratios <= 2.0 + 1e-9))
    assert ratios.min() < 0.99  # the local adjustment acted, not just the general sizing


def test_stored_policy_is_the_actor_at_collection_time():
    model = sb3_fer.SAC("MlpPolicy", pendulum(2), replay_buffer_class=FERReplayBuffer, kl_diagnostics=True, **small())
    snapshots = {}

    class Snapshot(BaseCallback):
        # on_step runs after env.step and before the transition is stored: same actor, same _last_obs.
        def _on_step(self):
            with th.no_grad():
                obs, _ = self.model.policy.obs_to_tensor(self.model._last_obs)
                mean, log_std, _ = self.model.actor.get_action_dist_params(obs)
            snapshots[self.model.replay_buffer.pos] = (mean.numpy().copy(), log_std.numpy().copy())
            return True

    model.learn(300, callback=Snapshot())
    buffer = model.replay_buffer
    for row in (0, 50, 100, buffer.pos - 1):
        np.testing.assert_allclose(buffer.behaviour_mean[row], snapshots[row][0], rtol=1e-6)
        np.testing.assert_allclose(buffer.behaviour_log_std[row], snapshots[row][1], rtol=1e-6)
    # Frozen at collection time: the trained actor now disagrees with an early row.
    with th.no_grad():
        obs = th.as_tensor(buffer.observations[0])
        mean_now, _, _ = model.actor.get_action_dist_params(obs)
    assert not np.allclose(mean_now.numpy(), buffer.behaviour_mean[0])


def test_tensorboard_scalars(tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    model = sb3_fer.SAC(
        "MlpPolicy",
        pendulum(),
        replay_buffer_class=FERReplayBuffer,
        kl_coef=1.0,
        tensorboard_log=str(tmp_path),
        **small(),
    )
    model.learn(600, log_interval=1)  # Pendulum episodes are 200 steps: three dumps
    run_dir = next(tmp_path.iterdir())
    events = EventAccumulator(str(run_dir))
    events.Reload()
    tags = set(events.Tags()["scalars"])
    assert {"fer/sigma", "fer/beta2", "fer/kl_mean", "fer/kl_term"} <= tags


def test_save_load_roundtrip(tmp_path):
    model = sb3_fer.SAC(
        "MlpPolicy", pendulum(), replay_buffer_class=FERReplayBuffer, kl_coef=0.5, d_kl_max=2.0, **small()
    )
    model.learn(200)
    model.save(tmp_path / "model")
    model.save_replay_buffer(tmp_path / "buffer")
    loaded = sb3_fer.SAC.load(tmp_path / "model", env=pendulum())
    assert (loaded.kl_coef, loaded.d_kl_max) == (0.5, 2.0)
    assert loaded.replay_buffer.stores_behaviour_policy
    loaded.load_replay_buffer(tmp_path / "buffer")
    np.testing.assert_array_equal(loaded.replay_buffer.behaviour_mean, model.replay_buffer.behaviour_mean)
    np.testing.assert_array_equal(loaded.replay_buffer.behaviour_log_std, model.replay_buffer.behaviour_log_std)
    assert loaded.replay_buffer.window.kl == model.replay_buffer.window.kl
    obs = pendulum().reset()
    np.testing.assert_allclose(loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0])
    loaded.learn(100, reset_num_timesteps=False)


def test_use_sde_with_kl_is_refused():
    with pytest.raises(ValueError, match="use_sde"):
        sb3_fer.SAC("MlpPolicy", pendulum(), use_sde=True, kl_coef=1.0, replay_buffer_class=FERReplayBuffer, **small())
    with pytest.raises(ValueError, match="use_sde"):  # eq. 17 alone needs the KL too
        sb3_fer.SAC(
            "MlpPolicy",
            pendulum(),
            use_sde=True,
            replay_buffer_class=FERReplayBuffer,
            **small(replay_buffer_kwargs={"d_kl_mid": 1.0}),
        )
    with pytest.raises(ValueError, match="kl_diagnostics"):  # and so do the diagnostics, asked for
        sb3_fer.SAC("MlpPolicy", pendulum(), use_sde=True, kl_diagnostics=True, replay_buffer_class=FERReplayBuffer)
    # Without the KL term and the local adjustment, gSDE with FER is fine.
    sb3_fer.SAC(
        "MlpPolicy",
        pendulum(),
        use_sde=True,
        kl_coef=0.0,
        replay_buffer_class=FERReplayBuffer,
        **small(replay_buffer_kwargs={"d_kl_mid": None}),
    ).learn(100)


@pytest.mark.parametrize(("kwargs", "name"), [({"kl_coef": -1.0}, "kl_coef"), ({"d_kl_max": 0.0}, "d_kl_max")])
def test_bad_kl_parameters(kwargs, name):
    with pytest.raises(ValueError, match=name):
        sb3_fer.SAC("MlpPolicy", pendulum(), **kwargs)


@pytest.mark.parametrize(("ours", "stock"), [(sb3_fer.TD3, sb3.TD3), (sb3_fer.DDPG, sb3.DDPG)])
def test_td3_ddpg_keep_fer_without_kl(ours, stock):
    kwargs = small(replay_buffer_class=FERReplayBuffer, replay_buffer_kwargs={"beta1": 0.2})
    a = trained(ours, 300, "MlpPolicy", pendulum(2), **kwargs)
    b = trained(stock, 300, "MlpPolicy", pendulum(2), **kwargs)
    assert_same_parameters(a, b)
    assert not a.replay_buffer.stores_behaviour_policy
    assert a.logger.name_to_value["fer/sigma"] == pytest.approx(0.2 * 150)


def test_mean_shift_kl_is_the_full_kl_at_equal_stds():
    gen = th.Generator().manual_seed(1)
    mean, other_mean, log_std = th.randn(32, 2, generator=gen), th.randn(32, 2, generator=gen), th.randn(32, 2)
    full = diagonal_gaussian_kl(mean, log_std, other_mean, log_std)
    th.testing.assert_close(mean_shift_kl(mean, other_mean, log_std), full)
    # Shrinking the current std raises the full KL without bound, not the mean part.
    narrow = diagonal_gaussian_kl(mean, log_std - 5.0, other_mean, log_std)
    assert (narrow > full + 4.0).all()


@pytest.mark.parametrize(
    ("kwargs", "name", "value"),
    [({"window_kl": "max"}, "window_kl", "'max'"), ({"kl_form": "half"}, "kl_form", "'half'")],
)
def test_bad_repair_options_are_refused(kwargs, name, value):
    with pytest.raises(ValueError, match=f"{name}.*{value}"):
        sb3_fer.SAC("MlpPolicy", pendulum(), **small(), **kwargs)
    with pytest.raises(TypeError, match="kl_scale"):
        sb3_fer.SAC("MlpPolicy", pendulum(), **small(), kl_scale=None)


@pytest.mark.parametrize("window_kl", ["median", "clamped_mean"])
def test_window_kl_statistic_is_what_eq17_receives(window_kl, monkeypatch):
    reported = []
    model = sb3_fer.SAC(
        "MlpPolicy",
        pendulum(),
        window_kl=window_kl,
        replay_buffer_class=FERReplayBuffer,
        **small(replay_buffer_kwargs={"d_kl_mid": 1.0}),
        d_kl_max=0.05,
    )
    monkeypatch.setattr(model.replay_buffer, "report_kl", reported.append)
    model.learn(150)
    values = model.logger.name_to_value
    assert reported and all(value >= 0 for value in reported)
    if window_kl == "median":
        assert reported[-1] == pytest.approx(values["fer/kl_median"])
    else:
        assert max(reported) <= 0.05 + 1e-7  # the per-sample clamp at d_kl_max


@pytest.mark.parametrize("options", [{"kl_form": "mean_only"}, {"kl_scale": "ent_coef"}])
def test_repair_options_change_the_actor_update_only(options):
    kwargs = small(replay_buffer_class=FERReplayBuffer, replay_buffer_kwargs={"d_kl_mid": None})
    paper = trained(sb3_fer.SAC, 200, "MlpPolicy", pendulum(), kl_coef=1.0, **kwargs)
    repaired = trained(sb3_fer.SAC, 200, "MlpPolicy", pendulum(), kl_coef=1.0, **options, **kwargs)
    actor_a, actor_b = paper.actor.state_dict(), repaired.actor.state_dict()
    assert any(not th.equal(actor_a[k], actor_b[k]) for k in actor_a)
    assert repaired.logger.name_to_value["fer/kl_term"] > 0


@pytest.mark.parametrize("algo", [sb3.SAC, sb3_fer.TD3])
def test_d_kl_mid_warns_once_when_the_algorithm_never_reports_kls(algo):
    # Eq. 17 sizes the window from the KLs that sb3_fer.SAC reports; without them d_kl_mid does nothing.
    model = algo(
        "MlpPolicy", pendulum(), replay_buffer_class=FERReplayBuffer, **small(replay_buffer_kwargs={"d_kl_mid": 1.0})
    )
    with pytest.warns(UserWarning, match=r"d_kl_mid=1\.0 but is sampled by an algorithm that never reports") as record:
        model.learn(150)
    assert sum("d_kl_mid" in str(warning.message) for warning in record) == 1
    assert model.replay_buffer.beta2 == 0.0 and not model.replay_buffer.kls_reported


def test_d_kl_mid_with_sb3_fer_sac_or_none_with_stock_sac_does_not_warn():
    with warnings.catch_warnings():
        warnings.filterwarnings("error", message=".*d_kl_mid", category=UserWarning)
        reporter = trained(
            sb3_fer.SAC, 150, "MlpPolicy", pendulum(), replay_buffer_class=FERReplayBuffer,
            **small(replay_buffer_kwargs={"d_kl_mid": 1.0}),
        )  # fmt: skip
        trained(sb3.SAC, 150, "MlpPolicy", pendulum(), replay_buffer_class=FERReplayBuffer, **small())
    assert reporter.replay_buffer.kls_reported and reporter.replay_buffer.window.kl is not None


def test_the_kl_reporter_flag_follows_the_algorithm_not_the_saved_buffer(tmp_path):
    """A buffer saved before any KL was reported warns nowhere under sb3_fer.SAC, and under stock SAC
    it warns even when saved by sb3_fer.SAC (the flag is not pickled)."""
    fresh = sb3_fer.SAC("MlpPolicy", pendulum(), replay_buffer_class=FERReplayBuffer,
                        **small(replay_buffer_kwargs={"d_kl_mid": 1.0}, learning_starts=100))  # fmt: skip
    fresh.learn(50)  # before learning_starts: nothing reported yet
    assert fresh.replay_buffer.window.kl is None
    fresh.save_replay_buffer(tmp_path / "buffer.pkl")
    with warnings.catch_warnings():
        warnings.filterwarnings("error", message=".*d_kl_mid", category=UserWarning)
        reloaded = sb3_fer.SAC("MlpPolicy", pendulum(), replay_buffer_class=FERReplayBuffer,
                               **small(replay_buffer_kwargs={"d_kl_mid": 1.0}))  # fmt: skip
        reloaded.load_replay_buffer(tmp_path / "buffer.pkl")
        reloaded.learn(150)
    stock = sb3.SAC("MlpPolicy", pendulum(), replay_buffer_class=FERReplayBuffer,
                    **small(replay_buffer_kwargs={"d_kl_mid": 1.0}))  # fmt: skip
    stock.load_replay_buffer(tmp_path / "buffer.pkl")
    with pytest.warns(UserWarning, match="d_kl_mid=1.0 but is sampled by an algorithm that never reports"):
        stock.learn(150)
