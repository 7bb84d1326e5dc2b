"""Algorithms: stock SB3 SAC/TD3/DDPG/DQN that also know FER's KL term, PER's priorities and n-step buffers."""

from sb3_fer.algorithms.ddpg import DDPG
from sb3_fer.algorithms.dqn import DQN
from sb3_fer.algorithms.sac import SAC
from sb3_fer.algorithms.td3 import TD3

ALGOS = {"sac": SAC, "td3": TD3, "ddpg": DDPG, "dqn": DQN}

__all__ = ["ALGOS", "DDPG", "DQN", "SAC", "TD3"]
