"""TD3 hyperparameters for rl-baselines3-zoo: ``python -m rl_zoo3.train --algo td3 -conf sb3_fer.zoo.td3``.

Same content as ``hyperparams/td3.yml``, converted by ``sb3_fer.zoo.rl_zoo.rl_zoo_entry`` (see there
for what rl_zoo3 runs do not get).
"""

from sb3_fer.zoo.rl_zoo import rl_zoo_hyperparams

hyperparams = rl_zoo_hyperparams("td3")
