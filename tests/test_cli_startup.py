"""``sb3-fer --help`` and ``--version`` answer without importing torch or SB3 (issue #24: 6-8 s before).

Each case runs in a fresh interpreter, as the console script does: in this one pytest's other tests
have imported torch long before.
"""

import argparse
import json
import subprocess
import sys
from importlib import metadata

import pytest

import sb3_fer
from sb3_fer.algorithms import ALGOS
from sb3_fer.cli.common import ALGORITHMS
from sb3_fer.cli.main import build_parser

HEAVY = ("torch", "stable_baselines3")

# Runs `sb3-fer ARGS` in-process and reports its exit code, its stdout and which HEAVY modules it imported.
PROBE = f"""
import contextlib, io, json, sys
import sb3_fer.cli.main as cli
code = None
with contextlib.redirect_stdout(io.StringIO()) as out:
    try:
        cli.main(sys.argv[1:])
    except SystemExit as stop:
        code = stop.code
print(json.dumps({{"code": code, "out": out.getvalue(), "heavy": [m for m in {HEAVY!r} if m in sys.modules]}}))
"""


def _verbs() -> list[str]:
    (subcommands,) = [a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)]
    return sorted(subcommands.choices)


def _probe(*argv: str) -> dict:
    done = subprocess.run([sys.executable, "-c", PROBE, *argv], capture_output=True, text=True, timeout=120, check=True)
    return json.loads(done.stdout.splitlines()[-1])


@pytest.mark.parametrize("argv", [["--help"], *([verb, "--help"] for verb in _verbs())], ids=" ".join)
def test_help_imports_neither_torch_nor_sb3(argv):
    result = _probe(*argv)
    assert result["code"] == 0
    assert result["out"].startswith(f"usage: sb3-fer {argv[0] if len(argv) > 1 else ''}".rstrip())
    assert result["heavy"] == [], f"sb3-fer {' '.join(argv)} imported {result['heavy']}"


def test_top_level_help_names_every_algorithm_of_train():
    assert "train SAC/TD3/DDPG/DQN with" in _probe("--help")["out"].replace("\n", " ").replace("  ", "")


def test_version_is_the_installed_one_without_torch():
    result = _probe("--version")
    assert result["code"] == 0 and result["heavy"] == []
    assert result["out"] == f"sb3-fer {sb3_fer.__version__}\n"
    assert sb3_fer.__version__ == metadata.version("sb3-fer")  # the constant has not drifted from pyproject


def test_import_sb3_fer_is_light_and_its_names_load_on_first_use():
    code = f"""
import sys
import sb3_fer
light = [m for m in {HEAVY!r} if m in sys.modules]
# The registry is filled by whatever reaches it first, here the package-level function.
names = sb3_fer.buffer_names()
from sb3_fer import *
holes = [n for n in sb3_fer.__all__ if getattr(sb3_fer, n, None) is None]
print(light, "fer" in names and "per" in names, SAC.__module__, holes)
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    assert done.stdout.split() == ["[]", "True", "sb3_fer.algorithms.sac", "[]"]


def test_lazy_names_are_the_subpackages_objects():
    from sb3_fer import algorithms, buffers

    for name in sb3_fer.__all__:
        if name != "__version__":
            home = algorithms if name in ("DDPG", "DQN", "SAC", "TD3") else buffers
            assert getattr(sb3_fer, name) is getattr(home, name), name
    with pytest.raises(AttributeError, match="module 'sb3_fer' has no attribute 'NoSuchBuffer'"):
        sb3_fer.NoSuchBuffer  # noqa: B018


def test_parser_algorithms_are_the_package_algorithms():
    assert ALGORITHMS == tuple(sorted(ALGOS))


# Runs `sb3-fer ARGS` in-process and reports its exit code, its stderr and which of LOADED it imported.
LOADED = (*HEAVY, "pandas", "scipy", "matplotlib", "optuna", "gymnasium")
ERROR_PROBE = f"""
import contextlib, io, json, sys
import sb3_fer.cli.main as cli
with contextlib.redirect_stderr(io.StringIO()) as err:
    try:
        code = cli.main(sys.argv[1:])
    except SystemExit as stop:
        code = stop.code
