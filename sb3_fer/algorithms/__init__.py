"""Algorithms: stock SB3 SAC/TD3/DDPG that also know FER's KL term and PER's priorities."""

from sb3_fer.algorithms.ddpg import DDPG
from sb3_fer.algorithms.sac import SAC
from sb3_fer.algorithms.td3 import TD3

ALGOS = {"sac": SAC, "td3": TD3, "ddpg": DDPG}

__all__ = ["ALGOS", "DDPG", "SAC", "TD3"]
