"""``sb3-fer bench --ray`` on a real local Ray head: a worker killed mid-run costs nothing but time.

The head runs on 127.0.0.1 with two CPUs. One run's worker is killed (SIGKILL) after its first
checkpoint; Ray retries the task, which resumes from that checkpoint, and the grid's files end up
as a local ``--jobs 2`` run of the same grid writes them (the wall clock aside).
"""

import csv
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
import ray  # noqa: F401  (a dev dependency: the test needs it, never skips without it)

from sb3_fer.benchmark.ray_executor import TASK_NAME
from sb3_fer.benchmark.schema import row_run_id
from sb3_fer.cli.main import main

GRID = """
algo: sac
envs: [Pendulum-v1]
buffers: [uniform, fer]
seeds: 1
n_timesteps: 1500
eval_freq: 500
eval_episodes: 2
params: ["learning_starts:300", "batch_size:64", "buffer_size:5000", "policy_kwargs:dict(net_arch=[64, 64])"]
output: unused
"""
KILLED = "Pendulum-v1__sac__fer__seed0"
# Loopback only, so no token; workers at normal priority (Ray nices them by default, which starves
# them behind the other pytest worker on a 2-core machine).
RAY_ENV = {**os.environ, "RAY_AUTH_MODE": "disabled", "RAY_worker_niceness": "0", "OMP_NUM_THREADS": "1"}


def free_port():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@pytest.fixture
def ray_head(tmp_path):
    ray_cli = Path(sys.executable).with_name("ray")
    port = free_port()
    command = [str(ray_cli), "start", "--head", "--node-ip-address=127.0.0.1", f"--port={port}", "--num-cpus=2"]
    command += ["--include-dashboard=false", "--disable-usage-stats"]
    subprocess.run(command, env=RAY_ENV, check=True, capture_output=True, timeout=120)
    try:
        yield f"127.0.0.1:{port}"
    finally:
        subprocess.run([str(ray_cli), "stop", "--force"], env=RAY_ENV, capture_output=True, timeout=120)


def rows(path, drop=("wall",)):
    with open(path, newline="") as stream:
        return sorted(tuple(v for k, v in row.items() if k not in drop) for row in csv.DictReader(stream))


def summaries(out):
    return {p.stem: json.loads(p.read_text()) for p in (out / "runs").glob("*.json")}


def worker_pids(run_id):
    found = subprocess.run(["pgrep", "-f", f"ray::{TASK_NAME}:{run_id}"], capture_output=True, text=True)
    return [int(pid) for pid in found.stdout.split()]


def test_ray_grid_with_a_killed_worker_matches_a_local_jobs_run(ray_head, tmp_path):
    grid = tmp_path / "grid.yml"
    grid.write_text(GRID)
    local, on_ray = tmp_path / "local", tmp_path / "ray"
    assert main(["bench", "--grid", str(grid), "--jobs", "2", "--checkpoint-freq", "300", "-o", str(local)]) == 0

    command = [sys.executable, "-m", "sb3_fer.cli.main", "bench", "--grid", str(grid), "--ray", ray_head]
    command += ["--checkpoint-freq", "300", "-o", str(on_ray)]
    process = subprocess.Popen(command, env=RAY_ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + 300
    while not list((on_ray / "checkpoints" / KILLED).glob("step-*")):
        assert process.poll() is None, process.communicate()[0][-3000:]
        assert time.monotonic() < deadline, "no checkpoint within 300 s"
        time.sleep(0.05)
    pids = worker_pids(KILLED)
    assert len(pids) == 1, pids
    os.kill(pids[0], signal.SIGKILL)
    output, _ = process.communicate(timeout=600)
    assert process.returncode == 0, output[-3000:]
    # The workers' lines as a local bench prints them: no colour codes, no "(task pid=...)" prefix, and
    # none held back by Ray's dedup, which takes the runs' lines for one pattern.
    assert "\x1b[" not in output and "repeated" not in output, output[-3000:]
    lines = [line[1:].split("] step ") for line in output.splitlines() if line.startswith("[") and "] step " in line]
    printed = {(run, int(rest.split()[0])) for run, rest in lines}
    with open(on_ray / "results.csv", newline="") as stream:
        evaluated = {(row_run_id(row), int(row["step"])) for row in csv.DictReader(stream)}
    assert printed == evaluated, output[-3000:]

    ours, theirs = summaries(on_ray), summaries(local)
    assert sorted(ours) == sorted(theirs) == ["Pendulum-v1__sac__fer__seed0", "Pendulum-v1__sac__uniform__seed0"]
    assert ours[KILLED]["resumed_at"], "the killed run was not resumed from a checkpoint"
    assert rows(on_ray / "results.csv") == rows(local / "results.csv")
    assert rows(on_ray / "diagnostics.csv", drop=()) == rows(local / "diagnostics.csv", drop=())
    assert {k: s["params_sha256"] for k, s in ours.items()} == {k: s["params_sha256"] for k, s in theirs.items()}
    assert not list((on_ray / "checkpoints").glob("*/step-*"))
    shutil.rmtree(on_ray)