print(json.dumps({{"code": code, "err": err.getvalue(), "loaded": [m for m in {LOADED!r} if m in sys.modules]}}))
"""
TRAIN = ["train", "--algo", "sac", "--env", "Pendulum-v1"]
TUNE = ["tune", "--algo", "sac", "--env", "Pendulum-v1", "-n", "100", "--n-trials", "1"]
BENCH = ["bench", "--env", "Pendulum-v1", "-n", "1000", "--eval-freq", "500", "-o", "out"]


@pytest.mark.parametrize(
    "argv, message",
    [
        ([*TRAIN, "-n", "-5"], "--n-timesteps must be >= 1, got -5"),
        ([*TRAIN, "--checkpoint-freq", "-1"], "--checkpoint-freq must be >= 0"),
        ([*TRAIN, "--seed", "-1"], "--seed must be >= 0, got -1"),
        ([*TRAIN, "--device", "foo"], "--device must be a torch device"),
        ([*TRAIN, "--buffer", "nope"], "--buffer: unknown buffer 'nope'"),
        ([*TUNE, "--n-evaluations", "0"], "--n-evaluations must be positive, got 0"),
        ([*TUNE, "-v", "7"], "-v/--verbose must be 0, 1 or 2, got 7"),
        ([*BENCH, "--jobs", "0"], "--jobs must be >= 1, got 0"),
        ([*BENCH, "--buffers", "nope"], "--buffers: unknown buffer 'nope'"),
        ([*BENCH, "--gpus-per-run", "1"], "--gpus-per-run needs --ray"),
        (["report", "no-such-dir", "-o", "out", "--final-evals", "0"], "final_evals must be >= 1, got 0"),
        (["report", "no-such-dir", "-o", "out"], "no-such-dir: no such directory"),
        (["sampling-frequency", "-N", "5"], "--n-rows must be >= 10, got 5"),
        (["sampling-frequency", "--samplers", "nope"], "unknown sampler 'nope'"),
    ],
    ids=lambda value: " ".join(value) if isinstance(value, list) else "",
)
def test_flag_errors_exit_2_before_torch_sb3_pandas_or_matplotlib_load(tmp_path, argv, message):
    """What the flags alone tell is said before the seconds those imports take (3 s for `train -n -5`)."""
    done = subprocess.run(
        [sys.executable, "-c", ERROR_PROBE, *argv],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
        cwd=tmp_path,
    )
    result = json.loads(done.stdout.splitlines()[-1])
    assert result["code"] == 2
    assert len(result["err"].splitlines()) == 1 and message in result["err"], result["err"]
    assert result["loaded"] == [], f"sb3-fer {' '.join(argv)} imported {result['loaded']} before refusing"


def test_the_lists_the_flags_are_checked_against_are_the_packages():
    import torch

    from sb3_fer.buffers import buffer_names
    from sb3_fer.cli.common import BUFFERS, TORCH_DEVICE_TYPES

    assert list(BUFFERS) == buffer_names()  # also sampling-frequency's --samplers (every registered buffer)
    with pytest.raises(RuntimeError, match="Expected one of") as refused:
        torch.device("no_such_type")
    listed = str(refused.value).split("Expected one of ")[1].split(" device type")[0]
    assert TORCH_DEVICE_TYPES == tuple(listed.split(", "))


@pytest.mark.parametrize("device", ["cpu", "cuda", "cuda:0", "cuda:12", "mps", "meta", "xpu:1"])
def test_devices_torch_takes_are_taken(device):
    import torch

    from sb3_fer.cli.common import check_device

    torch.device(device)
    check_device(device)


@pytest.mark.parametrize("device", ["foo", "CPU", "cuda:01", "cuda:-1", "cuda:0 ", "cuda:1:2", ":0", ""])
def test_devices_torch_refuses_are_refused(device):
    import torch

    from sb3_fer.cli.common import check_device

    with pytest.raises(RuntimeError):
        torch.device(device)
    with pytest.raises(ValueError, match=f"--device must be a torch device .*, got {device!r}"):
        check_device(device)
