"""What the tools refuse, and the numbers they never write (issue #24's findings, each as it was found)."""

import json
import math

import pytest

import sb3_fer
from sb3_fer.buffers import registry
from sb3_fer.cli.main import main

TRAIN = ["train", "--algo", "sac", "--env", "Pendulum-v1", "-n", "500", "--no-progress-bar"]
ENT_COEF = "ent_coef must be a number >= 0, 'auto' or 'auto_X' with X > 0"
# SB3 fails on auto_abc and auto_0 with a bare float or assertion error, and reads autoabc as "auto".
ENT_COEF_VALUES = ["abc", "auto_abc", "auto_0", "autoabc"]


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--seed", "-1"], "--seed must be >= 0, got -1"),
        (["--device", "foo"], "--device must be a torch device"),
        (["-v", "9"], "-v/--verbose must be 0, 1 or 2, got 9"),
        (["-params", "learning_rate:abc"], "learning_rate must be a number, got 'abc'"),
        *((["-params", f"ent_coef:{value}"], f"{ENT_COEF}, got '{value}'") for value in ENT_COEF_VALUES),
        (["-params", "n_envs:two"], "n_envs must be an integer, got 'two'"),
        (["-params", "train_freq:0"], "train_freq must be an integer >= 1, got 0"),
        (["-params", "gradient_steps:0"], "gradient_steps=0: the run would never train"),
        (["-params", "n_steps:0"], "n_steps must be an integer >= 1, got 0"),
        (["-params", "n_steps:-3"], "n_steps must be an integer >= 1, got -3"),
        (["-params", "tau:-1"], "tau must be a finite number in (0, 1], got -1"),
    ],
)
def test_train_refuses_in_one_line(tmp_path, capsys, extra, message):
    assert main([*TRAIN, "-f", str(tmp_path), *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err, err
    assert not list(tmp_path.glob("sac/*")), "a refused run left a run folder behind"


PENDULUM = "Pendulum-v1:\n  policy: MlpPolicy\n"


@pytest.mark.parametrize(
    "text, message",
    [
        (f"{PENDULUM}  n_timesteps: abc\n", "n_timesteps must be an integer, got 'abc'"),
        (f"{PENDULUM}  n_timesteps: 1000\n  n_envs: two\n", "n_envs must be an integer, got 'two'"),
        ("Pendulum-v1: 5\n", "must be a mapping of hyperparameters, got 5"),
    ],
    ids=["n_timesteps", "n_envs", "not-a-mapping"],
)
def test_train_names_the_entry_and_key_of_a_bad_file_value(tmp_path, capsys, text, message):
    conf = tmp_path / "conf.yml"
    conf.write_text(text)
    assert main([*TRAIN, "-f", str(tmp_path), "-conf", str(conf)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"entry 'Pendulum-v1' of {conf}" in err and message in err, err
    assert not list(tmp_path.glob("sac/*")), "a refused run left a run folder behind"


def test_file_values_that_yaml_leaves_strings_are_still_numbers(tmp_path):
    from sb3_fer.zoo.resolve import resolve_config

    conf = tmp_path / "conf.yml"
    conf.write_text(f"{PENDULUM}  n_timesteps: 1e4\n  n_envs: '2'\n")  # YAML 1.1 reads 1e4 as a string too
    config = resolve_config("sac", "Pendulum-v1", str(conf))
    assert (config.n_timesteps, config.n_envs) == (10_000, 2)


def test_algorithms_refuse_n_steps_below_one():
    with pytest.raises(ValueError, match="n_steps must be an integer >= 1, got -3"):
        sb3_fer.SAC("MlpPolicy", "Pendulum-v1", n_steps=-3, replay_buffer_class=sb3_fer.FERReplayBuffer)


@pytest.mark.parametrize(
    "extra, message",
    [
        (["-n", "1200"], "--eval-freq 5000 > -n 1200: no evaluation would fall inside the run"),
        (["-n", "1200", "--eval-freq", "500", "--eval-episodes", "0"], "--eval-episodes must be >= 1, got 0"),
        (["-n", "1200", "--eval-freq", "500", "--buffers", "cer", "cer"], "--buffers names cer more than once"),
    ],
)
def test_bench_refuses_in_one_line(tmp_path, capsys, extra, message):
    assert main(["bench", "--env", "Pendulum-v1", "-o", str(tmp_path / "out"), *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err, err


def test_bench_always_evaluates_the_last_step(tmp_path):
    out = tmp_path / "out"
    argv = ["bench", "--env", "Pendulum-v1", "--buffers", "uniform", "--seeds", "1", "-n", "1300"]
    argv += ["--eval-freq", "500", "--eval-episodes", "1", "-o", str(out), "-params", "learning_starts:300"]
    assert main([*argv, "batch_size:32", "policy_kwargs:dict(net_arch=[16])"]) == 0
    lines = (out / "results.csv").read_text().splitlines()[1:]
    assert [int(line.split(",")[4]) for line in lines] == [0, 500, 1000, 1300]
    (summary,) = [json.loads(p.read_text(), parse_constant=lambda c: pytest.fail(c)) for p in out.glob("runs/*")]
    assert "final_return" not in summary  # the report's name for the mean of the last evaluations
    assert math.isfinite(summary["last_evaluation_return"])
    assert summary["last_evaluation_return"] == pytest.approx(float(lines[-1].split(",")[5]), abs=1e-4)


def test_registry_names_are_case_insensitive_and_not_replaced_by_accident():
    try:
        sb3_fer.register_buffer("MyBuf", sb3_fer.CERReplayBuffer)
        assert sb3_fer.get_buffer_class("MyBuf") is sb3_fer.get_buffer_class("mybuf") is sb3_fer.CERReplayBuffer
        with pytest.raises(ValueError, match="'MYBUF' is already registered"):
            sb3_fer.register_buffer("MYBUF", sb3_fer.EREReplayBuffer)
        sb3_fer.register_buffer("mybuf", sb3_fer.EREReplayBuffer, overwrite=True)
        assert sb3_fer.get_buffer_class("MyBuf") is sb3_fer.EREReplayBuffer
    finally:
        registry._REGISTRY.pop("mybuf", None)


def test_version_flag(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--version"])
    assert exit_info.value.code == 0
    assert capsys.readouterr().out.strip() == f"sb3-fer {sb3_fer.__version__}"


def test_sampling_frequency_refuses_an_output_that_is_not_a_png(tmp_path, capsys):
    assert main(["sampling-frequency", "-N", "100", "-o", str(tmp_path)]) == 2
    assert "-o must name a .png file" in capsys.readouterr().err
    assert not list(tmp_path.parent.glob(f"{tmp_path.name}.png"))


def test_report_refuses_a_baseline_without_runs(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["bench", "--env", "Pendulum-v1", "--buffers", "uniform", "--seeds", "1", "-n", "300", "--eval-freq", "150"]
    argv += [
        "--eval-episodes",
        "1",
        "-o",
        str(out),
        "-params",
        "learning_starts:100",
        "policy_kwargs:dict(net_arch=[8])",
    ]
    assert main(argv) == 0
    capsys.readouterr()
    assert main(["report", str(out), "-o", str(tmp_path / "report"), "--baseline", "foo"]) == 2
    assert "baseline 'foo' has no runs here (buffers: uniform)" in capsys.readouterr().err


def test_n_step_buffers_need_the_algorithms_gamma():
    from stable_baselines3 import SAC

    with pytest.raises(ValueError, match=r"n_steps=3 needs the algorithm's gamma"):
        SAC(
            "MlpPolicy", "Pendulum-v1", replay_buffer_class=sb3_fer.FERReplayBuffer, replay_buffer_kwargs={"n_steps": 3}
        )
    model = SAC(
        "MlpPolicy", "Pendulum-v1", gamma=0.9, replay_buffer_class=sb3_fer.FERReplayBuffer,
        replay_buffer_kwargs={"n_steps": 3, "gamma": 0.9},
    )  # fmt: skip
    assert model.replay_buffer.gamma == 0.9
    assert sb3_fer.SAC("MlpPolicy", "Pendulum-v1", gamma=0.9, n_steps=3).replay_buffer.gamma == 0.9


@pytest.mark.parametrize(
    "argv, message",
    [
        (["bench", "--seeds", "x"], "sb3-fer bench: error: argument --seeds: invalid int value: 'x'"),
        (["train", "--algo", "sac"], "sb3-fer train: error: the following arguments are required: --env"),
        (["frobnicate"], "sb3-fer: error: argument COMMAND: invalid choice: 'frobnicate'"),
    ],
)
def test_argparse_errors_are_one_line(capsys, argv, message):
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(message), err


@pytest.mark.parametrize("override", ["per", "get_class_by_name('sb3_fer.buffers.per.PERReplayBuffer')"])
def test_train_refuses_a_params_buffer_that_contradicts_the_buffer_flag(tmp_path, capsys, override):
    # The -params value used to win without a word: `--buffer uniform` trained PER.
    argv = [*TRAIN, "-f", str(tmp_path), "--buffer", "uniform", "-params", f"replay_buffer_class:{override}"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    expected = f"--buffer/--buffers uniform and -params replay_buffer_class:{override} name different buffers"
    assert len(err.splitlines()) == 1 and expected in err, err
    assert not list(tmp_path.glob("sac/*")), "a refused run left a run folder behind"


def test_bench_refuses_a_params_buffer_that_contradicts_the_buffers_flag(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["bench", "--env", "Pendulum-v1", "--buffers", "uniform", "--seeds", "1", "-n", "300", "--eval-freq", "150"]
    assert main([*argv, "-o", str(out), "-params", "learning_starts:100", "replay_buffer_class:per"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "uniform and -params replay_buffer_class:per name different" in err, err
    assert not (out / "results.csv").exists()


@pytest.mark.parametrize(
    "buffer, override, expected",
    [
        ("per", "per", "per"),
        ("PER", "per", "per"),
        ("per", "get_class_by_name('sb3_fer.buffers.per.PERReplayBuffer')", "per"),
        ("fer-paper", "fer", "fer"),  # a variant counts as its buffer
    ],
)
def test_a_params_buffer_that_agrees_with_the_buffer_flag_is_taken(buffer, override, expected):
    from sb3_fer.zoo.resolve import resolve_config

    config = resolve_config("sac", "Pendulum-v1", None, buffer, [f"replay_buffer_class:{override}"])
    assert config.buffer == expected


def test_an_unknown_buffer_beside_a_params_buffer_is_reported_as_unknown():
    from sb3_fer.zoo.resolve import resolve_config

    with pytest.raises(ValueError, match="unknown replay buffer 'pre'"):
        resolve_config("sac", "Pendulum-v1", None, "per", ["replay_buffer_class:pre"])


# Pendulum-v1 seen through tests.helpers.DictObservation: a Dict-observation env that needs no download.
DICT_PENDULUM = (
    "Pendulum-v1:\n  policy: MultiInputPolicy\n  n_timesteps: 300\n  learning_starts: 100\n"
    "  policy_kwargs: dict(net_arch=[8])\n  env_wrapper: tests.helpers.DictObservation\n"
)


@pytest.mark.parametrize("buffer, buffer_class", [("fer", "FERDictReplayBuffer"), ("uniform", "DictReplayBuffer")])
def test_train_refuses_n_steps_on_dict_observations(tmp_path, capsys, buffer, buffer_class):
    # It trained 1-step with SB3's "n_steps is ignored" warning, and config.yml said n_steps: 3.
    conf = tmp_path / "conf.yml"
    conf.write_text(DICT_PENDULUM)
    argv = ["train", "--algo", "sac", "--env", "Pendulum-v1", "--no-progress-bar", "--eval-freq", "0"]
    argv += ["-f", str(tmp_path / "logs"), "-conf", str(conf), "--buffer", buffer, "-params", "n_steps:3"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"n_steps=3 cannot take effect with {buffer_class}" in err, err
    assert "Dict observations" in err
    assert not list((tmp_path / "logs").glob("sac/*")), "a refused run left a run folder behind"


@pytest.mark.parametrize("algo", ["SAC", "TD3"])
@pytest.mark.parametrize("buffer_class", [None, "DictReplayBuffer", "FERDictReplayBuffer"])
def test_algorithms_refuse_n_steps_that_a_dict_buffer_cannot_compute(algo, buffer_class):
    import gymnasium as gym
    from stable_baselines3.common.buffers import DictReplayBuffer

    from tests.helpers import DictObservation

    classes = {None: None, "DictReplayBuffer": DictReplayBuffer, "FERDictReplayBuffer": sb3_fer.FERDictReplayBuffer}
    # None: SB3 picks DictReplayBuffer, and used to fail on a bare assertion.
    with pytest.raises(ValueError, match=rf"n_steps=3 cannot take effect with {buffer_class or 'DictReplayBuffer'}"):
        getattr(sb3_fer, algo)(
            "MultiInputPolicy", DictObservation(gym.make("Pendulum-v1")), n_steps=3,
            replay_buffer_class=classes[buffer_class],
        )  # fmt: skip


def test_algorithms_refuse_n_steps_with_sb3s_one_step_buffer():
    from stable_baselines3.common.buffers import ReplayBuffer

    with pytest.raises(ValueError, match=r"n_steps=3 cannot take effect with ReplayBuffer, which would train 1-step"):
        sb3_fer.SAC("MlpPolicy", "Pendulum-v1", n_steps=3, replay_buffer_class=ReplayBuffer)


# SB3 says n_steps is ignored whenever a class is given, its own NStepReplayBuffer included: here it is not.
@pytest.mark.filterwarnings("ignore:`n_steps=3` is ignored:UserWarning")
def test_an_n_step_model_on_sb3s_n_step_buffer_still_builds_and_reloads(tmp_path):
    from stable_baselines3.common.buffers import NStepReplayBuffer

    settings = {"buffer_size": 500, "policy_kwargs": {"net_arch": [8]}}
    model = sb3_fer.SAC("MlpPolicy", "Pendulum-v1", n_steps=3, gamma=0.9, **settings)
    # After construction replay_buffer_class is NStepReplayBuffer, configured by replay_buffer_kwargs.
    model.save(tmp_path / "model.zip")
    for buffer in (model.replay_buffer, sb3_fer.SAC.load(tmp_path / "model.zip").replay_buffer):
        assert isinstance(buffer, NStepReplayBuffer) and (buffer.n_steps, buffer.gamma) == (3, 0.9)
    configured = sb3_fer.SAC(
        "MlpPolicy", "Pendulum-v1", n_steps=3, replay_buffer_class=NStepReplayBuffer,
        replay_buffer_kwargs={"n_steps": 3, "gamma": 0.99}, **settings,
    )  # fmt: skip
    assert configured.replay_buffer.n_steps == 3


def test_uniform_buffer_with_n_steps_from_a_config_is_sb3s_n_step_buffer():
    # `train --buffer uniform -params n_steps:3` built SB3's ReplayBuffer, which trained 1-step.
    from stable_baselines3.common.buffers import NStepReplayBuffer

    from sb3_fer.zoo.builder import build_model, make_env_pair
    from sb3_fer.zoo.resolve import resolve_config

    params = ["n_steps:3", "gamma:0.9", "buffer_size:500", "policy_kwargs:dict(net_arch=[8])"]
    config = resolve_config("sac", "Pendulum-v1", None, "uniform", params)
    env, _ = make_env_pair("Pendulum-v1", config, 0, with_eval=False)
    buffer = build_model("sac", env, config, seed=0).replay_buffer
    assert type(buffer) is NStepReplayBuffer and (buffer.n_steps, buffer.gamma) == (3, 0.9)
    assert config.to_dict()["n_steps"] == 3 and config.to_dict()["replay_buffer_class"] == "uniform"


@pytest.mark.parametrize("name", [name for name in sb3_fer.buffer_names() if name != "uniform"])
def test_stock_algorithms_n_step_buffers_need_the_algorithms_gamma(name):
    from stable_baselines3 import SAC

    buffer_class = sb3_fer.get_buffer_class(name)
    with pytest.raises(ValueError, match=r"n_steps=3 needs the algorithm's gamma"):
        SAC("MlpPolicy", "Pendulum-v1", buffer_size=500, replay_buffer_class=buffer_class,
            replay_buffer_kwargs={"n_steps": 3})  # fmt: skip


@pytest.mark.parametrize(
    "verb, flag",
    [("train", "-f"), ("train", "-tb"), ("bench", "-o"), ("bench", "-o-below"), ("report", "-o")],
)
def test_an_output_folder_that_cannot_be_one_is_refused_in_one_line(tmp_path, capsys, verb, flag):
    """A file where a folder should be (or under it): named with the flag, exit 2, no OSError traceback."""
    afile = tmp_path / "afile"
    afile.write_text("")
    target = afile / "below" if flag.endswith("below") else afile
    if verb == "train":
        folder = ["-f", str(target)] if flag == "-f" else ["-f", str(tmp_path / "logs"), "-tb", str(target)]
        argv = [*TRAIN, *folder]
    elif verb == "report":
        (tmp_path / "bench").mkdir()
        (tmp_path / "bench" / "results.csv").write_text(
            "env,algo,buffer,seed,step,return,wall\nA,sac,fer,0,0,1.0,0.1\n"
        )
        argv = ["report", str(tmp_path / "bench"), "-o", str(target)]
    else:
        argv = ["bench", "--algo", "sac", "--env", "Pendulum-v1", "--buffers", "uniform", "-n", "1200"]
        argv += ["--eval-freq", "600", "-o", str(target)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    name = {"-f": "-f/--log-folder", "-tb": "-tb/--tensorboard-log"}.get(flag, "-o/--output")
    assert len(err.splitlines()) == 1 and f"{name} '{target}'" in err and "not a directory" in err, err


def test_an_os_error_on_a_named_path_is_one_line_with_exit_2(tmp_path, capsys):
    # /proc refuses new directories with ENOENT: only creating the folder can tell.
    assert main([*TRAIN, "-f", "/proc/sb3-fer-test", "-params", "learning_starts:100"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.splitlines()[-1].startswith("sb3-fer train: error: [Errno") and "/proc/sb3-fer-test" in err
    assert "Traceback" not in err
