"""Rebuild every committed report folder and figure from its results, with the commands RESULTS.md quotes.

``benchmarks/regenerate.yml`` maps each output (a report folder, or a figure file) to the ``sb3-fer``
argv that writes it; ``tests/test_regenerate.py`` checks that it holds every command RESULTS.md quotes,
expanded as bash expands it, and every committed report folder.

    python benchmarks/regenerate.py                  # rewrite every output in place (make reports)
    python benchmarks/regenerate.py --check          # render into a temp dir, list what differs, exit 1 if any
    python benchmarks/regenerate.py --check OUTPUT   # only those outputs (paths as in the manifest)

Each command runs as its own ``python -m sb3_fer.cli.main`` process from the repository root, as a reader
runs the quoted command (the relative paths the reports print stay the same). Files are compared byte for
byte, except PNGs, which are compared by their decoded pixels: the PNG's text chunk names the matplotlib
version that wrote it, and zlib may compress the same pixels differently, neither of which is the figure.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Iterable, Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import yaml
from PIL import Image

REPO = Path(__file__).resolve().parents[1]
MANIFEST = REPO / "benchmarks" / "regenerate.yml"
RESULTS = REPO / "benchmarks" / "RESULTS.md"

# Shell text of RESULTS.md is expanded by bash itself (braces, variables, arrays, globs), never run: the
# shell is restricted (no output redirection, no command names with a slash), PATH leads nowhere, an
# unknown command is a no-op, and `sb3-fer` only prints the argv of the verbs that write an output.
_PRELUDE = r"""
command_not_found_handle() { return 0; }
sb3-fer() { case "$1" in report|sampling-frequency) printf '%s\0' "$#" "$@";; esac; }
"""
_BASH_BLOCK = re.compile(r"^```bash\n(.*?)^```", re.MULTILINE | re.DOTALL)
# Inline commands are quoted in prose too; only these are exact (prose report commands are patterns).
_INLINE_COMMAND = re.compile(r"`(?:\.venv/bin/)?(sb3-fer sampling-frequency [^`]*)`")


def expand(shell_text: str) -> list[list[str]]:
    """The argv (after ``sb3-fer``) of each ``sb3-fer report`` or ``sampling-frequency`` in ``shell_text``,
    as bash expands them in the repository root (C locale, so globs sort the same everywhere)."""
    bash = shutil.which("bash")
    if bash is None:
        raise RuntimeError("bash is needed to expand the quoted commands")
    env = {"PATH": "/nonexistent", "LC_ALL": "C"}
    done = subprocess.run(
        [bash, "-r", "-c", _PRELUDE + shell_text], cwd=REPO, env=env, capture_output=True, check=False
    )
    fields = done.stdout.decode().split("\0")[:-1]
    commands = []
    while fields:
        count, fields = int(fields[0]), fields[1:]
        commands.append(fields[:count])
        fields = fields[count:]
    return commands


def quoted_commands(markdown: str) -> list[list[str]]:
    """Every output-writing ``sb3-fer`` command of ``markdown``: those of its bash blocks (each block
    expanded on its own, as a reader pastes it) and the inline ``sb3-fer sampling-frequency`` ones."""
    commands = []
    for block in _BASH_BLOCK.findall(markdown):
        commands += expand(block)
    prose = _BASH_BLOCK.sub("", markdown)
    for inline in _INLINE_COMMAND.findall(prose):
        commands += expand(" ".join(inline.split()))
    return commands


def _output_index(argv: Sequence[str]) -> int:
    for flag in ("-o", "--output"):
        if flag in argv[:-1]:
            return list(argv).index(flag) + 1
    raise ValueError(f"no -o in sb3-fer {' '.join(argv)}")


def output_of(argv: Sequence[str]) -> str:
    """The ``-o``/``--output`` value of an argv."""
    return argv[_output_index(argv)]


def load_manifest(path: Path = MANIFEST) -> dict[str, list[str]]:
    manifest = yaml.safe_load(path.read_text())
    for output, argv in manifest.items():
        if output_of(argv) != output:
            raise ValueError(f"{path}: the command of {output} writes {output_of(argv)}")
    return manifest


def render(argv: Sequence[str], output: Path) -> None:
    """Run ``sb3-fer *argv`` from the repository root with its output sent to ``output`` instead."""
    argv = list(argv)
    argv[_output_index(argv)] = str(output)
    env = {**os.environ, "OMP_NUM_THREADS": "1", "MPLBACKEND": "Agg"}
    command = [sys.executable, "-m", "sb3_fer.cli.main", *argv]
    done = subprocess.run(command, cwd=REPO, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"sb3-fer {' '.join(argv)} failed ({done.returncode}): {done.stderr.strip()[-2000:]}")


def _files(path: Path) -> dict[str, Path]:
    if path.is_file():
        return {path.name: path}
    return {str(p.relative_to(path)): p for p in sorted(path.rglob("*")) if p.is_file()}


def _same_pixels(first: Path, second: Path) -> bool:
    with Image.open(first) as a, Image.open(second) as b:
        return a.size == b.size and a.convert("RGBA").tobytes() == b.convert("RGBA").tobytes()


def compare(committed: Path, rendered: Path) -> list[str]:
    """What differs between two outputs (folders or files), one ``name: how`` line each; empty if none."""
    old, new = _files(committed), _files(rendered)
    differences = [f"{name}: committed, not written any more" for name in sorted(old.keys() - new.keys())]
    differences += [f"{name}: written, not committed" for name in sorted(new.keys() - old.keys())]
    for name in sorted(old.keys() & new.keys()):
        if old[name].read_bytes() == new[name].read_bytes():
            continue
        if name.endswith(".png") and _same_pixels(old[name], new[name]):
            continue
        differences.append(f"{name}: {'pixels differ' if name.endswith('.png') else 'contents differ'}")
    return differences


def _map(function, items: Iterable, jobs: int) -> list:
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(function, items))


def check(manifest: dict[str, list[str]], outputs: Sequence[str], jobs: int = 1) -> dict[str, list[str]]:
    """Render each of ``outputs`` into a temp dir; the differences from the committed one, by output."""
    with tempfile.TemporaryDirectory(prefix="regenerate-") as scratch:

        def one(numbered: tuple[int, str]) -> list[str]:
            index, output = numbered
            rendered = Path(scratch) / str(index) / Path(output).name
            rendered.parent.mkdir()
            render(manifest[output], rendered)
            return compare(REPO / output, rendered)

        return dict(zip(outputs, _map(one, enumerate(outputs), jobs)))


def regenerate(manifest: dict[str, list[str]], outputs: Sequence[str], jobs: int = 1) -> None:
    """Rewrite each of ``outputs`` in place; a stale file of a folder goes with it (the folder is replaced
    only once its command has succeeded)."""

    def one(output: str) -> None:
        target = REPO / output
        target.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(prefix=".regenerate-", dir=target.parent) as scratch:
            rendered = Path(scratch) / target.name
            render(manifest[output], rendered)
            if target.is_dir():
                shutil.rmtree(target)
            os.replace(rendered, target)

    _map(one, outputs, jobs)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("outputs", nargs="*", metavar="OUTPUT", help="outputs of the manifest (default: all)")
    parser.add_argument("--check", action="store_true", help="compare with the committed outputs, write nothing")
    parser.add_argument("--manifest", type=Path, default=MANIFEST, help=f"default {MANIFEST.relative_to(REPO)}")
    parser.add_argument("--jobs", type=int, default=1, help="commands run at once (default 1)")
    args = parser.parse_args(argv)
    manifest = load_manifest(args.manifest)
    unknown = [output for output in args.outputs if output not in manifest]
    if unknown:
        parser.error(f"not in {args.manifest}: {', '.join(unknown)}")
    outputs = args.outputs or list(manifest)
    try:
        if not args.check:
            regenerate(manifest, outputs, args.jobs)
            print(f"regenerated {len(outputs)} output(s)")
            return 0
        differences = check(manifest, outputs, args.jobs)
    except RuntimeError as error:
        print(f"regenerate: {error}", file=sys.stderr)
        return 2
    differing = {output: lines for output, lines in differences.items() if lines}
    for output, lines in differing.items():
        for line in lines:
            print(f"{output}/{line}" if (REPO / output).is_dir() else f"{output}: {line.partition(': ')[2]}")
    print(f"{len(differing)} of {len(outputs)} output(s) differ from the committed ones", file=sys.stderr)
    return 1 if differing else 0


if __name__ == "__main__":
    sys.exit(main())
