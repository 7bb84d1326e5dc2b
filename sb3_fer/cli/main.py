"""Entry point of the ``sb3-fer`` console script: one subcommand per module in ``SUBCOMMANDS``.

Building the parser imports every subcommand module, so none of them may import torch or SB3 at module
level (``sb3-fer --help`` would take seconds): they do in the function that runs the verb.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence
from typing import NoReturn

from sb3_fer import __version__
from sb3_fer.cli.errors import UserError
from sb3_fer.cli.extras import missing_extra

# Each module defines ``add_parser(subparsers)`` which registers its subcommand and sets
# ``func`` (called with the parsed namespace) as the parser default.
SUBCOMMANDS = [
    "sb3_fer.cli.sampling_frequency",
    "sb3_fer.cli.bench",
    "sb3_fer.cli.report",
    "sb3_fer.cli.train",
    "sb3_fer.cli.tune",
]


class OneLineErrorParser(argparse.ArgumentParser):
    """argparse's errors as one line (``sb3-fer bench: error: ...``) and exit 2, without the usage block;
    ``--help`` still shows the usage."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineErrorParser(prog="sb3-fer", description="Focused Experience Replay for Stable-Baselines3")
    parser.add_argument("--version", action="version", version=f"sb3-fer {__version__}")
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module_name in SUBCOMMANDS:
        importlib.import_module(module_name).add_parser(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    try:
        parser = build_parser()
    except ModuleNotFoundError as error:  # a core-only install: the verbs' modules need the lab extra
        if os.environ.get("SB3_FER_DEBUG") or (line := missing_extra(error)) is None:
            raise
        print(f"sb3-fer: error: {line}", file=sys.stderr)
        return 2
    args = parser.parse_args(argv)
    try:
        result = args.func(args)
    except ModuleNotFoundError as error:
        if os.environ.get("SB3_FER_DEBUG") or (line := missing_extra(error)) is None:
            raise
        print(f"sb3-fer {args.command}: error: {line}", file=sys.stderr)
        return 2
    except (UserError, ValueError, TypeError) as error:
        # Our validation raises ValueError/TypeError naming the parameter; show just that line
        # (SB3_FER_DEBUG=1 shows the traceback instead, for when the error is ours, not the user's).
        if os.environ.get("SB3_FER_DEBUG"):
            raise
        print(f"sb3-fer {args.command}: error: {error}", file=sys.stderr)
        return 2
    except OSError as error:
        # A path the flags named that the system refuses (ENOENT under /proc, EROFS, ENOSPC, EACCES...).
        if os.environ.get("SB3_FER_DEBUG"):
            raise
        print(f"sb3-fer {args.command}: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"sb3-fer {args.command}: interrupted", file=sys.stderr)
        return 130
    return int(result or 0)


if __name__ == "__main__":
    sys.exit(main())
