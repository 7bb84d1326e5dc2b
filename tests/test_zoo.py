"""Hyperparameter files: every entry builds a model; the rl_zoo3 modules are the same content with real objects."""

import importlib
import sys

import pytest
import stable_baselines3
from stable_baselines3.common.buffers import ReplayBuffer

from sb3_fer.algorithms import ALGOS
from sb3_fer.buffers import buffer_names, get_buffer_class
from sb3_fer.zoo import (
    HYPERPARAMS_DIR,
    SB3_FER_ONLY_KEYS,
    load_entries,
    load_hyperparams,
    parse_hyperparams,
    parse_override,
)
from sb3_fer.zoo.builder import build_model, make_env
from sb3_fer.zoo.references import referenced_class
from sb3_fer.zoo.resolve import resolve_config

PAPER_ENVS = {"Pendulum-v1", "Hopper-v5", "Walker2d-v5", "HalfCheetah-v5", "Ant-v5", "Humanoid-v5", "racetrack-v1"}
DQN_ENVS = {"CartPole-v1", "Acrobot-v1", "LunarLander-v3", "PongNoFrameskip-v4", "BreakoutNoFrameskip-v4"}
SMALL_ENV = {"sac": "Pendulum-v1", "td3": "Pendulum-v1", "ddpg": "Pendulum-v1", "dqn": "CartPole-v1"}
ENTRIES = [(algo, env_id) for algo in sorted(ALGOS) for env_id in load_entries(algo)]
# What rl_zoo3 consumes itself rather than passing to the algorithm's constructor.
ZOO_RUN_KEYS = {"n_timesteps", "policy", "n_envs", "normalize", "noise_type", "noise_std", "env_wrapper", "frame_stack"}
# The buffers with a module sb3_fer.zoo.<algo>_<buffer> of their own (FER is the files' own buffer).
SWITCHED = [name for name in buffer_names() if name not in ("uniform", "fer")]
BUFFER_KEYS = ("replay_buffer_class", "replay_buffer_kwargs")


@pytest.mark.parametrize("algo", sorted(ALGOS))
def test_each_file_has_the_paper_envs(algo):
    assert (DQN_ENVS if algo == "dqn" else PAPER_ENVS) <= set(load_entries(algo))


@pytest.mark.parametrize(("algo", "env_id"), ENTRIES)
def test_every_entry_builds_a_model(algo, env_id):
    config = parse_hyperparams(load_hyperparams(algo, env_id), {"buffer_size": 1000})  # no 1e6-row buffers
    env = make_env(env_id, config.n_envs, 0, config.normalize, True, config.env_wrapper, config.frame_stack)
    try:
        model = build_model(algo, env, config, seed=0, device="cpu")
        assert isinstance(model, ALGOS[algo])
        assert type(model.replay_buffer) is get_buffer_class(config.buffer)
        assert model.replay_buffer.buffer_size == 1000
        if config.frame_stack:  # Atari: AtariWrapper's 84x84 grey frames, stacked
            assert model.observation_space.shape == (4, 84, 84)
        if "beta1" in config.buffer_kwargs:
            assert model.replay_buffer.beta1 == pytest.approx(config.buffer_kwargs["beta1"])
        if algo == "sac" and "d_kl_max" in config.model_kwargs:
            assert model.d_kl_max == config.model_kwargs["d_kl_max"]
    finally:
        env.close()


@pytest.mark.parametrize("algo", sorted(ALGOS))
def test_rl_zoo_module_is_the_yaml_with_objects_and_class_references(algo):
    module = importlib.import_module(f"sb3_fer.zoo.{algo}")
    entries = load_entries(algo)
    assert module.hyperparams.keys() == entries.keys()
    for env_id, entry in entries.items():
        zoo = module.hyperparams[env_id]
        # A string, which rl_zoo3 evaluates to the class and keeps as a string in its config.yml.
        buffer_class = referenced_class(zoo["replay_buffer_class"], "replay_buffer_class")
        assert buffer_class is get_buffer_class(entry["replay_buffer_class"]) and issubclass(buffer_class, ReplayBuffer)
        assert isinstance(zoo.get("policy_kwargs", {}), dict) and isinstance(zoo["replay_buffer_kwargs"], dict)
        expected = {k: v for k, v in entry.items() if k not in SB3_FER_ONLY_KEYS}
        expected["replay_buffer_class"] = f"get_class_by_name('{buffer_class.__module__}.{buffer_class.__name__}')"
        for key in ("policy_kwargs", "replay_buffer_kwargs"):
            if key in entry:
                expected[key] = eval(entry[key], {"__builtins__": {}, "dict": dict})  # as rl_zoo3 would
        assert zoo == expected, env_id


