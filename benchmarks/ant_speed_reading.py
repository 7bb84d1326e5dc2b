"""Read the TD3 headline on Ant-v5 by the rule RESULTS 8.2 pre-registers: is TD3-FER "up to 2.5x" faster?

- U, the untrained score: the mean of every run's step-0 evaluation. T1 = 1.5 U (primary threshold);
  T2 = the report's default, 80% of the best seed-mean final, shown only where T2 > T1.
- Learning speed: the report's speed-up of FER over uniform to T1 (steps of the seed-mean curves, with
  its 95% bootstrap interval), read as "the 2.5x is reproduced" (point at least 2, lower end above 1),
  "faster, less than the paper's" (lower end above 1, point below 2), "no speed-up shown" (interval
  holds 1), "slower" (upper end below 1). Beside it each seed's steps to T1 and the seed pairs won on
  them (fewer steps wins; a seed that never reaches T1 is later than any that does, two that never do
  tie), in 8.2's words: 9 of 9 "beats", 7-8 "ahead, not shown", 3-6 "level", 1-2 "behind, not
  shown", 0 "loses". The same against PER.
- Secondary: seed pairs won on the final return and on the mean return over training (each run's AUC), in
  the same words, FER against uniform and PER, PER against uniform; and the ratio of the mean AUCs.

T1 is used as printed, to 1 decimal, so that ``sb3-fer report --threshold Ant-v5=T1`` (the committed
record) times the same threshold. ``--max-step 100000`` reads the same runs as they stood at 100k. Read
only once all 9 runs have finished; before that it names the missing runs and exits 1.

    python benchmarks/ant_speed_reading.py benchmarks/results/ant-td3-300k [--max-step 100000]
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from sb3_fer.benchmark import efficiency as eff
from sb3_fer.benchmark.pairwise import pairs_won
from sb3_fer.benchmark.report import Report, build_report
from sb3_fer.benchmark.report_config import ReportConfig
from sb3_fer.benchmark.results import load_design
from sb3_fer.benchmark.schema import ResultsError

ENV, ALGO, BUFFERS = "Ant-v5", "td3", ("uniform", "per", "fer")
PAIRS = (("fer", "uniform"), ("per", "uniform"), ("fer", "per"))  # (method, baseline), as 8.2 names them


def pair_words(won: float, pairs: int) -> str:
    """8.2's words for ``won`` of ``pairs`` seed pairs (with 9: 9, 7-8.5, 3-6.5, 0.5-2.5, 0; RESULTS' table)."""
    if won == pairs:
        return "beats"
    if won == 0:
        return "loses"
    if won >= 7 / 9 * pairs:
        return "ahead, not shown"
    return "behind, not shown" if won < 3 / 9 * pairs else "level"


def speed_verdict(point: float, low: float, high: float) -> str:
    if math.isnan(low) or math.isnan(high):
        return "not read: neither curve reaches it (8.2 has no word for that)"
    if low > 1:
        return "the 2.5x is reproduced" if point >= 2 else "faster, less than the paper's"
    return "slower" if high < 1 else "no speed-up shown"


def seed_steps(results: pd.DataFrame, buffer: str, threshold: float) -> dict[int, float]:
    """Each seed's first step at ``threshold`` (counted from below it), ``inf`` where it never gets there."""
    runs = results[results["buffer"] == buffer]
    steps = {}
    for seed, run in runs.groupby("seed"):
        run = run.sort_values("step")
        reached = eff.first_step_reaching(run["step"].to_numpy(), run["return"].to_numpy(), threshold)
        steps[int(seed)] = math.inf if reached is None else float(reached)
    return steps


def steps_pairs(ours: dict[int, float], theirs: dict[int, float]) -> float:
    """Pairs won on steps to the threshold: fewer steps wins, ties (two that never reach it) one half."""
    return pairs_won(-np.fromiter(ours.values(), float), -np.fromiter(theirs.values(), float))


def shown_steps(steps: dict[int, float]) -> str:
    return ", ".join("never" if math.isinf(v) else f"{v:.0f}" for v in steps.values())


def speed_row(report: Report, method: str) -> pd.Series:
    efficiency = report.efficiency.set_index(["env", "method"])
    return efficiency.loc[(ENV, f"{ALGO}/{method}")]


