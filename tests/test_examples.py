"""Every script in examples/ runs end to end on a few hundred steps (their main() imported, not a subprocess)."""

import importlib.util
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SMOKE = ["--steps", "300", "--learning-starts", "100", "--eval-episodes", "1"]
SMOKE_200 = ["--steps", "200", "--learning-starts", "100", "--eval-episodes", "1"]  # highway-env steps are slow
CASES = {
    "stock_sac_fer_hopper": ("Hopper-v5, stock SAC + FER:", SMOKE),
    "sac_fer_kl_ant": ("Ant-v5, SAC-FER with KL term:", SMOKE),
    "td3_per_halfcheetah": ("HalfCheetah-v5, TD3 + PER:", SMOKE),
    "sac_fer_racetrack": ("racetrack-v1, SAC-FER:", SMOKE_200),
    "dqn_per_cartpole": ("CartPole-v1, DQN + PER, 3-step returns:", ["--steps", "600", "--learning-starts", "100"]),
    "tune_beta1": ("wrote", ["--steps", "300", "--trials", "2", "--learning-starts", "100", "--eval-episodes", "1"]),
}


def load_example(name):
    spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_examples_exist():
    assert {path.stem for path in EXAMPLES.glob("*.py")} >= set(CASES)


@pytest.mark.filterwarnings("ignore:rich is experimental")
@pytest.mark.parametrize("name", sorted(CASES))
def test_example_runs(name, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)  # tune_beta1 writes logs/tune/ under the working directory
    expected, argv = CASES[name]
    assert not load_example(name).main(argv)
    captured = capsys.readouterr()
    assert expected in captured.out + captured.err
    if name == "tune_beta1":
        assert (tmp_path / "logs" / "tune" / "best_sac_Pendulum-v1.yml").is_file()
