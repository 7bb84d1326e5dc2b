"""Every committed grid file still makes the runs committed under its output: a grid is how its runs are redone.

For each ``benchmarks/grids/*.yml`` and each finished run of its output that records its settings, the run the
grid asks for now is resolved (no training) and its hyperparameters compared with the recorded ones. A change of
an entry, a variant or the resolution that would give a grid's rerun other hyperparameters than its committed
runs fails here, naming the grid, the run and the setting (the bench itself would refuse such a rerun, or
start runs that no longer belong to that grid's reading).
"""

from pathlib import Path

import pytest

from sb3_fer.benchmark.grid import Grid, load_grid
from sb3_fer.benchmark.results_dir import ResultsDir
from sb3_fer.benchmark.runner import plan_runs
from sb3_fer.benchmark.schema import run_id
from sb3_fer.benchmark.spec import RunSpec
from sb3_fer.settings import differences

ROOT = Path(__file__).resolve().parents[1]
GRIDS = sorted((ROOT / "benchmarks" / "grids").glob("*.yml"))


def grid_runs(grid: Grid) -> dict[str, RunSpec]:
    """The runs ``sb3-fer bench --grid`` plans for ``grid``, by run id."""
    specs = plan_runs(
        grid.algo, grid.envs, grid.buffers, grid.seeds, grid.n_timesteps, grid.eval_freq, grid.eval_episodes,
        conf=grid.conf, params=grid.params, critic_probe=grid.critic_probe,
    )  # fmt: skip
    return {spec.run_id: spec for spec in specs}


def committed_runs(grid: Grid):
    """The grid's runs finished under its output that recorded their settings, with the spec each is now."""
    planned = grid_runs(grid)
    for _, summary in ResultsDir(ROOT / grid.output).summaries():
        spec = planned.get(run_id(summary["env"], summary["algo"], summary["buffer"], summary["seed"]))
        if spec is not None and summary.get("settings"):
            yield summary, spec


@pytest.mark.parametrize("path", GRIDS, ids=[path.name for path in GRIDS])
def test_a_grid_resolves_to_the_hyperparameters_of_its_committed_runs(path, monkeypatch):
    monkeypatch.chdir(ROOT)  # a grid's conf and output are relative to the repository root
    grid = load_grid(path)
    for summary, spec in committed_runs(grid):
        recorded = summary["settings"]["hyperparameters"]
        assert differences(recorded, spec.resolve().settings["hyperparameters"]) == [], spec.run_id


@pytest.mark.parametrize("path", GRIDS, ids=[path.name for path in GRIDS])
def test_every_run_of_a_grid_resolves(path, monkeypatch):
    # The grids not run yet too: a conf path, an env, a buffer or a -params entry that no longer resolves
    # fails here, before a long run is queued on it.
    monkeypatch.chdir(ROOT)
    grid = load_grid(path)
    for spec in grid_runs(grid).values():
        assert spec.resolve().config.n_timesteps == grid.n_timesteps, spec.run_id


def test_the_committed_grids_have_runs_to_compare():
    checked = sum(1 for path in GRIDS for _ in committed_runs(load_grid(path)))
    assert checked >= 100  # 118 finished runs recorded their settings when this test was written
