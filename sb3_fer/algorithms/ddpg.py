"""DDPG that knows prioritized buffers: SB3's DDPG is TD3 with one critic and no delay, and so is this."""

from __future__ import annotations

from stable_baselines3 import DDPG as StockDDPG

from sb3_fer.algorithms.td3 import TD3


class DDPG(TD3, StockDDPG):
    """``stable_baselines3.DDPG`` whose ``train()`` is ``sb3_fer.TD3``'s (IS-weighted with a PER buffer).

    MRO: sb3_fer.DDPG -> sb3_fer.TD3 -> stable_baselines3.DDPG -> stable_baselines3.TD3, so the
    constructor is stock DDPG's and ``train()`` falls back to stock TD3's for non-prioritized buffers.
    """
