import csv
import json
import os
import subprocess
import sys

import gymnasium as gym
import pytest
import torch

from sb3_fer.benchmark import schema
from sb3_fer.benchmark.provenance import cpu_model
from sb3_fer.benchmark.results import run_learning_starts, version_notes
from sb3_fer.benchmark.results_dir import ResultsDir
from sb3_fer.benchmark.runner import plan_runs
from sb3_fer.cli.main import main

TINY_CONF = """
Pendulum-v1:
  n_timesteps: 300
  policy: 'MlpPolicy'
  learning_starts: 100
  batch_size: 32
  buffer_size: 1000
  policy_kwargs: "dict(net_arch=[16])"
  replay_buffer_class: fer
  replay_buffer_kwargs: "dict(beta1=0.25)"
"""


def read_rows(out):
    with open(out / "results.csv", newline="") as stream:
        return list(csv.DictReader(stream))


def bench(tmp_path, out, *extra):
    conf = tmp_path / "tiny.yml"
    conf.write_text(TINY_CONF)
    argv = ["bench", "--env", "Pendulum-v1", "--buffers", "uniform", "per", "fer", "--seeds", "2", "-n", "300"]
    argv += ["--eval-freq", "150", "--eval-episodes", "1", "-conf", str(conf), "-o", str(out), *extra]
    return main(argv)


def test_bench_writes_all_runs_and_resumes(tmp_path, capsys):
    out = tmp_path / "results"
    assert bench(tmp_path, out) == 0
    rows = read_rows(out)
    runs = {(r["env"], r["algo"], r["buffer"], r["seed"]) for r in rows}
    assert len(runs) == 6
    assert {r["step"] for r in rows} == {"0", "150", "300"} and len(rows) == 18
    assert list(rows[0]) == ["env", "algo", "buffer", "seed", "step", "return", "wall"]
    summary = json.loads((out / "runs" / "Pendulum-v1__sac__fer__seed1.json").read_text())
    assert summary["env_steps_per_second"] > 0 and summary["n_timesteps"] == 300
    # What bench writes is what the schema says, and the readers load it.
    assert (out / "results.csv").read_text().splitlines()[0] == ",".join(schema.RESULT_COLUMNS)
    assert (out / "diagnostics.csv").read_text().splitlines()[0] == ",".join(schema.DIAGNOSTIC_COLUMNS)
    assert tuple(summary) == schema.SUMMARY_FIELDS and summary["learning_starts"] == 100
    assert summary["versions"]["torch"] == torch.__version__ and summary["versions"]["gymnasium"] == gym.__version__
    assert summary["versions"]["cpu"] == cpu_model() != "unknown"
    results, _ = schema.load_results([out], finished_only=True)
    assert tuple(results.columns) == schema.RESULT_COLUMNS and len(results) == 18
    diagnostics = schema.load_diagnostics([out])
    assert tuple(diagnostics.columns) == schema.DIAGNOSTIC_COLUMNS and {"fer/sigma_over_n", "per/beta"} <= set(
        diagnostics["name"]
    )

    capsys.readouterr()
    assert bench(tmp_path, out) == 0
    assert "0 runs to do, 6 already finished" in capsys.readouterr().out
    assert read_rows(out) == rows

    # An interrupted run (no summary) is dropped and redone, the others are kept as they were.
    (out / "runs" / "Pendulum-v1__sac__per__seed0.json").unlink()
    assert bench(tmp_path, out) == 0
    again = read_rows(out)
    assert len(again) == 18
    kept = [r for r in again if (r["buffer"], r["seed"]) != ("per", "0")]
    assert kept == [r for r in rows if (r["buffer"], r["seed"]) != ("per", "0")]


