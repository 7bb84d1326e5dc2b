"""One bench per results directory (``sb3_fer.benchmark.exclusive``).

A second bench on a directory another bench is writing is refused in one line naming the directory and
the holder, and touches nothing: the first ends with every row of every run, each once. Two results
directories of the same name under one ``--checkpoint-dir`` share a checkpoint folder, and are refused
likewise. Readers (``--status``) take no lock. A bench killed with SIGKILL leaves no lock behind: the
resume tests of test_checkpoint.py and test_checkpoint_dir.py rerun on the directory it held.
"""

import os
import socket
import subprocess
import sys
import time

from sb3_fer.benchmark.exclusive import LOCK_NAME
from sb3_fer.benchmark.results_dir import ResultsDir
from sb3_fer.benchmark.schema import run_id
from sb3_fer.cli.main import main
from tests.test_bench import TINY_CONF, read_rows

BUFFERS, SEEDS, STEPS = ("uniform", "fer"), 1, (0, 150, 300)


def bench_argv(tmp_path, out, *extra):
    conf = tmp_path / "tiny.yml"
    conf.write_text(TINY_CONF)
    argv = ["bench", "--env", "Pendulum-v1", "--buffers", *BUFFERS, "--seeds", str(SEEDS), "-n", "300"]
    return [*argv, "--eval-freq", "150", "--eval-episodes", "1", "-conf", str(conf), "-o", str(out), *extra]


def test_a_second_bench_on_a_directory_being_written_is_refused_and_changes_nothing(tmp_path, capsys):
    out = tmp_path / "results"
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    argv = [sys.executable, "-m", "sb3_fer.cli.main", *bench_argv(tmp_path, out)]
    with subprocess.Popen(argv, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True) as first:
        deadline = time.monotonic() + 240
        while not (out / "results.csv").is_file() or not read_rows(out):
            assert first.poll() is None, first.communicate()
            assert time.monotonic() < deadline, "the first bench wrote no row within 240 s"
            time.sleep(0.05)
        assert main(bench_argv(tmp_path, out)) == 2
        running = first.poll() is None  # the refusal came while the first was writing, not after it
        _, first_err = first.communicate(timeout=300)
    assert running and first.returncode == 0, first_err
    err = capsys.readouterr().err
    assert err == (
        f"sb3-fer bench: error: results directory {out} is in use by another sb3-fer bench (pid {first.pid} "
        f"on {socket.gethostname()}): let it finish or stop it (it checkpoints on SIGTERM), or give another "
        "directory\n"
    )
    # Each run's evaluations once each, in order: nothing pruned, none trained twice.
    rows = [(row["buffer"], int(row["seed"]), int(row["step"])) for row in read_rows(out)]
    expected = [(buffer, seed, step) for seed in range(SEEDS) for buffer in BUFFERS for step in STEPS]
    assert sorted(rows) == sorted(expected) and len(rows) == len(expected)
    assert ResultsDir(out).finished() == {run_id("Pendulum-v1", "sac", b, s) for b in BUFFERS for s in range(SEEDS)}


def test_two_directories_of_one_name_under_one_checkpoint_root_are_refused(tmp_path, capsys):
    root = tmp_path / "scratch"
    held = ResultsDir(tmp_path / "a" / "grid", root)
    with held.in_use():
        assert main(bench_argv(tmp_path, tmp_path / "b" / "grid", "--checkpoint-dir", str(root))) == 2
        err = capsys.readouterr().err
        assert f"checkpoint folder {root / 'grid'} is in use by another sb3-fer bench (pid {os.getpid()} " in err
        assert err.count("\n") == 1
        assert not (tmp_path / "b" / "grid" / "results.csv").exists()  # refused before anything was written
        # Readers take no lock: --status reads the held directory as ever.
        assert main([*bench_argv(tmp_path, held.path, "--checkpoint-dir", str(root)), "--status"]) == 0
        assert f"{held.path}: 2 runs; 2 not started" in capsys.readouterr().out
    # The lock goes with its holder: once released, the same bench runs.
    assert main(bench_argv(tmp_path, tmp_path / "b" / "grid", "--checkpoint-dir", str(root))) == 0
    assert len(ResultsDir(tmp_path / "b" / "grid").finished()) == 2
    assert (root / "grid" / LOCK_NAME).is_file() and (tmp_path / "b" / "grid" / LOCK_NAME).is_file()
