"""Read a ``--critic-probe`` grid by the rule its grid file pre-registers (halfcheetah-td3-100k-probe.yml).

Per run, each measure's value is its mean over the evaluations at steps ``--from-step`` to the end:
``probe/q_bias_relative`` (H1), the ratio ``probe/critic_loss_old / probe/critic_loss_recent`` taken at
each evaluation (H2), ``probe/saturation`` (H3) and ``probe/age`` (the precondition). Over the cross-seed
pairs (method seed i against baseline seed j) a hypothesis is "supported" when the method's value lies
on its side (higher) in all of them, "ruled out" at 4 of 9 or fewer (the same share for other counts),
"not shown either way" between; the age must be lower for the method in every pair. Spearman's rho of
each measure against the final return (mean of the last 3 evaluations) within the method's runs says
whether it also orders them. Prints markdown tables.

    python benchmarks/critic_probe_reading.py benchmarks/results/halfcheetah-td3-100k-probe
"""

from __future__ import annotations

import argparse
import itertools
import sys
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from sb3_fer.benchmark.schema import load_diagnostics, load_results

MEASURES = {
    "H1 over-estimation (q_bias_relative)": "probe/q_bias_relative",
    "H2 forgetting (loss old / recent)": "loss_ratio",
    "H3 saturation": "probe/saturation",
    "precondition: age (lower)": "probe/age",
}


def run_values(directory: Path, from_step: int, n_final: int = 3) -> pd.DataFrame:
    """One row per finished run: buffer, seed, each measure's mean from ``from_step``, the final return."""
    results, _ = load_results([directory], finished_only=True)
    diagnostics = load_diagnostics([directory])
    probe = diagnostics[diagnostics["name"].str.startswith("probe/") & (diagnostics["step"] >= from_step)]
    if probe.empty:
        return pd.DataFrame()
    wide = probe.pivot_table(index=["buffer", "seed", "step"], columns="name", values="value").reset_index()
    wide["loss_ratio"] = wide["probe/critic_loss_old"] / wide["probe/critic_loss_recent"]
    measures = wide.groupby(["buffer", "seed"])[list(MEASURES.values())].mean()
    finals = results.sort_values("step").groupby(["buffer", "seed"])["return"].apply(lambda r: r.tail(n_final).mean())
    return measures.join(finals.rename("final"), how="inner").reset_index()


def read(values: pd.DataFrame, method: str, baseline: str) -> list[str]:
    ours, theirs = values[values["buffer"] == method], values[values["buffer"] == baseline]
    lines = ["| measure | pairs on its side | verdict | Spearman rho (measure, final) within " + method + " |"]
    lines.append("|---|---|---|---|")
    for label, column in MEASURES.items():
        pairs = list(itertools.product(ours[column], theirs[column]))
        lower = column == "probe/age"
        won = sum((a < b) if lower else (a > b) for a, b in pairs)
        n = len(pairs)
        if lower:
            verdict = "holds" if won == n else "fails: nothing else is read"
        elif won == n:
            verdict = "supported"
        elif won <= 4 * n / 9:
            verdict = "ruled out"
        else:
            verdict = "not shown either way"
        constant = ours[column].nunique() < 2 or ours["final"].nunique() < 2  # rho undefined
        rho = np.nan if constant else stats.spearmanr(ours[column], ours["final"]).statistic
        lines.append(f"| {label} | {won} of {n} | {verdict} | {rho:.2f} |")
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("directory", type=Path)
    parser.add_argument("--from-step", type=int, default=20_000)
    parser.add_argument("--method", default="fer")
    parser.add_argument("--baseline", default="uniform")
    args = parser.parse_args(argv)
    values = run_values(args.directory, args.from_step)
    if values.empty:
        print(f"{args.directory}: no finished run with probe/* rows", file=sys.stderr)
        return 1
    columns = ["buffer", "seed", *MEASURES.values(), "final"]
    print("| " + " | ".join(columns) + " |")
    print("|" + "---|" * len(columns))
    for row in values[columns].itertuples(index=False):
        print("| " + " | ".join(str(v) if isinstance(v, str | int) else f"{v:.4g}" for v in row) + " |")
    print()
    print("\n".join(read(values, args.method, args.baseline)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
