"""DQN hyperparameters for rl-baselines3-zoo: ``python -m rl_zoo3.train --algo dqn -conf sb3_fer.zoo.dqn``.

Same content as ``hyperparams/dqn.yml``, converted by ``sb3_fer.zoo.rl_zoo.rl_zoo_entry``.
"""

from sb3_fer.zoo.rl_zoo import rl_zoo_hyperparams

hyperparams = rl_zoo_hyperparams("dqn")
