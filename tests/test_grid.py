"""Grid files (``sb3-fer bench --grid``): the same runs as the flags they stand for, and clear refusals."""

import csv
import re

import pytest

from sb3_fer.benchmark.grid import load_grid
from sb3_fer.cli.main import main
from tests.test_bench import TINY_CONF


def rows(out):
    with open(out / "results.csv", newline="") as stream:
        return [{k: v for k, v in row.items() if k != "wall"} for row in csv.DictReader(stream)]


def test_a_grid_file_runs_what_its_flags_run(tmp_path):
    conf = tmp_path / "tiny.yml"
    conf.write_text(TINY_CONF)
    grid = tmp_path / "grid.yml"
    grid.write_text(
        f"algo: sac\nenvs: [Pendulum-v1]\nbuffers: [uniform, fer]\nseeds: 2\nn_timesteps: 300\neval_freq: 150\n"
        f"eval_episodes: 1\nconf: {conf}\nparams: ['gamma:0.9']\noutput: {tmp_path / 'from-grid'}\n"
    )
    assert main(["bench", "--grid", str(grid)]) == 0
    flags = ["bench", "--algo", "sac", "--env", "Pendulum-v1", "--buffers", "uniform", "fer", "--seeds", "2"]
    flags += ["-n", "300", "--eval-freq", "150", "--eval-episodes", "1", "-conf", str(conf), "-params", "gamma:0.9"]
    assert main([*flags, "-o", str(tmp_path / "from-flags")]) == 0
    assert rows(tmp_path / "from-grid") == rows(tmp_path / "from-flags")
    assert len({(r["buffer"], r["seed"]) for r in rows(tmp_path / "from-grid")}) == 4


@pytest.mark.parametrize(
    "text, message",
    [
        ("algo: sac\nenvs: [Pendulum-v1]\nbuffers: [fer]\nseeds: 1\nn_timesteps: 10\noutput: o\nsteps: 3\n",
         "unknown key(s) steps"),
        ("algo: sac\nenvs: [Pendulum-v1]\nbuffers: [fer]\nseeds: 1\noutput: o\n", "missing key(s) n_timesteps"),
        ("algo: sac\nenvs: Pendulum-v1\nbuffers: [fer]\nseeds: 1\nn_timesteps: 10\noutput: o\n",
         "envs must be a list of strings, got 'Pendulum-v1'"),
        ("algo: sac\nenvs: [Pendulum-v1]\nbuffers: [fer, fer]\nseeds: 1\nn_timesteps: 10\noutput: o\n",
         "buffers must be a non-empty list without repeats"),
        ("algo: sac\nenvs: [Pendulum-v1]\nbuffers: [fer]\nseeds: 0\nn_timesteps: 10\noutput: o\n",
         "seeds must be an integer >= 1 (seeds 0..K-1) or a list of distinct seeds >= 0, got 0"),
        ("algo: sac\nenvs: [Pendulum-v1]\nbuffers: [fer]\nseeds: [3, 3]\nn_timesteps: 10\noutput: o\n",
         "seeds must be an integer >= 1 (seeds 0..K-1) or a list of distinct seeds >= 0, got [3, 3]"),
        ("algo: sac\nenvs: [Pendulum-v1]\nbuffers: [fer]\nseeds: [-1]\nn_timesteps: 10\noutput: o\n",
         "seeds must be an integer >= 1 (seeds 0..K-1) or a list of distinct seeds >= 0, got [-1]"),
        ("algo: td3\nenvs: [Pendulum-v1]\nbuffers: [fer]\nseeds: 1\nn_timesteps: 10\noutput: o\ncritic_probe: 1\n",
         "critic_probe must be true or false, got 1"),
        ("- a list\n", "expected a mapping of keys, got list"),
    ],
)  # fmt: skip
def test_bad_grid_files_are_refused_naming_the_key(tmp_path, text, message):
    path = tmp_path / "grid.yml"
    path.write_text(text)
    with pytest.raises(ValueError, match=re.escape(f"grid file {path}: {message}")):
        load_grid(path)


def test_a_grid_may_list_its_seeds(tmp_path):
    from sb3_fer.benchmark.runner import plan_runs

    path = tmp_path / "grid.yml"
    path.write_text(
        "algo: sac\nenvs: [Walker2d-v5]\nbuffers: [uniform, fer]\nseeds: [3, 4]\nn_timesteps: 10\noutput: o\n"
    )
    grid = load_grid(path)
    assert grid.seeds == (3, 4)
    specs = plan_runs(grid.algo, grid.envs, grid.buffers, grid.seeds, grid.n_timesteps, 10)
    assert [(spec.buffer, spec.seed) for spec in specs] == [("uniform", 3), ("fer", 3), ("uniform", 4), ("fer", 4)]


def test_bench_refuses_grid_flags_beside_a_grid_in_one_line(tmp_path, capsys):
    grid = tmp_path / "grid.yml"
    grid.write_text("algo: sac\nenvs: [Pendulum-v1]\nbuffers: [fer]\nseeds: 1\nn_timesteps: 10\noutput: o\n")
    assert main(["bench", "--grid", str(grid), "--env", "Hopper-v5", "--seeds", "2"]) == 2
    assert (
        capsys.readouterr().err.strip() == f"sb3-fer bench: error: --grid {grid} defines the runs: drop --env, --seeds"
    )
    assert main(["bench", "--env", "Pendulum-v1", "-o", str(tmp_path / "x")]) == 2
    assert "-n is required (or give a --grid file)" in capsys.readouterr().err


def test_a_grid_turns_the_critic_probe_on_and_refuses_the_flag_beside_it(tmp_path, monkeypatch, capsys):
    import sb3_fer.benchmark.runner as runner

    planned = []
    monkeypatch.setattr(runner, "run_benchmark", lambda specs, *args, **kwargs: planned.extend(specs) or [])
    grid = tmp_path / "grid.yml"
    text = "algo: td3\nenvs: [Pendulum-v1]\nbuffers: [uniform, fer]\nseeds: 1\nn_timesteps: 10\neval_freq: 5\n"
    text += f"output: {tmp_path / 'o'}\n"
    grid.write_text(text + "critic_probe: true\n")
    assert main(["bench", "--grid", str(grid)]) == 0
    assert [(spec.buffer, spec.critic_probe) for spec in planned] == [("uniform", True), ("fer", True)]
    planned.clear()
    grid.write_text(text)
    assert main(["bench", "--grid", str(grid)]) == 0
    assert [spec.critic_probe for spec in planned] == [False, False]
    assert main(["bench", "--grid", str(grid), "--critic-probe"]) == 2
    assert capsys.readouterr().err.strip().endswith(f"--grid {grid} defines the runs: drop --critic-probe")
    grid.write_text(text.replace("td3", "sac") + "critic_probe: true\n")
    assert main(["bench", "--grid", str(grid)]) == 2
    assert "--critic-probe measures TD3 and DDPG critics, not --algo sac" in capsys.readouterr().err
