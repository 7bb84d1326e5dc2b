"""``sb3-fer train`` and ``sb3-fer tune``: end to end on Pendulum with tiny budgets, shared studies, user errors."""

import csv
import os
import subprocess
import sys
import uuid

import numpy as np
import optuna
import pytest
import yaml

from sb3_fer import SAC, TD3, FERReplayBuffer, PERReplayBuffer
from sb3_fer.cli.main import main
from sb3_fer.tuning.objective import make_objective
from sb3_fer.tuning.space import search_space
from sb3_fer.tuning.study import DIGEST_ATTR, SEED_ATTR, SETTINGS_ATTR, TuneSettings
from sb3_fer.zoo import load_hyperparams, parse_hyperparams
from sb3_fer.zoo.resolve import resolve_config

TINY = ["-params", "policy_kwargs:dict(net_arch=[16])", "learning_starts:100", "batch_size:32"]
TUNE = ["tune", "--algo", "sac", "--env", "Pendulum-v1", "-n", "300", "--n-evaluations", "2", "--eval-episodes", "1"]
ENV = {**os.environ, "OMP_NUM_THREADS": "1", "MPLBACKEND": "Agg", "SDL_VIDEODRIVER": "dummy"}


def start(*args):
    """``python -m sb3_fer.cli.main ARGS`` in a subprocess, as the console script runs."""
    command = [sys.executable, "-m", "sb3_fer.cli.main", *args]
    return subprocess.Popen(command, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def finish(process, timeout=300):
    out, err = process.communicate(timeout=timeout)
    assert process.returncode == 0, err[-3000:]
    return out


def test_train_end_to_end_saves_a_reloadable_model(tmp_path):
    out = finish(
        start(
            *("train", "--algo", "sac", "--env", "Pendulum-v1", "-n", "300", "-f", str(tmp_path), "-v", "0"),
            *("--eval-freq", "150", "--eval-episodes", "2", *TINY, "beta1:0.25"),
        )
    )
    run_dir = tmp_path / "sac" / "Pendulum-v1_1"
    assert str(run_dir) in out
    model = SAC.load(run_dir / "Pendulum-v1.zip", device="cpu")
    assert model.replay_buffer_class is FERReplayBuffer
    assert model.replay_buffer_kwargs["beta1"] == 0.25  # the shortcut merged into the entry's kwargs...
    assert model.replay_buffer_kwargs["d_kl_mid"] is None  # ...which it kept
    config = yaml.safe_load((run_dir / "Pendulum-v1" / "config.yml").read_text())  # rl_zoo3's layout
    assert config["n_timesteps"] == 300 and config["replay_buffer_class"] == "fer"
    assert config["replay_buffer_kwargs"] == "dict(beta1=0.25, d_kl_mid=None)"
    assert parse_hyperparams(config).policy == "MlpPolicy"  # the saved entry loads back
    assert np.load(run_dir / "evaluations.npz")["timesteps"].tolist() == [150, 300]
    with open(run_dir / "evaluations.csv") as stream:
        rows = list(csv.DictReader(stream))
    assert [int(row["timesteps"]) for row in rows] == [150, 300]
    assert yaml.safe_load((run_dir / "Pendulum-v1" / "args.yml").read_text())["algo"] == "sac"


def test_train_other_buffer_and_buffer_kwargs_override(tmp_path):
    # td3.yml's entry says fer with beta1: switching to per must drop it (PER has no beta1).
    args = ["train", "--algo", "td3", "--env", "Pendulum-v1", "-n", "150", "-f", str(tmp_path), "--buffer", "per"]
    args += [*TINY, "replay_buffer_kwargs:dict(alpha=0.5)", "--eval-freq", "0", "--no-progress-bar", "-v", "0"]
    assert main(args) == 0
    assert main(args) == 0  # a second run gets the next number, as in rl_zoo3
    model = TD3.load(tmp_path / "td3" / "Pendulum-v1_2" / "Pendulum-v1.zip", device="cpu")
    assert model.replay_buffer_class is PERReplayBuffer
    assert model.replay_buffer_kwargs == {"alpha": 0.5}


def test_resolve_config_buffer_kwargs_rules():
    entry_kwargs = parse_hyperparams(load_hyperparams("sac", "Pendulum-v1")).buffer_kwargs
    assert entry_kwargs == {"beta1": pytest.approx(1 / 3), "d_kl_mid": None}
    assert resolve_config("sac", "Pendulum-v1", params=["beta1:0.2"]).buffer_kwargs == {"beta1": 0.2, "d_kl_mid": None}
    replaced = resolve_config("sac", "Pendulum-v1", params=["replay_buffer_kwargs:dict(beta1=0.2)"])
    assert replaced.buffer_kwargs == {"beta1": 0.2}
    assert resolve_config("sac", "Pendulum-v1", buffer="uniform").buffer_kwargs == {}
    per = resolve_config("sac", "Pendulum-v1", buffer="per", params=["alpha:0.7"])
    assert (per.buffer, per.buffer_kwargs) == ("per", {"alpha": 0.7})
    assert resolve_config("sac", "Pendulum-v1", params=["learning_rate:1e-4"]).model_kwargs["learning_rate"] == 1e-4


def trial_params(storage, study_name):
    study = optuna.load_study(study_name=study_name, storage=storage)
    return [trial.params for trial in study.trials if trial.state.is_finished()]


def test_tune_writes_a_study_and_a_best_entry(tmp_path):
    # With an eq. 18 term (kl_coef > 0; the default entry has none) d_kl_max is searched too.
    assert main([*TUNE, "--n-trials", "2", "-f", str(tmp_path), "-v", "0", *TINY, "kl_coef:1.0"]) == 0
    params = trial_params(f"sqlite:///{tmp_path / 'optuna.db'}", "sac-Pendulum-v1-fer")
    assert len(params) == 2 and all(set(p) == {"beta1", "d_kl_max"} for p in params)
    study = optuna.load_study(study_name="sac-Pendulum-v1-fer", storage=f"sqlite:///{tmp_path / 'optuna.db'}")
    assert all(trial.distributions == search_space("sac", kl_term=True) for trial in study.trials)  # the library's
    assert all(0.05 <= p["beta1"] <= 1 and 0.5 <= p["d_kl_max"] <= 50 for p in params)
    best_file = tmp_path / "best_sac_Pendulum-v1.yml"
    best = yaml.safe_load(best_file.read_text())["Pendulum-v1"]
    assert best["replay_buffer_class"] == "fer" and best["replay_buffer_kwargs"].startswith("dict(beta1=")
    assert best["n_timesteps"] == 20000  # the file's budget, not the tuning one
    config = parse_hyperparams(load_hyperparams("sac", "Pendulum-v1", conf=best_file))
    assert {"beta1": config.buffer_kwargs["beta1"], "d_kl_max": config.model_kwargs["d_kl_max"]} in params
    assert (tmp_path / "trials_sac_Pendulum-v1.csv").is_file()


def test_tune_td3_samples_beta1_only_into_a_journal_file(tmp_path):
    journal = tmp_path / "study.log"
    args = [*TUNE, "--n-trials", "1", "-f", str(tmp_path), "--storage", str(journal), "-v", "0", *TINY]
    args[2] = "td3"
    assert main(args) == 0
    from optuna.storages.journal import JournalFileBackend, JournalStorage

    assert trial_params(JournalStorage(JournalFileBackend(str(journal))), "td3-Pendulum-v1-fer")[0].keys() == {"beta1"}


def test_tune_samples_beta1_from_the_range_it_is_given(tmp_path):
    journal = tmp_path / "study.log"
    args = [*TUNE, "--n-trials", "3", "-f", str(tmp_path), "--storage", str(journal), "-v", "0", *TINY]
    args[2] = "td3"
    assert main([*args, "--sampler", "random", "--beta1-range", "1.5", "3"]) == 0
    from optuna.storages.journal import JournalFileBackend, JournalStorage

    study = optuna.load_study(
        study_name="td3-Pendulum-v1-fer", storage=JournalStorage(JournalFileBackend(str(journal)))
    )
    assert {str(trial.distributions["beta1"]) for trial in study.trials} == {
        str(optuna.distributions.FloatDistribution(1.5, 3.0, log=True))
    }
    assert all(1.5 <= trial.params["beta1"] <= 3.0 for trial in study.trials)


def test_search_space_refuses_a_bad_beta1_range():
    for bad in ((0.0, 1.0), (1.0, 1.0), (2.0, 1.0), (0.1, float("inf")), (0.1,)):
        with pytest.raises(ValueError, match="beta1_range must be"):
            search_space("td3", beta1_range=bad)


def tune_study(log_folder, name="sac-Pendulum-v1-fer"):
    return optuna.load_study(study_name=name, storage=f"sqlite:///{log_folder / 'optuna.db'}")


def test_tune_refuses_to_join_a_study_of_other_settings_and_reports_what_trials_ran(tmp_path, capsys):
    tune = [*TUNE, "--n-trials", "1", "-f", str(tmp_path), "-v", "0", "--sampler", "random", *TINY]
    assert main([*tune, "learning_rate:3e-4"]) == 0
    recorded = tune_study(tmp_path).user_attrs[SETTINGS_ATTR]
    assert recorded["n_timesteps"] == 300 and recorded["hyperparameters"]["learning_rate"] == 3e-4
    assert list(recorded["search_space"]) == ["beta1"]
    capsys.readouterr()
    at = tune.index("-n") + 1
    longer = [*tune[:at], "400", *tune[at + 1 :]]  # -n 400, and the entry's learning_rate (1e-3)
    refused = [
        (longer, ["hyperparameters.learning_rate (0.0003 there, 0.001 now)", "n_timesteps (300 there, 400 now)"]),
        ([*tune, "learning_rate:3e-4", "--eval-episodes", "2"], ["eval_episodes (1 there, 2 now)"]),
        ([*tune, "learning_rate:3e-4", "--n-envs", "2"], ["hyperparameters.n_envs (1 there, 2 now)"]),
        ([*tune, "learning_rate:3e-4", "--tune-algo-params"], ["search_space.tau ('<unset>' there, 'Categorical"]),
        ([*tune, "learning_rate:3e-4", "--beta1-range", "0.1", "3"], ["search_space.beta1", "high=3.0"]),
    ]
    for argv, named in refused:
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert "\n" not in err and err.startswith("sb3-fer tune: error: study 'sac-Pendulum-v1-fer' was made with")
        assert all(difference in err for difference in named), err
    assert len(tune_study(tmp_path).trials) == 1  # none of them ran a trial
    # The same settings join, whatever the worker's own --seed, sampler and pruner.
    assert main([*tune, "learning_rate:3e-4", "--seed", "7", "--sampler", "tpe", "--pruner", "none"]) == 0
    trials = tune_study(tmp_path).trials
    assert [trial.user_attrs[SEED_ATTR] for trial in trials] == [0, 7]
    assert len({trial.user_attrs[DIGEST_ATTR] for trial in trials}) == 1
    text = (tmp_path / "best_sac_Pendulum-v1.yml").read_text()
    assert "after 300 steps" in text.splitlines()[0]
    assert yaml.safe_load(text)["Pendulum-v1"]["learning_rate"] == 3e-4


def test_tune_refuses_a_study_with_trials_but_no_recorded_settings(tmp_path, capsys):
    study = optuna.create_study(
        study_name="sac-Pendulum-v1-fer", storage=f"sqlite:///{tmp_path / 'optuna.db'}", direction="maximize"
    )
    distribution = optuna.distributions.FloatDistribution(0.05, 1.0, log=True)
    study.add_trial(optuna.trial.create_trial(params={"beta1": 0.3}, distributions={"beta1": distribution}, value=1))
    assert main([*TUNE, "--n-trials", "1", "-f", str(tmp_path), "-v", "0", *TINY]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "has 1 trials but records no settings" in err
    assert len(tune_study(tmp_path).trials) == 1


@pytest.mark.parametrize(
    ("params", "named"),
    [
        (["replay_buffer_class:per"], "replay_buffer_class:per"),  # the study searches FER's beta1
        # resolve_config takes it, SB3 does not (kl_coef: d_kl_max is left to search, beta1 being given).
        (["replay_buffer_kwargs:dict(foo=1)", "kl_coef:1.0"], "'foo'"),
        (["policy_kwargs:dict(no_such=1)"], "'no_such'"),
    ],
)
def test_tune_refuses_bad_params_before_any_trial(tmp_path, capsys, params, named):
    assert main([*TUNE, "--n-trials", "1", "-f", str(tmp_path), "-v", "0", *TINY, *params]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and err.startswith("sb3-fer tune: error:") and named in err, err
    database = tmp_path / "optuna.db"
    storage = f"sqlite:///{database}"
    assert not database.exists() or all(summary.n_trials == 0 for summary in optuna.get_all_study_summaries(storage))


def test_pruner_stops_a_trial_through_the_evaluation_callback():
    base = resolve_config("sac", "Pendulum-v1", buffer="fer", params=[*TINY[1:], "kl_coef:1.0"], n_timesteps=300)
    settings = TuneSettings("sac", "Pendulum-v1", base, search_space("sac", True), n_evaluations=3, eval_episodes=1)
    study = optuna.create_study(direction="maximize", pruner=optuna.pruners.ThresholdPruner(lower=1e9))
    study.optimize(make_objective(settings, seed=0, device="cpu"), n_trials=1)
    trial = study.trials[0]
    assert trial.state == optuna.trial.TrialState.PRUNED
    assert list(trial.intermediate_values) == [100]  # stopped at the first evaluation
    assert {"beta1", "d_kl_max", "learning_rate", "batch_size", "tau", "gamma"} == set(trial.params)
    assert trial.user_attrs == {SEED_ATTR: 0, DIGEST_ATTR: settings.digest()}


def test_the_last_evaluation_is_reported_but_never_pruned():
    # A pruner that would stop the trial only at the run's last evaluation (step 300): the trial's
    # cost is spent by then, so it completes with that evaluation as its value.
    base = resolve_config("sac", "Pendulum-v1", buffer="fer", params=[*TINY[1:], "kl_coef:1.0"], n_timesteps=300)
    settings = TuneSettings("sac", "Pendulum-v1", base, search_space("sac", True), n_evaluations=3, eval_episodes=1)
    pruner = optuna.pruners.ThresholdPruner(lower=1e9, n_warmup_steps=250)
    study = optuna.create_study(direction="maximize", pruner=pruner)
    study.optimize(make_objective(settings, seed=0, device="cpu"), n_trials=1)
    trial = study.trials[0]
    assert trial.state == optuna.trial.TrialState.COMPLETE
    assert list(trial.intermediate_values) == [100, 200, 300]
    assert trial.value == trial.intermediate_values[300]


def two_workers(storage_args, log_folder, study_name):
    """Two ``tune`` processes started together on one storage, 2 trials each."""
    common = [*TUNE, "--n-trials", "2", "-f", str(log_folder), "--study-name", study_name, *storage_args, *TINY]
    workers = [start(*common, "--seed", str(seed)) for seed in (1, 2)]
    for worker in workers:
        finish(worker)


def test_two_tune_workers_share_one_sqlite_study(tmp_path):
    two_workers([], tmp_path, "shared")
    params = trial_params(f"sqlite:///{tmp_path / 'optuna.db'}", "shared")
    assert len(params) == 4


@pytest.mark.skipif(
    not os.environ.get("SB3_FER_POSTGRES_URL"),
    reason="SB3_FER_POSTGRES_URL is unset (.ci/run starts PostgreSQL on 127.0.0.1 and sets it)",
)
def test_two_tune_workers_share_one_postgresql_study(tmp_path):
    url, name = os.environ["SB3_FER_POSTGRES_URL"], f"test-{uuid.uuid4().hex[:12]}"
    try:
        two_workers(["--storage", url], tmp_path, name)
        assert len(trial_params(url, name)) == 4
    finally:
        optuna.delete_study(study_name=name, storage=url)


TRAIN = ["train", "--algo", "sac", "--env", "Pendulum-v1", "--no-progress-bar"]


@pytest.mark.parametrize(
    ("args", "named"),
    [
        (["train", "--algo", "sac", "--env", "NoSuchEnv-v0"], "NoSuchEnv-v0"),
        (["train", "--algo", "sac", "--env", "CartPole-v1"], "CartPole-v1"),  # registered, but no entry
        ([*TRAIN, "--buffer", "fifo"], "fifo"),
        ([*TRAIN, "-params", "learning_starts"], "learning_starts"),
        ([*TRAIN, "-params", "no_such_param:1"], "no_such_param"),
        ([*TRAIN, "-params", "policy_kwargs:dict(net_arch=["], "policy_kwargs"),
        ([*TRAIN, "-params", "beta1:0"], "beta1"),
        ([*TRAIN, "-params", "replay_buffer_kwargs:dict(beta1=-1)"], "beta1"),
        ([*TRAIN, "-conf", "missing.yml"], "missing.yml"),
        ([*TRAIN, "-conf", "no_such_module"], "no_such_module"),
        ([*TRAIN, "-n", "0"], "--n-timesteps"),
        ([*TUNE, "--n-trials", "1", "--storage", "not-a-url", *TINY], "not-a-url"),
        ([*TUNE, "--n-trials", "0"], "--n-trials"),
        (
            [*TUNE, "--n-trials", "1", "--beta1-range", "0", "3"],
            "--beta1-range must be LOW HIGH with 0 < LOW < HIGH, got 0 3",
        ),
        ([*TUNE, "--n-trials", "1", "--beta1-range", "2", "1"], "got 2 1"),
        ([*TUNE, "--n-trials", "1", "--beta1-range", "0.1", "nan"], "got 0.1 nan"),
    ],
)
def test_user_errors_are_one_line_naming_the_value(args, named, capsys, tmp_path):
    assert main([*args, "-f", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and named in err[0] and err[0].startswith(f"sb3-fer {args[0]}: error:"), err


@pytest.mark.parametrize("algo", ["foo", "ppo"])
def test_unknown_algo_is_refused_by_argparse(algo, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["train", "--algo", algo, "--env", "Pendulum-v1"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert repr(algo) in err[-1] and "Traceback" not in "\n".join(err)


def test_study_trials_finishes_a_study_whose_worker_was_killed(tmp_path, monkeypatch, capsys):
    from sb3_fer.tuning import storage as tune_storage

    monkeypatch.setattr(tune_storage, "HEARTBEAT_INTERVAL", 1)
    monkeypatch.setattr(tune_storage, "GRACE_PERIOD", 1)
    tune = [*TUNE, "--n-trials", "5", "-f", str(tmp_path), "-v", "0", "--sampler", "random", *TINY]
    assert main([*tune, "--study-trials", "2"]) == 0
    assert "0 of its 2 trials finished" in capsys.readouterr().out
    study = tune_study(tmp_path)
    assert len(study.trials) == 2  # --study-trials 2 stopped the worker before its --n-trials 5
    # A worker killed mid-trial leaves it running, with a heartbeat that then stops.
    storage = tune_storage.open_storage(f"sqlite:///{tmp_path / 'optuna.db'}")
    study = optuna.load_study(study_name="sac-Pendulum-v1-fer", storage=storage)
    with pytest.warns(UserWarning, match="Heartbeat of storage"):  # Optuna's: ask() is not optimize()
        killed = study.ask()
    storage.record_heartbeat(killed._trial_id)
    import time

    time.sleep(2.5)  # past the grace period
    finished = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)
    assert main([*tune, "--study-trials", "3"]) == 0
    assert "2 of its 3 trials finished" in capsys.readouterr().out
    states = [trial.state for trial in tune_study(tmp_path).trials]
    assert states.count(optuna.trial.TrialState.FAIL) == 1  # the killed one, marked failed by the heartbeat
    assert sum(state in finished for state in states) == 3
    assert main([*tune, "--study-trials", "2"]) == 0  # already 3 >= 2 finished: nothing runs
    assert "3 of its 2 trials finished" in capsys.readouterr().out
    assert len(tune_study(tmp_path).trials) == 4
    assert main([*TUNE, "--n-trials", "1", "--study-trials", "0", "-f", str(tmp_path)]) == 2
    assert "--study-trials must be positive, got 0" in capsys.readouterr().err
