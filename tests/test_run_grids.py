"""benchmarks/run_grids.sh: grids in order, each once, and a queue file re-read after each grid."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).parent.parent
SCRIPT = ROOT / "benchmarks" / "run_grids.sh"


def fake_cli(tmp_path, on_first=""):
    """A stand-in for sb3-fer that logs its --grid and, on its first call, runs ``on_first``."""
    cli = tmp_path / "fake-sb3-fer"
    log = tmp_path / "calls"
    cli.write_text(
        "#!/usr/bin/env bash\n"
        '[ "$4" = --status ] && exit 0\n'  # no status line: run_grids runs each grid with all of --jobs
        f"[ -e {log} ] || {{ {on_first or ':'}; }}\n"
        f'echo "$3 $7${{8:+ ${{*:8}}}}" >> {log}\n'  # bench --grid GRID --jobs N --checkpoint-dir DIR [FLAGS]
    )
    cli.chmod(0o755)
    return cli, log


def run(args, cli, tmp_path, jobs=2):
    env = dict(os.environ, SB3_FER=str(cli), SB3_FER_CHECKPOINTS=str(tmp_path / "ckpt"), JOBS=str(jobs))
    return subprocess.run(["bash", str(SCRIPT), *args], env=env, capture_output=True, text=True, timeout=60, cwd=ROOT)


def test_grids_run_in_order_each_once(tmp_path):
    cli, log = fake_cli(tmp_path)
    result = run(["a.yml", "b.yml", "a.yml"], cli, tmp_path)
    assert result.returncode == 0, result.stderr
    assert log.read_text().split("\n")[:-1] == [f"a.yml {tmp_path}/ckpt", f"b.yml {tmp_path}/ckpt"]


def test_a_queue_edited_while_a_grid_runs_takes_effect_after_it(tmp_path):
    queue = tmp_path / "queue.txt"
    queue.write_text("# the plan\na.yml\n\nc.yml  # later\n")
    # While a.yml runs, c.yml is dropped and b.yml put first; a.yml, already run, is not run again.
    cli, log = fake_cli(tmp_path, on_first=f"printf 'b.yml\\na.yml\\nd.yml' > {queue}")
    result = run(["--queue", str(queue)], cli, tmp_path)
    assert result.returncode == 0, result.stderr
    assert [line.split()[0] for line in log.read_text().splitlines()] == ["a.yml", "b.yml", "d.yml"]


def test_a_queue_line_passes_its_flags_to_bench(tmp_path):
    queue = tmp_path / "queue.txt"
    # While long.yml runs its line's flags change: it has run, so it does not run again.
    edit = f"printf 'long.yml --max-runs 3\\nshort.yml\\n' > {queue}"
    queue.write_text("long.yml --max-runs 2  # one pair per session\nshort.yml\n")
    cli, log = fake_cli(tmp_path, on_first=edit)
    result = run(["--queue", str(queue)], cli, tmp_path)
    assert result.returncode == 0, result.stderr
    assert log.read_text().splitlines() == [f"long.yml {tmp_path}/ckpt --max-runs 2", f"short.yml {tmp_path}/ckpt"]


def test_a_grid_argument_is_one_path_even_with_spaces(tmp_path):
    cli, log = fake_cli(tmp_path)
    result = run(["my grids/a.yml"], cli, tmp_path)
    assert result.returncode == 0, result.stderr
    assert log.read_text().splitlines() == [f"my grids/a.yml {tmp_path}/ckpt"]


def test_a_missing_queue_file_is_one_line(tmp_path):
    cli, log = fake_cli(tmp_path)
    result = run(["--queue", str(tmp_path / "nope.txt")], cli, tmp_path)
    assert result.returncode == 2 and result.stderr.count("\n") == 1 and "no such file" in result.stderr
    assert not log.exists()


def test_the_committed_queue_names_grid_files_and_flags_bench_takes():
    from sb3_fer.cli.main import build_parser

    queue = SCRIPT.parent / "grids" / "queue.txt"
    lines = [line.split("#")[0].split() for line in queue.read_text().splitlines()]
    lines = [words for words in lines if words]
    assert lines, "the committed queue is empty"
    for grid, *flags in lines:
        assert (SCRIPT.parent.parent / grid).is_file(), grid
        args = build_parser().parse_args(["bench", "--grid", grid, "--jobs", "2", *flags])
        assert str(args.grid) == grid and args.jobs == 2


def fake_cli_with_status(tmp_path, left, beside_first="", exit_codes=None):
    """A stand-in for sb3-fer whose ``--status`` says grid G has ``left[G]`` of 9 runs to do, and whose runs
    log ``GRID jobs=N FLAGS``. The run of ``beside_first`` logs only once another grid's run has started
    (or after 20 s, logging ``alone``): its line after another's shows the two ran at the same time."""
    cli, log = tmp_path / "fake-sb3-fer", tmp_path / "calls"
    cases = "".join(f'  {grid}) echo "DIR: 9 runs; {9 - n} finished, {n} not started";;\n' for grid, n in left.items())
    codes = "".join(f"[ $3 = {grid} ] && code={code}\n" for grid, code in (exit_codes or {}).items())
    cli.write_text(
        "#!/usr/bin/env bash\n"
        f'if [ "$4" = --status ]; then case $3 in\n{cases}  esac; exit 0; fi\n'
        f"if [ $3 = '{beside_first}' ]; then\n"
        f"  for _ in $(seq 200); do [ -s {log} ] && break; sleep 0.1; done\n"
        f"  [ -s {log} ] || echo alone >> {log}\n"
        "fi\n"
        f'echo "$3 jobs=$5${{8:+ ${{*:8}}}}" >> {log}\n'
        f"code=0\n{codes}exit $code\n"
    )
    cli.chmod(0o755)
    return cli, log


