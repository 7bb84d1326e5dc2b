"""The package's hyperparameter files as rl-baselines3-zoo reads a ``-conf`` Python module.

rl_zoo3 ``eval``s string values in its own namespace, where ``"fer"`` means nothing, and it builds
stock SB3 algorithms, whose constructors reject sb3-fer's own keys. So the modules
``sb3_fer.zoo.sac``/``td3``/``ddpg`` expose the YAML content with real objects instead of strings and
without ``SB3_FER_ONLY_KEYS``: rl_zoo3 runs get FER sampling (and eq. 17's window is inert, since
stock SB3 reports no KL), but not the KL-distance term of eq. 18.
"""

from __future__ import annotations

from typing import Any

from sb3_fer.buffers import get_buffer_class
from sb3_fer.zoo.hyperparams import SB3_FER_ONLY_KEYS, _evaluate, load_entries


def rl_zoo_entry(entry: dict[str, Any]) -> dict[str, Any]:
    """One YAML entry as rl_zoo3 needs it: buffer name -> class, kwargs strings -> dicts, no sb3-fer keys."""
    converted = {key: value for key, value in entry.items() if key not in SB3_FER_ONLY_KEYS}
    for key in ("policy_kwargs", "replay_buffer_kwargs"):
        if key in converted:
            converted[key] = _evaluate(converted[key], key)
    if isinstance(converted.get("replay_buffer_class"), str):
        converted["replay_buffer_class"] = get_buffer_class(converted["replay_buffer_class"])
    return converted


def rl_zoo_hyperparams(algo: str) -> dict[str, dict[str, Any]]:
    """All entries of ``hyperparams/<algo>.yml`` converted by ``rl_zoo_entry``, keyed by env id."""
    return {env_id: rl_zoo_entry(entry) for env_id, entry in load_entries(algo).items()}