def speed_table(results: pd.DataFrame, threshold: float, name: str) -> dict[str, Report]:
    """Print the speed-ups to ``threshold`` with their verdicts and seed pairs; return the reports per baseline."""
    reports = {b: build_report(results, ReportConfig(baseline=b, thresholds={ENV: threshold})) for b in BUFFERS[:2]}
    steps = {buffer: seed_steps(results, buffer, threshold) for buffer in BUFFERS}
    columns = f"speed-up to {name} (95% CI) | verdict | steps to {name} per seed | pairs won on steps | words"
    print(f"| method | against | {columns} |")
    print("|---|---|---|---|---|---|---|")
    for method, base in PAIRS:
        row = speed_row(reports[base], method)
        point, low, high = float(row["speed_up"]), float(row["speed_up_low"]), float(row["speed_up_high"])
        relation = row["speed_up_relation"]
        if math.isnan(point):
            shown = relation  # "neither reached": no ratio, no interval
        else:
            shown = f"{'' if relation == '=' else relation}{point:.2f} [{low:.2f}, {high:.2f}]"
        won, pairs = steps_pairs(steps[method], steps[base]), len(steps[method]) * len(steps[base])
        print(
            f"| {method} | {base} | {shown} | {speed_verdict(point, low, high)} | {shown_steps(steps[method])} "
            f"| {won:g} of {pairs} | {pair_words(won, pairs)} |"
        )
    print(f"\nuniform's steps to {name} per seed: {shown_steps(steps['uniform'])}\n")
    return reports


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dirs", nargs="+", type=Path, metavar="DIR")
    parser.add_argument("--max-step", type=int, help="read the runs as they stood at this step")
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    args = parser.parse_args(argv)
    if args.max_step is not None and args.max_step < 1:
        print(f"--max-step must be a positive env step, got {args.max_step}", file=sys.stderr)
        return 2
    try:
        results = load_design(args.dirs, ALGO, BUFFERS, [ENV], args.seeds)
        if args.max_step is not None:
            results = results[results["step"] <= args.max_step].reset_index(drop=True)
        untrained = results.loc[results["step"] == 0, "return"]
        if len(untrained) != len(BUFFERS) * len(args.seeds):
            raise ResultsError(f"{len(untrained)} step-0 evaluations, not one per run: no untrained score U")
        t1 = round(1.5 * float(untrained.mean()), 1)
        t2 = float(build_report(results).efficiency["threshold"].iloc[0])  # the report's default: 80% of the best
        last = int(results["step"].max())
        print(f"{ENV}, steps 0-{last}: U = {untrained.mean():.1f}, T1 = 1.5 U = {t1:.1f}, T2 = {t2:.1f}")
        print(f"(the record: sb3-fer report DIR --finished-only --threshold {ENV}={t1:.1f} ...)\n")
        reports = speed_table(results, t1, "T1")
        if t2 > t1:
            speed_table(results, t2, "T2")
        else:
            print("T2 is not above T1: not read (8.2)\n")
        tables = {b: r.versus_baseline([f"{ALGO}/{m}" for m in BUFFERS if m != b], [ENV]) for b, r in reports.items()}
    except ResultsError as error:
        print(f"not read: {error}", file=sys.stderr)
        return 1
    for warning in reports["uniform"].warnings:
        print(f"warning: {warning}", file=sys.stderr)
    runs = reports["uniform"].runs.set_index(["buffer", "seed"])
    columns = "pairs won on the final return | words | on the mean return over training | words | AUC ratio"
    print(f"| method | against | {columns} |")
    print("|---|---|---|---|---|---|---|")
    for method, base in PAIRS:
        row = tables[base].set_index(["env", "method"]).loc[(ENV, f"{ALGO}/{method}")]
        won, pairs = float(row["pairs_won"]), int(row["pairs"])
        auc_won = pairs_won(runs.loc[method, "auc"].to_numpy(), runs.loc[base, "auc"].to_numpy())
        print(
            f"| {method} | {base} | {won:g} of {pairs} | {pair_words(won, pairs)} "
            f"| {auc_won:g} of {pairs} | {pair_words(auc_won, pairs)} | {row['auc_ratio']:.2f} |"
        )
    finals = runs["final"]
    print("\nfinal return per seed: " + "; ".join(f"{b} {', '.join(f'{v:.1f}' for v in finals[b])}" for b in BUFFERS))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
