"""Choose TD3-FER's repair by the rule RESULTS 8.5 pre-registers, from the runs alone.

Finals and AUC are the report's (``sb3-fer report``'s defaults: final = mean of the last 3 evaluations,
AUC = mean return over the common evaluation grid), computed by :func:`build_report` over the given
directories, restricted to one algo, the development envs and the seeds. Per candidate and env:

- *pairs won*: of the ``n m`` seed pairs against the baseline, those with the higher final (ties one half);
- *AUC ratio*: the candidate's mean AUC over the baseline's on that env.

A candidate is *eligible* when it wins at least ``--min-pairs`` pairs on every env; the chosen one is the
eligible candidate with the highest mean AUC ratio over the envs, rounded to 2 decimals, the earlier of
``--candidates`` (the smaller change) winning a tie. None eligible: none chosen, and that is the result.
The rule is read only once every candidate has every seed finished on every env; before that it says
which runs are missing and exits 1. Prints markdown.

    python benchmarks/candidate_choice.py benchmarks/results/td3-100k benchmarks/results/td3-candidates-100k \
        benchmarks/results/td3-candidates-tuned-100k
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from sb3_fer.benchmark.report import Report, build_report
from sb3_fer.benchmark.report_config import ReportConfig
from sb3_fer.benchmark.results import load_design
from sb3_fer.benchmark.schema import ResultsError

CANDIDATES = ("fer-mix25", "fer-mix50", "fer-tuned")  # RESULTS 8.5's tie order: the smaller change first
ENVS = ("HalfCheetah-v5", "Hopper-v5")


def readings(report: Report, algo: str, candidates: Sequence[str], envs: Sequence[str]) -> pd.DataFrame:
    """One row per (candidate, env), in ``candidates``' order: ``pairs_won``, ``pairs``, ``auc``,
    ``baseline_auc``, ``auc_ratio``; ResultsError where one of them cannot be read."""
    table = report.versus_baseline([f"{algo}/{name}" for name in candidates], envs)
    table = table.assign(candidate=table["method"].str.removeprefix(f"{algo}/"))
    order = {name: i for i, name in enumerate(candidates)}
    table = table[table["candidate"].isin(order) & table["env"].isin(envs)]
    table = table.assign(order=table["candidate"].map(order)).sort_values(["order", "env"]).drop(columns="order")
    return table.reset_index(drop=True)


def choose(table: pd.DataFrame, candidates: Sequence[str], min_pairs: float) -> tuple[pd.DataFrame, str | None]:
    """Per candidate: ``eligible`` and ``mean_auc_ratio``; and the chosen one (``None`` if none is eligible)."""
    grouped = table.groupby("candidate")
    verdicts = pd.DataFrame(
        {
            "eligible": grouped["pairs_won"].min() >= min_pairs,
            "mean_auc_ratio": grouped["auc_ratio"].mean(),
        }
    ).reindex(list(candidates))
    eligible = verdicts[verdicts["eligible"]]
    if eligible.empty:
        return verdicts, None
    rounded = eligible["mean_auc_ratio"].round(2)
    return verdicts, str(rounded[rounded == rounded.max()].index[0])  # the first in tie order


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dirs", nargs="+", type=Path, metavar="DIR")
    parser.add_argument("--algo", default="td3")
    parser.add_argument("--baseline", default="uniform")
    parser.add_argument("--candidates", nargs="+", default=list(CANDIDATES), help="in tie order")
    parser.add_argument("--envs", nargs="+", default=list(ENVS))
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    parser.add_argument("--min-pairs", type=float, default=3, help="pairs won against the baseline, on every env")
    args = parser.parse_args(argv)
    if args.baseline in args.candidates or len(set(args.candidates)) < len(args.candidates):
        print(
            f"--candidates {' '.join(args.candidates)}: each once, and not the baseline {args.baseline!r}",
            file=sys.stderr,
        )
        return 2
    try:
        results = load_design(args.dirs, args.algo, [args.baseline, *args.candidates], args.envs, args.seeds)
        report = build_report(results, ReportConfig(baseline=args.baseline))
        table = readings(report, args.algo, args.candidates, args.envs)
    except ResultsError as error:
        print(f"not read: {error}", file=sys.stderr)
        return 1
    for warning in report.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    verdicts, chosen = choose(table, args.candidates, args.min_pairs)
    print(f"| candidate | env | pairs won of n m against {args.baseline} | mean AUC | {args.baseline}'s | ratio |")
    print("|---|---|---|---|---|---|")
    for row in table.itertuples(index=False):
        print(
            f"| {row.candidate} | {row.env} | {row.pairs_won:g} of {row.pairs} | {row.auc:.1f} "
            f"| {row.baseline_auc:.1f} | {row.auc_ratio:.2f} |"
        )
    print()
    print(f"| candidate | eligible (at least {args.min_pairs:g} pairs on every env) | mean AUC ratio |")
    print("|---|---|---|")
    for name, row in verdicts.iterrows():
        print(f"| {name} | {'yes' if row['eligible'] else 'no'} | {row['mean_auc_ratio']:.2f} |")
    print()
    print(f"chosen: {chosen}" if chosen else "chosen: none (no candidate is eligible)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
