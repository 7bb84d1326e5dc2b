"""rl_zoo3 itself trains with every buffer through the ``-conf sb3_fer.zoo.<algo>[_<buffer>]`` modules."""

import os
import subprocess
import sys

import pytest
from stable_baselines3 import SAC

from sb3_fer import EREReplayBuffer, FERReplayBuffer, PERReplayBuffer

ENV = {**os.environ, "OMP_NUM_THREADS": "1", "MPLBACKEND": "Agg", "SDL_VIDEODRIVER": "dummy"}


@pytest.mark.parametrize(
    ("module", "buffer_class"),
    [
        ("sb3_fer.zoo.sac", FERReplayBuffer),
        ("sb3_fer.zoo.sac_per", PERReplayBuffer),
        ("sb3_fer.zoo.sac_ere", EREReplayBuffer),
    ],
)
def test_rl_zoo3_trains_with_the_buffer_module(tmp_path, module, buffer_class):
    command = [sys.executable, "-m", "rl_zoo3.train", "--algo", "sac", "--env", "Pendulum-v1", "-conf", module]
    command += ["-n", "200", "-f", str(tmp_path), "--eval-freq", "-1", "--seed", "0", "--gym-packages", "sb3_fer"]
    command += ["-params", "learning_starts:100", "batch_size:32", "policy_kwargs:dict(net_arch=[16])"]
    done = subprocess.run(command, env=ENV, capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    model = SAC.load(tmp_path / "sac" / "Pendulum-v1_1" / "Pendulum-v1.zip", device="cpu")
    assert model.replay_buffer_class is buffer_class
    assert model.num_timesteps == 200
    if buffer_class is EREReplayBuffer:
        assert model.replay_buffer_kwargs == {"anneal_timesteps": 20000}  # the entry's run length
