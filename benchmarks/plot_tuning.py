"""The trials of an ``sb3-fer tune`` study: its table (``trials.csv``) and return against ``beta1`` (``beta1.png``).

Complete trials are drawn at their final mean return, pruned ones at their last reported evaluation
(marked apart, with the step), on a log ``beta1`` axis; failed and running trials are counted, not drawn.

    python benchmarks/plot_tuning.py benchmarks/results/tune-td3-halfcheetah-beta1 --study-name td3-HalfCheetah-v5-beta1
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import optuna  # noqa: E402

from sb3_fer.tuning.storage import open_storage  # noqa: E402


def plot_study(study: optuna.Study, out: Path) -> dict[str, int]:
    """Write ``out/trials.csv`` and ``out/beta1.png``; returns the count of trials per state."""
    out.mkdir(parents=True, exist_ok=True)
    study.trials_dataframe().to_csv(out / "trials.csv", index=False)
    counts: dict[str, int] = {}
    fig, ax = plt.subplots(figsize=(6, 4))
    for state, marker, label in (
        (optuna.trial.TrialState.COMPLETE, "o", "complete (final return)"),
        (optuna.trial.TrialState.PRUNED, "x", "pruned (last evaluation)"),
    ):
        trials = [t for t in study.get_trials(deepcopy=False, states=(state,)) if "beta1" in t.params]
        counts[state.name.lower()] = len(trials)
        values = [t.value if state == optuna.trial.TrialState.COMPLETE else _last_report(t) for t in trials]
        kept = [(t.params["beta1"], v) for t, v in zip(trials, values) if v is not None]
        if kept:
            ax.scatter(*zip(*kept), marker=marker, label=label)
    for state in (optuna.trial.TrialState.FAIL, optuna.trial.TrialState.RUNNING):
        counts[state.name.lower()] = len(study.get_trials(deepcopy=False, states=(state,)))
    ax.set_xscale("log")
    ax.set_xlabel("beta1 (window sigma = beta1 * N)")
    ax.set_ylabel("mean evaluation return")
    ax.set_title(study.study_name)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "beta1.png", dpi=120)
    plt.close(fig)
    return counts


def _last_report(trial: optuna.trial.FrozenTrial) -> float | None:
    if not trial.intermediate_values:
        return None
    return trial.intermediate_values[max(trial.intermediate_values)]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("directory", type=Path, help="holds optuna.db (the study's SQLite storage)")
    parser.add_argument("--study-name", required=True)
    parser.add_argument("--storage", help="default sqlite:///DIR/optuna.db")
    args = parser.parse_args(argv)
    storage = open_storage(args.storage or f"sqlite:///{(args.directory / 'optuna.db').resolve()}")
    study = optuna.load_study(study_name=args.study_name, storage=storage)
    counts = plot_study(study, args.directory)
    print(f"{args.directory}/trials.csv, beta1.png: " + ", ".join(f"{n} {state}" for state, n in counts.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
