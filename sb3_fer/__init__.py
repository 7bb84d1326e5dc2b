"""sb3-fer: Focused Experience Replay (Kong, Nahrendra, Paek, IEEE Access 2021) for Stable-Baselines3.

The names below are imported on first use (PEP 562 ``__getattr__``): ``import sb3_fer``, which the
``sb3-fer`` command line and rl_zoo3's ``--gym-packages sb3_fer`` do, then costs no torch import
(seconds). The buffer registry needs nothing from here: every way to it (``get_buffer_class``, a
buffer class, ``sb3_fer.buffers.registry``) imports ``sb3_fer.buffers``, which registers the
package's buffers before anything can look one up.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.3.0"

if TYPE_CHECKING:
    from sb3_fer.algorithms import DDPG, DQN, SAC, TD3
    from sb3_fer.buffers import (
        CERReplayBuffer,
        CUERReplayBuffer,
        EREReplayBuffer,
        FERDictReplayBuffer,
        FERReplayBuffer,
        LAPReplayBuffer,
        PERReplayBuffer,
        TruncatedGeometricReplayBuffer,
        buffer_names,
        get_buffer_class,
        register_buffer,
    )

__all__ = [
    "DDPG",
    "DQN",
    "SAC",
    "TD3",
    "CERReplayBuffer",
    "CUERReplayBuffer",
    "EREReplayBuffer",
    "FERDictReplayBuffer",
    "FERReplayBuffer",
    "LAPReplayBuffer",
    "PERReplayBuffer",
    "TruncatedGeometricReplayBuffer",
    "__version__",
    "buffer_names",
    "get_buffer_class",
    "register_buffer",
]

_ALGORITHMS = ("DDPG", "DQN", "SAC", "TD3")
# The subpackages an eager ``import sb3_fer`` used to leave as attributes (``sb3_fer.buffers.X``).
_SUBPACKAGES = ("algorithms", "buffers")


def __getattr__(name: str) -> Any:
    if name in _SUBPACKAGES:
        return importlib.import_module(f"{__name__}.{name}")
    if name not in __all__:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    module = "algorithms" if name in _ALGORITHMS else "buffers"
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value  # later lookups no longer reach __getattr__
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__, *_SUBPACKAGES})
