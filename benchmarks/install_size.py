"""What a fresh ``pip install`` of sb3-fer brings: packages, megabytes on disk, ``import sb3_fer`` time.

Each spec is installed into a new virtual environment (with constraints.txt, so torch is the CPU build),
then the script counts the distributions there (pip itself and setuptools aside), sums the size of
site-packages, and times ``python -c "import sb3_fer"`` and ``import sb3_fer.buffers`` (the best of
five runs, each a new interpreter).

    python benchmarks/install_size.py .              # the core install of this checkout
    python benchmarks/install_size.py '.[lab]' /path/to/old/checkout
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CONSTRAINTS = Path(__file__).resolve().parents[1] / "constraints.txt"


def measure(spec: str) -> dict[str, object]:
    with tempfile.TemporaryDirectory() as tmp:
        venv = Path(tmp) / "venv"
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        python = venv / "bin" / "python"
        subprocess.run(
            [str(python), "-m", "pip", "install", "-q", "-c", str(CONSTRAINTS), spec], check=True, cwd=Path.cwd()
        )
        listed = subprocess.run(
            [str(python), "-m", "pip", "list", "--format=freeze"], check=True, capture_output=True, text=True
        ).stdout.split()
        packages = [line for line in listed if not line.lower().startswith(("pip==", "setuptools==", "sb3-fer=="))]
        (site,) = (venv / "lib").glob("python*/site-packages")
        size = sum(path.stat().st_size for path in site.rglob("*") if path.is_file() and not path.is_symlink())
        timings = {}
        for module in ("sb3_fer", "sb3_fer.buffers"):
            best = float("inf")
            for _ in range(5):
                start = time.perf_counter()
                subprocess.run([str(python), "-c", f"import {module}"], check=True, cwd=tmp)
                best = min(best, time.perf_counter() - start)
            timings[module] = best
        return {"spec": spec, "packages": len(packages), "megabytes": size / 1e6, "import_seconds": timings}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("specs", nargs="+", help="pip requirement specs (a path, a path with [extras])")
    for spec in parser.parse_args().specs:
        result = measure(spec)
        imports = ", ".join(f"import {name} {seconds:.2f} s" for name, seconds in result["import_seconds"].items())
        print(f"{spec}: {result['packages']} packages, {result['megabytes']:.0f} MB; {imports}", flush=True)


if __name__ == "__main__":
    main()
