"""The install extras: the command line without them says which ``pip install`` to run, in one line.

``sb3_fer.cli.extras.EXTRA_OF_MODULE`` is checked against the extras of the installed sb3-fer (pyproject.toml's)
through the distributions' top-level modules, and the console entry point is run with the lab's (or Ray's) packages
made unimportable by ``test_core_install``'s import hook.
"""

import json
import re
import subprocess
import sys
from importlib import metadata

import pytest
from packaging.requirements import Requirement
from test_core_install import HOOK

from sb3_fer.cli.extras import EXTRA_OF_MODULE


def _requirement_names(extra: str) -> set[str]:
    """Distributions an extra requires itself (not through another extra of sb3-fer), as installed
    (``make setup`` reinstalls when pyproject.toml changes)."""
    names = set()
    for line in metadata.requires("sb3-fer") or []:
        requirement = Requirement(line)
        if requirement.marker is None or not requirement.marker.evaluate({"extra": extra}):
            continue
        if requirement.name == "sb3-fer":
            continue
        # gymnasium[mujoco] stands for the mujoco distribution: gymnasium itself is a core requirement.
        name = "mujoco" if (requirement.name, requirement.extras) == ("gymnasium", {"mujoco"}) else requirement.name
        names.add(metadata.metadata(name)["Name"].lower().replace("_", "-"))
    return names


@pytest.mark.parametrize("extra", ["lab", "ray", "zoo"])
def test_every_module_named_is_provided_by_its_extra_and_every_requirement_named(extra):
    providers = metadata.packages_distributions()
    named = {module for module, its in EXTRA_OF_MODULE.items() if its == extra}
    required = _requirement_names(extra)
    provided_by = {module: {d.lower().replace("_", "-") for d in providers.get(module, [])} for module in named}
    for module, dists in provided_by.items():
        assert dists & required, (
            f"{module} is said to come with [{extra}], but its distribution {dists} is not required there"
        )
    covered = set().union(*provided_by.values())
    # requests: rl_zoo3 imports it without declaring it; sb3_fer never does.
    assert required - covered <= {"requests"}, f"[{extra}] requires {required - covered}, which EXTRA_OF_MODULE lacks"


def _run_cli(blocked, argv):
    script = HOOK + f"\nfrom sb3_fer.cli.main import main\nsys.exit(main({argv!r}))\n"
    return subprocess.run(
        [sys.executable, "-c", script, json.dumps(blocked)], capture_output=True, text=True, timeout=300, check=False
    )


def test_without_the_lab_the_command_line_says_what_to_install_in_one_line():
    blocked = [module for module, extra in EXTRA_OF_MODULE.items() if extra == "lab"]
    done = _run_cli(blocked, ["train", "--algo", "sac", "--env", "Pendulum-v1"])
    assert done.returncode == 2, done.stderr[-2000:]
    assert done.stderr.count("\n") == 1, done.stderr
    assert re.fullmatch(
        r"sb3-fer: error: this needs the 'lab' extra \(\w+ is not installed\): pip install 'sb3-fer\[lab\]'\n",
        done.stderr,
    )


def test_bench_ray_without_ray_names_the_ray_extra(tmp_path):
    argv = ["bench", "--algo", "sac", "--env", "Pendulum-v1", "--buffers", "uniform", "-n", "100", "--eval-freq", "50"]
    argv += ["-params", "learning_starts:50"]
    done = _run_cli(["ray"], [*argv, "--seeds", "1", "--ray", "", "-o", str(tmp_path / "out")])
    assert done.returncode == 2, done.stderr[-2000:]
    assert done.stderr.splitlines()[-1] == (
        "sb3-fer bench: error: this needs the 'ray' extra (ray is not installed): pip install 'sb3-fer[ray]'"
    )
