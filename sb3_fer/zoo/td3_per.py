"""TD3 with PER for rl-baselines3-zoo: ``python -m rl_zoo3.train --algo td3 -conf sb3_fer.zoo.td3_per``."""

from sb3_fer.zoo.rl_zoo import rl_zoo_hyperparams

hyperparams = rl_zoo_hyperparams("td3", "per")
