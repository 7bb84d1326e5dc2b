"""Zoo-style configuration: hyperparameter files, their parsing, and model construction."""

from sb3_fer.zoo.hyperparams import (
    HYPERPARAMS_DIR,
    SB3_FER_ONLY_KEYS,
    RunConfig,
    load_entries,
    load_hyperparams,
    parse_hyperparams,
    parse_override,
)

__all__ = [
    "HYPERPARAMS_DIR",
    "SB3_FER_ONLY_KEYS",
    "RunConfig",
    "load_entries",
    "load_hyperparams",
    "parse_hyperparams",
    "parse_override",
]
