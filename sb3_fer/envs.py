"""Environment registration: highway-env and ale-py (Atari) register their ids only when imported."""

from __future__ import annotations

import gymnasium as gym

# Ids that highway-env provides (racetrack-v0, highway-v0, ...), imported lazily: pygame is heavy.
_HIGHWAY_SUFFIXES = ("racetrack", "highway", "merge", "roundabout", "parking", "intersection", "two-way", "u-turn")


def ensure_registered(env_id: str) -> None:
    """Import the package that registers ``env_id`` if gymnasium does not know it yet.

    Raises
    ------
    ValueError
        If the id is still unknown, naming it.
    """
    if env_id in gym.registry:
        return
    if env_id.split("-")[0].startswith(_HIGHWAY_SUFFIXES):
        import highway_env  # noqa: F401  (registers its environments)

        gym.register_envs(highway_env)
    if env_id.startswith("ALE/") or "NoFrameskip" in env_id:
        import ale_py  # the wheel ships the ROMs: nothing is downloaded

        gym.register_envs(ale_py)
    if env_id not in gym.registry:
        raise ValueError(f"unknown env id {env_id!r} (not registered with gymnasium)")