@pytest.mark.parametrize("buffer", SWITCHED)
@pytest.mark.parametrize("algo", sorted(ALGOS))
def test_each_buffer_module_is_the_entries_switched_to_that_buffer(algo, buffer):
    default = importlib.import_module(f"sb3_fer.zoo.{algo}").hyperparams
    switched = importlib.import_module(f"sb3_fer.zoo.{algo}_{buffer}").hyperparams
    assert switched.keys() == default.keys()
    for env_id, entry in switched.items():
        assert referenced_class(entry["replay_buffer_class"], "replay_buffer_class") is get_buffer_class(buffer)
        assert {k: v for k, v in entry.items() if k not in BUFFER_KEYS} == {
            k: v for k, v in default[env_id].items() if k not in BUFFER_KEYS
        }
        # The entry's own buffer kwargs are FER's: the buffer gets its defaults, and ERE its run length.
        run_length = {"anneal_timesteps": int(float(entry["n_timesteps"]))} if buffer == "ere" else None
        assert entry.get("replay_buffer_kwargs") == run_length, env_id


@pytest.mark.parametrize("buffer", [None, *SWITCHED])
@pytest.mark.parametrize("algo", sorted(ALGOS))
def test_stock_sb3_accepts_the_rl_zoo_entry(algo, buffer):
    """rl_zoo3 passes the entry, less its run keys, to stock SB3: no sb3-fer-only argument may remain."""
    module = f"sb3_fer.zoo.{algo}" if buffer is None else f"sb3_fer.zoo.{algo}_{buffer}"
    entry = importlib.import_module(module).hyperparams[SMALL_ENV[algo]]
    kwargs = {k: v for k, v in entry.items() if k not in ZOO_RUN_KEYS}
    kwargs.update(buffer_size=1000, replay_buffer_class=referenced_class(entry["replay_buffer_class"], "buffer"))
    model = getattr(stable_baselines3, algo.upper())(entry["policy"], SMALL_ENV[algo], device="cpu", **kwargs)
    assert type(model.replay_buffer) is kwargs["replay_buffer_class"]


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("learning_rate:1e-3", ("learning_rate", 0.001)),  # YAML 1.1 alone would give the string "1e-3"
        ("buffer_size:1e6", ("buffer_size", 1_000_000)),
        ("gamma:0.98", ("gamma", 0.98)),
        ("ent_coef:auto", ("ent_coef", "auto")),
        ("replay_buffer_kwargs:dict(beta1=0.2)", ("replay_buffer_kwargs", "dict(beta1=0.2)")),
    ],
)
def test_parse_override_reads_numbers_as_a_shell_user_means_them(text, expected):
    assert parse_override(text) == expected


def test_ere_anneals_over_the_run_unless_told_otherwise():
    from sb3_fer.zoo.builder import build_model, make_env

    config = resolve_config("sac", "Pendulum-v1", buffer="ere", params=["buffer_size:1000"])
    config.n_timesteps = 1234
    model = build_model("sac", make_env("Pendulum-v1", 1, 0, None), config, seed=0)
    assert model.replay_buffer.anneal_timesteps == 1234
    config.buffer_kwargs = {"anneal_timesteps": 99}
    assert build_model("sac", make_env("Pendulum-v1", 1, 0, None), config, seed=0).replay_buffer.anneal_timesteps == 99


def test_buffer_modules_are_made_for_every_registered_buffer_and_only_those(monkeypatch):
    from sb3_fer.buffers import registry
    from sb3_fer.buffers.per import PERReplayBuffer
    from sb3_fer.zoo import buffer_modules

    assert sorted(buffer_modules._ALGORITHMS) == sorted(ALGOS) == sorted(p.stem for p in HYPERPARAMS_DIR.glob("*.yml"))
    for name in [*buffer_names(), "nope"]:
        expected = name not in ("fer", "nope")
        assert (buffer_modules.parse_module_name(f"sb3_fer.zoo.sac_{name}") is not None) is expected, name
    for missing in ("sb3_fer.zoo.sac_fer", "sb3_fer.zoo.sac_nope", "sb3_fer.zoo.ppo_per", "sb3_fer.zoo.nope"):
        with pytest.raises(ModuleNotFoundError):
            importlib.import_module(missing)
    # A buffer registered by a user gets its modules, with no file of its own.
    monkeypatch.setitem(registry._REGISTRY, "my_per", (PERReplayBuffer, None))
    monkeypatch.delitem(sys.modules, "sb3_fer.zoo.td3_my_per", raising=False)
    module = importlib.import_module("sb3_fer.zoo.td3_my_per")
    assert module.hyperparams == importlib.import_module("sb3_fer.zoo.td3_per").hyperparams
    assert "feed no priorities back" in module.__doc__