def test_shards_partition_the_grid():
    full = plan_runs("sac", ["A-v0", "B-v0"], ["uniform", "fer"], 3, 100, 10)
    shards = [plan_runs("sac", ["A-v0", "B-v0"], ["uniform", "fer"], 3, 100, 10, shard=(i, 3)) for i in range(3)]
    assert sorted(s.run_id for shard in shards for s in shard) == sorted(s.run_id for s in full)
    assert len(full) == 12 and all(len(shard) == 4 for shard in shards)
    assert [s.seed for s in full[:4]] == [0, 0, 0, 0]  # seeds first: partial results cover every method


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--buffers", "nope"], "unknown buffer 'nope'"),
        (["--env", "NoSuchEnv-v9"], "NoSuchEnv-v9"),
        (["--seeds", "0"], "--seeds"),
        (["--max-runs", "0"], "--max-runs must be >= 1, got 0"),
        (["--max-runs", "2", "--status"], "--max-runs 2 has no effect with --status"),
    ],
)
def test_bench_user_errors(tmp_path, capsys, args, message):
    argv = ["bench", "--env", "Pendulum-v1", "-n", "10", "--eval-freq", "5", "-o", str(tmp_path / "x"), *args]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and "\n" not in err


def test_max_runs_starts_the_first_unfinished_runs_and_a_rerun_the_next(tmp_path, capsys):
    out = tmp_path / "results"
    argv = ["--buffers", "uniform", "--seeds", "3", "--max-runs", "2"]
    assert bench(tmp_path, out, *argv) == 0
    finished = sorted(p.name for p in (out / "runs").iterdir())
    assert finished == [f"Pendulum-v1__sac__uniform__seed{seed}.json" for seed in (0, 1)]
    assert "3 runs to do" in capsys.readouterr().out
    assert bench(tmp_path, out, *argv) == 0  # only one left: it runs, and the grid is complete
    assert len(list((out / "runs").iterdir())) == 3 and "1 runs to do" in capsys.readouterr().out
    rows = {(row["seed"], row["step"]) for row in read_rows(out)}
    assert rows == {(str(seed), str(step)) for seed in range(3) for step in (0, 150, 300)}


def test_nothing_but_the_schema_spells_the_run_id(tmp_path, monkeypatch):
    """With another run-id format, a bench still resumes and reports: every writer and reader takes the ids
    from ``schema.run_id`` and ``schema.parse_run_id`` (one that spelled ``__seed`` itself would disagree)."""
    monkeypatch.setattr(schema, "_SEPARATOR", "+")
    monkeypatch.setattr(schema, "_SEED_PREFIX", "s")
    out = tmp_path / "results"
    argv = ["--buffers", "uniform", "fer", "--seeds", "1"]
    assert bench(tmp_path, out, *argv) == 0
    assert sorted(p.name for p in (out / "runs").iterdir()) == [
        "Pendulum-v1+sac+fer+s0.json",
        "Pendulum-v1+sac+uniform+s0.json",
    ]
    rows = read_rows(out)
    # A run cut before its summary: its rows are dropped and redone, the finished run's rows are kept.
    (out / "runs" / "Pendulum-v1+sac+fer+s0.json").unlink()
    assert bench(tmp_path, out, *argv) == 0
    assert [r for r in read_rows(out) if r["buffer"] == "uniform"] == [r for r in rows if r["buffer"] == "uniform"]
    assert len(read_rows(out)) == len(rows) == 6
    results, notes = schema.load_results([out], finished_only=True)
    assert len(results) == 6 and not any("unfinished" in note for note in notes)
    keys = [("Pendulum-v1", "sac", buffer, 0) for buffer in ("uniform", "fer")]
    assert run_learning_starts([out], keys) == {key: 100 for key in keys}


