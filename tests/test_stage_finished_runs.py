"""``benchmarks/stage_finished_runs.py`` stages exactly the finished runs' rows, bytes kept, tree untouched."""

import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "stage_finished_runs.py"


def git(repo, *args):
    return subprocess.run(["git", "-C", str(repo), *args], capture_output=True, check=True).stdout


def test_stages_finished_rows_only(tmp_path):
    git(tmp_path, "init", "-q")
    out = tmp_path / "results" / "grid"
    (out / "runs").mkdir(parents=True)
    (out / "runs" / "Pendulum-v1__sac__fer__seed1.json").write_text(json.dumps({"final_return": -150.0}))
    header = b"env,algo,buffer,seed,step,return,wall\n"
    done = [b"Pendulum-v1,sac,fer,1,0,-1200.5,0.25\n", b"Pendulum-v1,sac,fer,1,500,-150.0,9.75\n"]
    running = [b"Pendulum-v1,sac,fer,0,0,-1201.0,0.5\n", b"Pendulum-v1,sac,uniform,1,0,-1199.0,0.5\n"]
    results = header + running[0] + done[0] + running[1] + done[1] + b"Pendulum-v1,sac,fer,1,10"  # mid-append
    (out / "results.csv").write_bytes(results)
    diagnostics = b"env,algo,buffer,seed,step,name,value\nPendulum-v1,sac,fer,1,500,train/actor_loss,1.5\n"
    (out / "diagnostics.csv").write_bytes(diagnostics + b"Pendulum-v1,sac,fer,0,500,train/actor_loss,2.5\n")
    run = subprocess.run([sys.executable, SCRIPT, "results/grid"], cwd=tmp_path, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert git(tmp_path, "show", ":results/grid/results.csv") == header + done[0] + done[1]
    assert git(tmp_path, "show", ":results/grid/diagnostics.csv") == diagnostics
    assert git(tmp_path, "diff", "--cached", "--name-only").decode().split() == [
        "results/grid/diagnostics.csv",
        "results/grid/results.csv",
        "results/grid/runs/Pendulum-v1__sac__fer__seed1.json",
    ]
    assert (out / "results.csv").read_bytes() == results  # the working tree is left as the bench wrote it
    assert "staged 2 of 4 rows" in run.stdout


def test_a_summary_being_written_and_a_file_without_its_header_are_left_out(tmp_path):
    git(tmp_path, "init", "-q")
    out = tmp_path / "grid"
    (out / "runs").mkdir(parents=True)
    (out / "runs" / ".Pendulum-v1__sac__fer__seed0.json.tmp123").write_text("{")  # write_summary mid-way
    (out / "results.csv").write_bytes(b"env,algo,buf")  # the bench creating the file
    run = subprocess.run([sys.executable, SCRIPT, "grid"], cwd=tmp_path, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "no complete header yet" in run.stdout
    assert git(tmp_path, "diff", "--cached", "--name-only") == b""
