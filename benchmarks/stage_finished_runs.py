"""Stage (git index only) a results directory's finished runs while others are still being written.

A grid's ``results.csv`` and ``diagnostics.csv`` hold the rows of runs in progress beside those of
finished ones. This stages, for each file, exactly its header and the rows of finished runs
(``runs/<run>.json`` exists), byte for byte as they are on disk, plus the ``runs/`` summaries; the
working tree is not touched, so the bench writing the directory goes on undisturbed. Commit what it
staged with ``git commit``.

Usage (from the repository root): ``python benchmarks/stage_finished_runs.py benchmarks/results/NAME``
"""

from __future__ import annotations

import argparse
import subprocess
from pathlib import Path

from sb3_fer.benchmark.schema import CSV_COLUMNS, RUN_KEY, finished_run_ids, run_id


def finished_rows(path: Path, finished: set[str]) -> tuple[bytes, int, int]:
    """The header and the finished runs' lines of one CSV file, as bytes; and the counts of rows kept and all."""
    lines = path.read_bytes().splitlines(keepends=True)
    header = lines[0].decode().rstrip("\r\n").split(",")
    index = [header.index(key) for key in RUN_KEY]
    kept = [
        line
        for line in lines[1:]
        if line.endswith(b"\n") and run_id(*(line.decode().split(",")[i] for i in index)) in finished
    ]
    return b"".join([lines[0], *kept]), len(kept), len(lines) - 1


def stage(directory: Path) -> None:
    finished = finished_run_ids(directory)
    for name in CSV_COLUMNS:
        path = directory / name
        if not path.exists():
            continue
        content, kept, total = finished_rows(path, finished)
        blob = subprocess.run(
            ["git", "hash-object", "-w", "--stdin"], input=content, capture_output=True, check=True
        ).stdout.decode()
        subprocess.run(["git", "update-index", "--add", "--cacheinfo", f"100644,{blob.strip()},{path}"], check=True)
        print(f"{path}: staged {kept} of {total} rows")
    subprocess.run(["git", "add", str(directory / "runs")], check=True)
    print(f"{directory}: {len(finished)} finished runs staged")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("directory", type=Path, help="a results directory of sb3-fer bench")
    stage(parser.parse_args().directory)