def test_a_grid_with_fewer_runs_left_than_jobs_runs_beside_the_next_grids_first(tmp_path):
    queue = tmp_path / "queue.txt"
    queue.write_text("a.yml --max-runs 2\nb.yml --max-runs 2\nc.yml\n")
    # a.yml has 1 run left of 2 slots: b.yml's first run takes the other, at the same time, and b.yml has
    # then had its turn in this invocation; c.yml (6 left) comes next with both slots.
    cli, log = fake_cli_with_status(tmp_path, {"a.yml": 1, "b.yml": 6, "c.yml": 6}, beside_first="a.yml")
    result = run(["--queue", str(queue)], cli, tmp_path)
    assert result.returncode == 0, result.stderr
    assert log.read_text().splitlines() == [
        "b.yml jobs=1 --max-runs 2 --max-runs 1",
        "a.yml jobs=1 --max-runs 2",
        "c.yml jobs=2",
    ]
    assert "b.yml --max-runs 2 beside it, on the 1 process slots it leaves" in result.stdout


def test_a_grid_beside_another_gets_no_more_slots_than_it_has_runs(tmp_path):
    # 4 slots: a.yml takes 1, b.yml's 2 runs left take 2 of the other 3.
    cli, log = fake_cli_with_status(tmp_path, {"a.yml": 1, "b.yml": 2})
    result = run(["a.yml", "b.yml"], cli, tmp_path, jobs=4)
    assert result.returncode == 0, result.stderr
    assert sorted(log.read_text().splitlines()) == ["a.yml jobs=1", "b.yml jobs=2 --max-runs 2"]


def test_a_grid_beside_that_fails_stops_the_queue_after_both(tmp_path):
    # b.yml is held by another bench (refused: exit 2); a.yml still runs to its end, then the queue stops.
    cli, log = fake_cli_with_status(tmp_path, {"a.yml": 1, "b.yml": 6}, exit_codes={"b.yml": 2})
    result = run(["a.yml", "b.yml", "c.yml"], cli, tmp_path)
    assert result.returncode == 2
    assert sorted(log.read_text().splitlines()) == ["a.yml jobs=1", "b.yml jobs=1 --max-runs 1"]


def test_runs_left_reads_the_real_status_of_a_committed_grid(tmp_path):
    from sb3_fer.benchmark.grid import load_grid
    from sb3_fer.benchmark.results_dir import ResultsDir

    grid = SCRIPT.parent / "grids" / "ant-td3-300k.yml"
    loaded = load_grid(grid)
    seeds = loaded.seeds if isinstance(loaded.seeds, int) else len(loaded.seeds)
    to_do = len(loaded.envs) * len(loaded.buffers) * seeds - len(ResultsDir(ROOT / loaded.output).finished())
    cli = tmp_path / "sb3-fer"
    cli.write_text(f'#!/usr/bin/env bash\nexec {sys.executable} -m sb3_fer.cli.main "$@"\n')
    cli.chmod(0o755)
    for flags, expected in (([], to_do), (["--max-runs", "1"], min(to_do, 1))):
        result = run(["--runs-left", str(grid), *flags], cli, tmp_path)
        assert result.returncode == 0, result.stderr
        assert result.stdout == f"{expected}\n"


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_to_the_script_alone_stops_its_bench_and_the_grids_after(tmp_path, signum):
    log = tmp_path / "calls"
    cli = tmp_path / "fake-sb3-fer"
    cli.write_text(  # a bench that runs until SIGTERM, then "checkpoints" and exits 0, as sb3-fer's does
        "#!/usr/bin/env bash\n"
        '[ "$4" = --status ] && exit 0\n'
        "sleep 30 & nap=$!\n"
        f"trap 'kill $nap; echo \"stopped $3\" >> {log}; exit 0' TERM\n"
        f'echo "started $3" >> {log}\n'
        "wait $nap\n"
        f'echo "finished $3" >> {log}\n'
    )
    cli.chmod(0o755)
    env = dict(os.environ, SB3_FER=str(cli), SB3_FER_CHECKPOINTS=str(tmp_path / "ckpt"), JOBS="2")
    script = subprocess.Popen(["bash", str(SCRIPT), "a.yml", "b.yml"], env=env, cwd=ROOT, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 20
    while not (log.exists() and "started" in log.read_text()) and time.monotonic() < deadline:
        time.sleep(0.05)
    script.send_signal(signum)  # to the script's pid only, as `kill PID` or a scheduler would
    assert script.wait(timeout=20) == 128 + signum
    assert log.read_text().splitlines() == ["started a.yml", "stopped a.yml"]
