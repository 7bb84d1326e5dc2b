"""Read the warm-up test by the rule RESULTS 8.6 pre-registers: does FER's edge shift with ``learning_starts``?

Two settings of one design (algo, envs, seeds, FER against uniform): ``--short`` (SB3's ``learning_starts``
100) and ``--long`` (the entries' 10000). Finals and AUC are the report's (``sb3-fer report``'s defaults),
each setting reported on its own. Per env and setting: the seed pairs FER wins against uniform on the final
return, and R, FER's mean AUC over uniform's (shown to 2 decimals; the rule compares the unrounded values).
The shift from long to short is

- **toward uniform** if R falls by at least 0.2 and the pairs won do not rise;
- **toward FER** if R rises by at least 0.2 and the pairs won do not fall;
- **no clear shift** otherwise.

Beside it, per arm, the cross-setting pairs: of its ``n m`` (short seed, long seed) pairs, those the short
warm-up wins on the final return (ties one half). The mechanism (FER's edge comes with the long warm-up)
**holds beyond SAC Walker2d** if every env shifts toward uniform, **does not hold here** if none does, and is
**mixed** otherwise. Read only once every run of both settings has finished; before that it names the
missing runs and exits 1; so it does where the runs' recorded ``learning_starts`` do not put every run of
``--short`` below every run of ``--long`` (the directories swapped). Prints markdown.

    python benchmarks/warmup_shift_reading.py --short benchmarks/results/td3-warmup100-100k \
        --long benchmarks/results/td3-100k
"""

from __future__ import annotations

import argparse
import itertools
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from sb3_fer.benchmark.pairwise import pairs_won
from sb3_fer.benchmark.report import Report, build_report
from sb3_fer.benchmark.report_config import ReportConfig
from sb3_fer.benchmark.results import load_design, run_learning_starts
from sb3_fer.benchmark.schema import ResultsError

SHIFT = 0.2


def shift(pairs_long: float, pairs_short: float, ratio_long: float, ratio_short: float) -> str:
    change = ratio_short - ratio_long
    if change <= -SHIFT + 1e-9 and pairs_short <= pairs_long:
        return "toward uniform"
    if change >= SHIFT - 1e-9 and pairs_short >= pairs_long:
        return "toward FER"
    return "no clear shift"


def warmups(dirs: Sequence[Path], results: pd.DataFrame) -> set[int]:
    """The ``learning_starts`` the runs' summaries record (runs that record none are left out)."""
    keys = results[["env", "algo", "buffer", "seed"]].drop_duplicates().itertuples(index=False, name=None)
    return set(run_learning_starts(dirs, keys).values())


def cross_pairs(short: Report, long: Report, env: str, method: str) -> tuple[float, int]:
    """Pairs of (short seed, long seed) of one method and env that the short setting wins, ties one half."""

    def finals(report: Report) -> np.ndarray:
        runs = report.runs
        return runs.loc[(runs["env"] == env) & (runs["method"] == method), "final"].to_numpy()

    a, b = finals(short), finals(long)
    return pairs_won(a, b), a.size * b.size


def overall(shifts: Sequence[str]) -> str:
    toward_uniform = sum(s == "toward uniform" for s in shifts)
    if toward_uniform == len(shifts):
        return "holds beyond SAC Walker2d"
    return "does not hold here" if toward_uniform == 0 else "mixed"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--short", nargs="+", type=Path, required=True, metavar="DIR")
    parser.add_argument("--long", nargs="+", type=Path, required=True, metavar="DIR")
    parser.add_argument("--algo", default="td3")
    parser.add_argument("--baseline", default="uniform")
    parser.add_argument("--method", default="fer")
    parser.add_argument("--envs", nargs="+", default=["HalfCheetah-v5", "Hopper-v5"])
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    args = parser.parse_args(argv)
    buffers = [args.baseline, args.method]
    try:
        short_runs, long_runs = (
            load_design(d, args.algo, buffers, args.envs, args.seeds) for d in (args.short, args.long)
        )
        starts = warmups(args.short, short_runs), warmups(args.long, long_runs)
        if starts[0] and starts[1] and max(starts[0]) >= min(starts[1]):
            raise ResultsError(
                f"learning_starts {sorted(starts[0])} of --short not below {sorted(starts[1])} of --long"
            )
        short, long = (build_report(r, ReportConfig(baseline=args.baseline)) for r in (short_runs, long_runs))
        method = f"{args.algo}/{args.method}"
        tables = [r.versus_baseline([method], args.envs).set_index(["env", "method"]) for r in (long, short)]
    except ResultsError as error:
        print(f"not read: {error}", file=sys.stderr)
        return 1
    for warning in short.warnings + long.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    print(f"learning_starts: short {sorted(starts[0]) or 'not recorded'}, long {sorted(starts[1]) or 'not recorded'}\n")
    rows, shifts = [], []
    for env in args.envs:
        (pl, rl), (ps, rs) = ((t.loc[(env, method), "pairs_won"], t.loc[(env, method), "auc_ratio"]) for t in tables)
        pairs = int(tables[0].loc[(env, method), "pairs"])
        shifts.append(shift(pl, ps, rl, rs))
        rows.append(f"| {env} | {pl:g} of {pairs} | {ps:g} of {pairs} | {rl:.2f} | {rs:.2f} | {shifts[-1]} |")
    print(f"| env | pairs {args.method} wins, long | short | R long | R short | shift |")
    print("|---|---|---|---|---|---|")
    print("\n".join(rows))
    print()
    print("| env | arm | cross-setting pairs the short warm-up wins |")
    print("|---|---|---|")
    for env, buffer in itertools.product(args.envs, buffers):
        won, n = cross_pairs(short, long, env, f"{args.algo}/{buffer}")
        print(f"| {env} | {buffer} | {won:g} of {n} |")
    print()
    print(f"mechanism: {overall(shifts)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
