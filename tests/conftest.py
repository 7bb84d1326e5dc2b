import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
import torch as th  # noqa: E402

th.set_num_threads(1)


@pytest.fixture
def counter_spaces():
    """Box spaces for buffers whose observation is the insertion counter (to recover ages)."""
    from gymnasium import spaces

    obs_space = spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float64)
    act_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
    return obs_space, act_space
