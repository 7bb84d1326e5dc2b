"""Read the held-out check of TD3-FER's chosen repair by the rule RESULTS 8.5 pre-registers.

Three checks, each of the chosen candidate against uniform on the final return (the report's, mean of the
last 3 evaluations), seeds 0-2, 100k steps: TD3 Walker2d-v5 at least 3 of 9 seed pairs won, SAC
HalfCheetah-v5 at least 3 of 9, SAC Hopper-v5 at least 7 of 9 (the default's lead kept). The candidate
*passes on an algorithm* when every check of that algorithm holds; it becomes that algorithm's default
only then (item 7 of issue #37), and it *passes* when it passes on both. Beside each check, for context
and not read, the algorithm's default FER (TD3 ``fer``, SAC ``fer-window``) against the same uniform runs,
and every AUC ratio. Each algorithm given (``--td3``, ``--sac``, or both) is read only once every run of
its design has finished; before that it names the missing runs and exits 1. With one algorithm given, the
other is "not read" and no overall verdict is printed: an algorithm's verdict depends on its own checks
only. Prints markdown.

    python benchmarks/heldout_reading.py --candidate NAME \
        --td3 benchmarks/results/td3-walker2d-100k benchmarks/results/td3-walker2d-heldout-100k \
        --sac benchmarks/results/halfcheetah-sac-100k benchmarks/results/hopper-sac-100k \
        benchmarks/results/{halfcheetah,hopper}-sac-100k-variants/fer-window-seed{0,1,2} \
        benchmarks/results/sac-heldout-100k
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sb3_fer.benchmark.report import build_report
from sb3_fer.benchmark.report_config import ReportConfig
from sb3_fer.benchmark.results import load_design
from sb3_fer.benchmark.schema import ResultsError

CHECKS = (("td3", "Walker2d-v5", 3), ("sac", "HalfCheetah-v5", 3), ("sac", "Hopper-v5", 7))
DEFAULTS = {"td3": "fer", "sac": "fer-window"}  # each algorithm's default FER before the check
BASELINE = "uniform"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--candidate", required=True, help="the chosen candidate (benchmarks/candidate_choice.py)")
    parser.add_argument("--td3", nargs="+", type=Path, metavar="DIR")
    parser.add_argument("--sac", nargs="+", type=Path, metavar="DIR")
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    args = parser.parse_args(argv)
    dirs = {algo: given for algo, given in (("td3", args.td3), ("sac", args.sac)) if given}
    if not dirs:
        parser.error("give --td3 DIR..., --sac DIR..., or both")
    tables = {}
    try:
        for algo in dirs:
            envs = [env for check_algo, env, _ in CHECKS if check_algo == algo]
            buffers = [BASELINE, DEFAULTS[algo], args.candidate]
            report = build_report(
                load_design(dirs[algo], algo, buffers, envs, args.seeds), ReportConfig(baseline=BASELINE)
            )
            tables[algo] = report.versus_baseline([f"{algo}/{b}" for b in buffers[1:]], envs)
            for warning in report.warnings:
                print(f"warning: {warning}", file=sys.stderr)
    except ResultsError as error:
        print(f"not read: {error}", file=sys.stderr)
        return 1
    print(f"| algo | env | {args.candidate}: pairs won | needed | holds | AUC ratio | default: pairs won | AUC ratio |")
    print("|---|---|---|---|---|---|---|---|")
    passed = {}
    for algo, env, needed in CHECKS:
        if algo not in dirs:
            continue
        table = tables[algo].set_index(["env", "method"])
        ours, default = table.loc[(env, f"{algo}/{args.candidate}")], table.loc[(env, f"{algo}/{DEFAULTS[algo]}")]
        holds = bool(ours["pairs_won"] >= needed)
        passed[algo] = passed.get(algo, True) and holds
        pairs = int(ours["pairs"])
        print(
            f"| {algo} | {env} | {ours['pairs_won']:g} of {pairs} | {needed} | {'yes' if holds else 'no'} "
            f"| {ours['auc_ratio']:.2f} | {default['pairs_won']:g} of {pairs} | {default['auc_ratio']:.2f} |"
        )
    print()
    for algo in DEFAULTS:
        print(f"{algo}: {('passes' if passed[algo] else 'fails') if algo in passed else 'not read'}")
    if len(passed) == len(DEFAULTS):
        print(f"{args.candidate}: {'passes' if all(passed.values()) else 'does not pass'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
