"""benchmarks/plot_tuning.py: the trials table and the beta1 figure of a study, on a study made by hand."""

import csv

import optuna

from tests.helpers import load_benchmark_script


def test_complete_pruned_and_failed_trials_are_counted_and_tabled(tmp_path, capsys):
    storage = f"sqlite:///{tmp_path / 'optuna.db'}"
    study = optuna.create_study(study_name="s", storage=storage, direction="maximize")
    beta1 = optuna.distributions.FloatDistribution(0.1, 3.0, log=True)
    for value, state in ((100.0, "complete"), (200.0, "complete"), (50.0, "pruned"), (None, "fail")):
        trial = study.ask({"beta1": beta1})
        trial.report(value or 0.0, 10000)
        if state == "complete":
            study.tell(trial, value)
        else:
            study.tell(trial, state=getattr(optuna.trial.TrialState, state.upper()))
    assert load_benchmark_script("plot_tuning").main([str(tmp_path), "--study-name", "s"]) == 0
    assert "2 complete, 1 pruned, 1 fail, 0 running" in capsys.readouterr().out
    with open(tmp_path / "trials.csv", newline="") as stream:
        rows = list(csv.DictReader(stream))
    assert [row["state"] for row in rows] == ["COMPLETE", "COMPLETE", "PRUNED", "FAIL"]
    assert all(0.1 <= float(row["params_beta1"]) <= 3.0 for row in rows)
    assert (tmp_path / "beta1.png").stat().st_size > 0