def test_jobs_1_prints_each_evaluation_and_run_as_it_finishes(tmp_path):
    """Read from a pipe, with Python's default block buffering: every line must arrive while its run trains."""
    conf = tmp_path / "tiny.yml"
    conf.write_text(TINY_CONF)
    out = tmp_path / "results"
    argv = [sys.executable, "-m", "sb3_fer.cli.main", "bench", "--env", "Pendulum-v1", "--buffers", "uniform", "fer"]
    argv += ["--seeds", "1", "-n", "300", "--eval-freq", "150", "--eval-episodes", "1", "-conf", str(conf)]
    argv += ["--jobs", "1", "-o", str(out)]
    env = {key: value for key, value in os.environ.items() if key != "PYTHONUNBUFFERED"}
    first, second = (schema.run_id("Pendulum-v1", "sac", buffer, 0) for buffer in ("uniform", "fer"))
    lines = []
    with subprocess.Popen(argv, stdout=subprocess.PIPE, text=True, env=env) as process:
        assert process.stdout is not None
        for line in process.stdout:
            lines.append(line.rstrip("\n"))
            if line.startswith(f"[{first}] step        0"):
                assert process.poll() is None and not ResultsDir(out).summary_path(first).exists()
            if line.startswith(f"done {first}:"):
                # The first run's line comes before the second run has finished, not at the end.
                assert process.poll() is None and not ResultsDir(out).summary_path(second).exists()
    assert process.returncode == 0
    evaluations = [f"[{run}] step {step:>8d}" for run in (first, second) for step in (0, 150, 300)]
    progress = [line for line in lines if line.startswith(("[", "done "))]
    assert [line.partition("  return")[0] for line in progress if line.startswith("[")] == evaluations
    assert [progress.index(line) for line in progress if line.startswith("done ")] == [3, 7]
    for run, index in ((first, 3), (second, 7)):
        summary = ResultsDir(out).summary(run)
        assert progress[index] == (
            f"done {run}: last evaluation {summary['last_evaluation_return']:.1f}, wall {summary['wall']:.1f}s, "
            f"{summary['env_steps_per_second']:.1f} env steps/s"
        )


@pytest.mark.parametrize("key", ["last_evaluation_return", "final_return"])  # final_return: older summaries
def test_the_done_line_calls_the_last_evaluation_so(key, capsys):
    from sb3_fer.benchmark.runner import _print_done

    _print_done({"run_id": "Pendulum-v1__sac__fer__seed0", key: -522.64, "wall": 9.0, "env_steps_per_second": 50.0})
    assert capsys.readouterr().out == (
        "done Pendulum-v1__sac__fer__seed0: last evaluation -522.6, wall 9.0s, 50.0 env steps/s\n"
    )


def test_version_notes_name_each_env_and_package_whose_runs_differ(tmp_path):
    runs = tmp_path / "runs"
    runs.mkdir()
    versions = {
        "Hopper-v5__td3__fer__seed0": {"mujoco": "4.1.0", "torch": "2.13.0", "cpu": "Intel Xeon"},
        "Hopper-v5__td3__fer__seed1": {"mujoco": "4.1.0", "torch": "2.13.0", "cpu": "Intel Xeon"},
        "Hopper-v5__td3__per__seed2": {"mujoco": "4.2.0", "torch": "2.13.0", "cpu": "AMD EPYC"},
        "Ant-v5__td3__fer__seed0": {"mujoco": "4.2.0"},
        "Ant-v5__td3__fer__seed1": None,  # written before versions were recorded
        "Walker2d-v5__td3__fer__seed0": None,  # nothing of this env records versions: no note
    }
    for run_id, recorded in versions.items():
        env, algo, buffer, seed = run_id.split("__")
        summary = {"env": env, "algo": algo, "buffer": buffer, "seed": int(seed[4:])}
        summary |= {} if recorded is None else {"versions": recorded}
        (runs / f"{run_id}.json").write_text(json.dumps(summary))
    assert version_notes([tmp_path]) == [
        "Ant-v5: 1 run of 2 records no versions (written before bench recorded them): their CPU and packages are"
        " unknown",
        "Hopper-v5: its runs ran on different CPUs: AMD EPYC (1 run), Intel Xeon (2 runs)",
        "Hopper-v5: its runs ran on different mujoco versions: 4.1.0 (2 runs), 4.2.0 (1 run)",
    ]
    assert version_notes([tmp_path], buffers=["per"]) == []  # one Hopper run of PER: nothing differs
    # A run that records versions but not the CPU (written before the CPU was recorded) is named apart.
    (runs / "Hopper-v5__td3__per__seed3.json").write_text(
        json.dumps({"env": "Hopper-v5", "versions": {"mujoco": "4.2.0", "torch": "2.13.0"}})
    )
    assert version_notes([tmp_path])[1] == (
        "Hopper-v5: its runs ran on different CPUs: AMD EPYC (1 run), Intel Xeon (2 runs); 1 run records none"
    )
