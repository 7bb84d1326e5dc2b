"""Every committed grid file still makes the runs committed under its output: a grid is how its runs are redone.

For each ``benchmarks/grids/*.yml`` and each finished run of its output that records its settings, the run the
grid asks for now is resolved (no training) and its hyperparameters compared with the recorded ones. A change of
an entry, a variant or the resolution that would give a grid's rerun other hyperparameters than its committed
runs fails here, naming the grid, the run and the setting (the bench itself would refuse such a rerun, or
start runs that no longer belong to that grid's reading).
"""

import itertools
from pathlib import Path

import pytest

from sb3_fer.benchmark.grid import load_grid
from sb3_fer.benchmark.results_dir import ResultsDir
from sb3_fer.benchmark.spec import RunSpec
from sb3_fer.settings import differences

ROOT = Path(__file__).resolve().parents[1]
GRIDS = sorted((ROOT / "benchmarks" / "grids").glob("*.yml"))


def committed_runs(grid):
    for _, summary in ResultsDir(ROOT / grid.output).summaries():
        if summary.get("settings") and summary["algo"] == grid.algo and summary["buffer"] in grid.buffers:
            if summary["env"] in grid.envs:
                yield summary


@pytest.mark.parametrize("path", GRIDS, ids=[path.name for path in GRIDS])
def test_a_grid_resolves_to_the_hyperparameters_of_its_committed_runs(path, monkeypatch):
    monkeypatch.chdir(ROOT)  # a grid's conf and output are relative to the repository root
    grid = load_grid(path)
    for summary in committed_runs(grid):
        spec = RunSpec(
            summary["env"], grid.algo, summary["buffer"], summary["seed"], grid.n_timesteps, grid.eval_freq,
            grid.eval_episodes, grid.conf, grid.params, grid.critic_probe,
        )  # fmt: skip
        recorded = summary["settings"]["hyperparameters"]
        assert differences(recorded, spec.resolve().settings["hyperparameters"]) == [], spec.run_id


@pytest.mark.parametrize("path", GRIDS, ids=[path.name for path in GRIDS])
def test_every_run_of_a_grid_resolves(path, monkeypatch):
    # The grids not run yet too: a conf path, an env, a buffer or a -params entry that no longer resolves
    # fails here, before a long run is queued on it.
    monkeypatch.chdir(ROOT)
    grid = load_grid(path)
    for env, buffer in itertools.product(grid.envs, grid.buffers):
        spec = RunSpec(
            env, grid.algo, buffer, 0, grid.n_timesteps, grid.eval_freq, grid.eval_episodes, grid.conf, grid.params
        )
        assert spec.resolve().config.n_timesteps == grid.n_timesteps


def test_the_committed_grids_have_runs_to_compare():
    checked = sum(1 for path in GRIDS for _ in committed_runs(load_grid(path)))
    assert checked >= 100  # 118 finished runs recorded their settings when this test was written
