"""benchmarks/run_grids.sh: grids in order, each once, and a queue file re-read after each grid."""

import os
import subprocess
from pathlib import Path

SCRIPT = Path(__file__).parent.parent / "benchmarks" / "run_grids.sh"


def fake_cli(tmp_path, on_first=""):
    """A stand-in for sb3-fer that logs its --grid and, on its first call, runs ``on_first``."""
    cli = tmp_path / "fake-sb3-fer"
    log = tmp_path / "calls"
    cli.write_text(
        "#!/usr/bin/env bash\n"
        f"[ -e {log} ] || {{ {on_first or ':'}; }}\n"
        f'echo "$3 $7${{8:+ ${{*:8}}}}" >> {log}\n'  # bench --grid GRID --jobs N --checkpoint-dir DIR [FLAGS]
    )
    cli.chmod(0o755)
    return cli, log


def run(args, cli, tmp_path):
    env = dict(os.environ, SB3_FER=str(cli), SB3_FER_CHECKPOINTS=str(tmp_path / "ckpt"))
    return subprocess.run(["bash", str(SCRIPT), *args], env=env, capture_output=True, text=True, timeout=60)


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
