"""``sb3-fer report``: learning curves, final-return, sample-efficiency and aggregate tables of benchmark results."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from sb3_fer.cli.common import check_output_dir
from sb3_fer.cli.errors import UserError


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "report",
        help="analyse results.csv of benchmark runs: curves, tables, IQM and probability of improvement",
        description=(
            "Read DIR/results.csv of one or more result directories (shards are concatenated, repeated "
            "(env, algo, buffer, seed, step) rows dropped) and write curves_<env>.png, diagnostics_<env>.png "
            "(from DIR/diagnostics.csv), CSV tables and summary.md into OUT; the markdown is printed, and the "
            "files written are listed on stderr. Definitions are in summary.md."
        ),
    )
    parser.add_argument("dirs", nargs="+", type=Path, metavar="DIR", help="result directory with results.csv")
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="OUT", help="output folder")
    parser.add_argument(
        "--threshold",
        action="append",
        default=[],
        metavar="ENV=VALUE",
        help="return threshold of ENV for steps-to-threshold (default: best - (1 - fraction) * |best|)",
    )
    parser.add_argument(
        "--threshold-fraction",
        type=float,
        default=0.8,
        help="fraction of the best final return used as the default threshold (default 0.8)",
    )
    parser.add_argument(
        "--normalize",
        action="append",
        default=[],
        metavar="ENV=LOW:HIGH",
        help="score normalisation of ENV (default: min and max of its per-run final returns)",
    )
    parser.add_argument("--final-evals", type=int, default=3, help="evaluations averaged as final return (3)")
    parser.add_argument("--baseline", help="buffer compared against; must have runs (default uniform, if it has)")
    parser.add_argument("--n-resamples", type=int, default=10_000, help="bootstrap resamples (default 10000)")
    parser.add_argument("--confidence", type=float, default=0.95, help="interval coverage (default 0.95)")
    parser.add_argument("--seed", type=int, default=0, help="bootstrap seed (default 0)")
    parser.add_argument(
        "--buffers", nargs="+", metavar="NAME", help="report only these buffers or variants (default: all)"
    )
    parser.add_argument(
        "--finished-only", action="store_true", help="leave out runs still in progress (no runs/<run>.json yet)"
    )
    parser.add_argument(
        "--max-step",
        type=int,
        metavar="STEP",
        help="report the evaluations up to env step STEP only: the runs as they stood at that budget",
    )
    parser.add_argument(
        "--allow-mixed-settings",
        action="store_true",
        help="merge runs of one method made with different settings (default: refuse, naming them)",
    )
    parser.set_defaults(func=run)


def _env_value(text: str, option: str, form: str) -> tuple[str, str]:
    env, separator, value = text.rpartition("=")
    if not separator or not env or not value:
        raise UserError(f"{option} expects {form}, got {text!r}")
    return env, value


def _float(text: str, option: str, whole: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise UserError(f"{option}: {text!r} in {whole!r} is not a number") from None
    if not math.isfinite(value):
        raise UserError(f"{option}: {whole!r} must be finite")
    return value


def parse_thresholds(items: list[str]) -> dict[str, float]:
    """``ENV=VALUE`` items to a dict; the value follows the last ``=`` (env ids may contain ``:`` or ``/``)."""
    thresholds = {}
    for item in items:
        env, value = _env_value(item, "--threshold", "ENV=VALUE")
        thresholds[env] = _float(value, "--threshold", item)
    return thresholds


def parse_normalize(items: list[str]) -> dict[str, tuple[float, float]]:
    """``ENV=LOW:HIGH`` items to a dict of ``(low, high)``."""
    bounds = {}
    for item in items:
        env, value = _env_value(item, "--normalize", "ENV=LOW:HIGH")
        low, separator, high = value.partition(":")
        if not separator:
            raise UserError(f"--normalize expects ENV=LOW:HIGH, got {item!r}")
        bounds[env] = (_float(low, "--normalize", item), _float(high, "--normalize", item))
        if not bounds[env][0] < bounds[env][1]:
            raise UserError(f"--normalize needs LOW < HIGH, got {item!r}")
    return bounds


def run(args: argparse.Namespace) -> int:
    from sb3_fer.benchmark.report_config import ReportConfig
    from sb3_fer.benchmark.schema import ResultsError, check_result_dirs

    # ReportConfig validates the values; its ValueError names the option and becomes a one-line error.
    config = ReportConfig(
        final_evals=args.final_evals,
        threshold_fraction=args.threshold_fraction,
        thresholds=parse_thresholds(args.threshold),
        normalize=parse_normalize(args.normalize),
        baseline=args.baseline or "uniform",
        require_baseline=args.baseline is not None,
        n_resamples=args.n_resamples,
        confidence=args.confidence,
        seed=args.seed,
    )
    check_output_dir("-o/--output", args.output)
    if args.max_step is not None and args.max_step < 1:
        raise UserError(f"--max-step must be a positive env step, got {args.max_step}")
    try:
        check_result_dirs(args.dirs)
        # Only now: pandas, scipy and matplotlib (seconds), which a mistake in the flags must not wait for.
        from sb3_fer.benchmark.writer import write_report

        markdown, report = write_report(
            args.dirs,
            args.output,
            config,
            args.allow_mixed_settings,
            args.buffers,
            args.finished_only,
            args.max_step,
        )
    except ResultsError as error:
        raise UserError(str(error)) from None
    print(markdown)
    for warning in report.warnings:
        print(f"sb3-fer report: warning: {warning}", file=sys.stderr)
    names = ", ".join(path.name for path in report.files)
    print(f"wrote {len(report.files)} files into {args.output}: {names}", file=sys.stderr)
    return 0
