"""``sb3-fer sampling-frequency``: plot per-row draw counts (paper Figures 2 and 4) and print imbalance."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from sb3_fer.cli.common import BUFFERS
from sb3_fer.cli.errors import UserError


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "sampling-frequency",
        help="overall sampling frequency of uniform vs FER (paper Figs. 2 and 4)",
        description="Fill a buffer of N rows drawing one batch per insertion; plot draws per row.",
    )
    parser.add_argument("-N", "--n-rows", type=int, default=100_000, help="final buffer size N (default 1e5)")
    parser.add_argument("-b", "--batch-size", type=int, default=32, help="draws per insertion (default 32)")
    parser.add_argument(
        "--beta1", type=float, nargs="+", default=[1.0, 0.5, 1 / 3, 0.2, 0.1], help="FER beta1 values to compare"
    )
    parser.add_argument(
        "--samplers", nargs="+", default=[], help="extra samplers: registered buffers by name (e.g. ere cer cuer)"
    )
    parser.add_argument("--bins", type=int, default=100, help="bins of rows averaged in the plot")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("-o", "--output", type=Path, default=Path("sampling_frequency.png"), help="PNG path")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.n_rows < 10:
        raise UserError(f"--n-rows must be >= 10, got {args.n_rows}")
    if args.output.suffix.lower() != ".png" or args.output.is_dir():
        # matplotlib would add ".png" to a name without it (a directory "DIR" becomes "DIR.png").
        raise UserError(f"-o must name a .png file, got {str(args.output)!r}")
    if args.bins < 1:
        raise UserError(f"--bins must be >= 1, got {args.bins}")
    if args.batch_size < 1:
        raise UserError(f"--batch-size must be >= 1, got {args.batch_size}")
    for beta1 in args.beta1:
        if not math.isfinite(beta1) or beta1 <= 0:
            raise UserError(f"--beta1 values must be finite and > 0, got {beta1}")
    unknown = [name for name in args.samplers if name not in BUFFERS]
    if unknown:
        raise UserError(f"unknown sampler {unknown[0]!r}; choose from {', '.join(BUFFERS)}")
    # Only now: matplotlib, and the samplers' buffers with torch (seconds), which a mistake in the flags
    # must not wait for.
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from sb3_fer.diagnostics import (
        AgeSampler,
        buffer_age_sampler,
        imbalance,
        simulate_draw_counts,
        uniform_age_sampler,
        uniform_expected_counts,
    )

    # Each sampler is the buffer itself, of N rows, over a run of N insertions (buffer_age_sampler): ERE
    # anneals eta over it, tgeom's scale and the trees are N; PER and LAP are fed i.i.d. TD errors (a model).
    samplers: dict[str, AgeSampler] = {"uniform": uniform_age_sampler}
    samplers.update(
        {f"FER beta1={beta1:.3g}": buffer_age_sampler("fer", args.n_rows, beta1=beta1) for beta1 in args.beta1}
    )
    for name in args.samplers:
        samplers[name] = buffer_age_sampler(name, args.n_rows)

    figure, axis = plt.subplots(figsize=(8, 4.5))
    # Per-row counts are Poisson-noisy: plot the mean draws per row over equal-width bins of rows.
    n_bins = min(args.bins, args.n_rows)
    edges = np.linspace(0, args.n_rows, n_bins + 1).astype(int)
    centres = (edges[:-1] + edges[1:]) / 2

    def binned(values: np.ndarray) -> np.ndarray:
        return np.add.reduceat(values, edges[:-1]) / np.diff(edges)

    print(f"N={args.n_rows}, batch={args.batch_size}, seed={args.seed}")
    print(f"{'sampler':<22}{'oldest/newest':>15}{'oldest/middle':>15}")
    for label, sampler in samplers.items():
        counts = simulate_draw_counts(sampler, args.n_rows, args.batch_size, seed=args.seed)
        ratios = imbalance(counts)
        print(f"{label:<22}{ratios['oldest/newest']:>15.2f}{ratios['oldest/middle']:>15.2f}")
        axis.plot(centres, binned(counts), lw=1.2, label=label)
    expected = binned(uniform_expected_counts(args.n_rows, args.batch_size))
    axis.plot(centres, expected, "k--", lw=1, label="eq. 13 (uniform, exact)")
    axis.set(xlabel="buffer index (0 = oldest)", ylabel=f"mean overall draws per row ({n_bins} bins)")
    axis.set_title(f"Overall sampling frequency, N={args.n_rows}, b={args.batch_size}")
    axis.legend(fontsize=8)
    figure.tight_layout()
    args.output.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(args.output, dpi=120)
    print(f"wrote {args.output}")
    return 0
