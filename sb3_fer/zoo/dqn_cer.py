"""DQN with CER for rl-baselines3-zoo: ``python -m rl_zoo3.train --algo dqn -conf sb3_fer.zoo.dqn_cer``."""

from sb3_fer.zoo.rl_zoo import rl_zoo_hyperparams

hyperparams = rl_zoo_hyperparams("dqn", "cer")
