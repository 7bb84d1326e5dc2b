"""DDPG with ERE for rl-baselines3-zoo: ``python -m rl_zoo3.train --algo ddpg -conf sb3_fer.zoo.ddpg_ere``."""

from sb3_fer.zoo.rl_zoo import rl_zoo_hyperparams

hyperparams = rl_zoo_hyperparams("ddpg", "ere")
