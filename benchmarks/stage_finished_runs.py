"""Stage (git index only) a results directory's finished runs while others are still being written.

A grid's ``results.csv`` and ``diagnostics.csv`` hold the rows of runs in progress beside those of
finished ones. This stages, for each file, exactly its header and the complete rows of finished runs
(``runs/<run>.json`` exists), byte for byte as they are on disk, plus those runs' summaries; the
working tree is not touched, so the bench writing the directory goes on undisturbed. Commit what it
staged with ``git commit``.

Usage (from the repository root): ``python benchmarks/stage_finished_runs.py benchmarks/results/NAME``
"""

from __future__ import annotations

import argparse
import subprocess
from pathlib import Path

from sb3_fer.benchmark.results_dir import ResultsDir
from sb3_fer.benchmark.schema import CSV_COLUMNS, RUN_KEY, run_id


def finished_rows(path: Path, finished: set[str]) -> tuple[bytes, int, int] | None:
    """The header and the finished runs' lines of one CSV file, as bytes, and the counts of rows kept and of
    complete rows; ``None`` while the file has no complete header yet (the bench is creating it)."""
    lines = [line for line in path.read_bytes().splitlines(keepends=True) if line.endswith(b"\n")]
    header = lines[0].decode().rstrip("\r\n").split(",") if lines else []
    if not set(RUN_KEY) <= set(header):
        return None
    index = [header.index(key) for key in RUN_KEY]
    kept = [line for line in lines[1:] if run_id(*(line.decode().split(",")[i] for i in index)) in finished]
    return b"".join([lines[0], *kept]), len(kept), len(lines) - 1


def stage(directory: Path) -> None:
    results = ResultsDir(directory)
    finished = results.finished()
    for name in CSV_COLUMNS:
        path = directory / name
        if not path.exists():
            continue
        rows = finished_rows(path, finished)
        if rows is None:
            print(f"{path}: no complete header yet, not staged")
            continue
        content, kept, total = rows
        blob = subprocess.run(
            ["git", "hash-object", "-w", "--stdin"], input=content, capture_output=True, check=True
        ).stdout.decode()
        subprocess.run(["git", "update-index", "--add", "--cacheinfo", f"100644,{blob.strip()},{path}"], check=True)
        print(f"{path}: staged {kept} of {total} rows")
    # The summaries of the runs whose rows were staged, by name: not one that finished meanwhile, nor a
    # summary being written (runs/.<run>.json.tmp<pid>).
    summaries = [str(results.summary_path(run)) for run in sorted(finished)]
    if summaries:
        subprocess.run(["git", "add", "--", *summaries], check=True)
    print(f"{directory}: {len(finished)} finished runs staged")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("directory", type=Path, help="a results directory of sb3-fer bench")
    stage(parser.parse_args().directory)
