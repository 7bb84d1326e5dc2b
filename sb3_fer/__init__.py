"""sb3-fer: Focused Experience Replay (Kong, Nahrendra, Paek, IEEE Access 2021) for Stable-Baselines3."""

from sb3_fer.buffers import (
    FERDictReplayBuffer,
    FERReplayBuffer,
    buffer_names,
    get_buffer_class,
    register_buffer,
)

__version__ = "0.1.0"

__all__ = [
    "FERDictReplayBuffer",
    "FERReplayBuffer",
    "__version__",
    "buffer_names",
    "get_buffer_class",
    "register_buffer",
]
