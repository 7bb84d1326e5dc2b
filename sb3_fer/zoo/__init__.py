"""Zoo-style configuration: hyperparameter files, their parsing, and model construction.

Importing it makes the ``sb3_fer.zoo.<algo>_<buffer>`` rl_zoo3 modules importable
(``sb3_fer.zoo.buffer_modules``).
"""

from sb3_fer.zoo import buffer_modules
from sb3_fer.zoo.hyperparams import (
    HYPERPARAMS_DIR,
    SB3_FER_ONLY_KEYS,
    RunConfig,
    load_entries,
    load_hyperparams,
    parse_hyperparams,
    parse_override,
)

buffer_modules.install()

__all__ = [
    "HYPERPARAMS_DIR",
    "SB3_FER_ONLY_KEYS",
    "RunConfig",
    "load_entries",
    "load_hyperparams",
    "parse_hyperparams",
    "parse_override",
]
