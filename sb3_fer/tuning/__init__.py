"""Optuna tuning of FER's ``beta1`` (and SAC-FER's ``d_kl_max``): the library side of ``sb3-fer tune``.

As rl_zoo3's ``hyperparams_opt.py`` and ``TrialEvalCallback`` are for ``train.py -optimize``:
``space`` defines the search space once (Optuna distributions) and applies a trial's values to an
entry, ``objective`` trains and evaluates a trial with pruning, ``storage`` opens the database the
workers share, and ``study`` opens a study in it, records its settings in it and refuses to mix
trials of other settings into it. The command line only parses its arguments and reports.

The names below are imported on first use, so that ``import sb3_fer.tuning`` pulls in neither Optuna
nor Stable-Baselines3.
"""

from __future__ import annotations

import importlib
from typing import Any

_NAMES = {
    "BETA1_RANGE": "space",
    "D_KL_MAX_RANGE": "space",
    "apply_params": "space",
    "fixed_keys": "space",
    "has_kl_term": "space",
    "sample_params": "space",
    "search_space": "space",
    "TrialEvalCallback": "objective",
    "check_trials_can_start": "objective",
    "make_objective": "objective",
    "DIGEST_ATTR": "study",
    "SEED_ATTR": "study",
    "SETTINGS_ATTR": "study",
    "TuneSettings": "study",
    "best_entry": "study",
    "best_trial": "study",
    "make_pruner": "study",
    "make_sampler": "study",
    "open_storage": "storage",
    "open_study": "study",
    "settings_differences": "study",
    "tune_settings": "study",
}

__all__ = sorted(_NAMES)


def __getattr__(name: str) -> Any:
    if name in _NAMES:
        return getattr(importlib.import_module(f"sb3_fer.tuning.{_NAMES[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
