"""Buffers pickled by sb3-fer 0.2.0 (commit fb5ec0b, before PER's storage moved into SumTreeReplayBuffer)
load, sample the same batches and keep working: checkpoints and saved replay buffers pickle them whole.

tests/data/buffers-0.2.0-fb5ec0b.pkl holds a PERReplayBuffer (n_envs=2, wrapped, priorities updated)
and a FERReplayBuffer (d_kl_mid set); the .json beside it, the batches 0.2.0 drew from them next.
"""

import json
import pickle
import warnings
from pathlib import Path

import numpy as np

DATA = Path(__file__).parent / "data"


def test_buffers_pickled_by_0_2_0_sample_what_they_sampled_then():
    with open(DATA / "buffers-0.2.0-fb5ec0b.pkl", "rb") as stream:
        buffers = pickle.load(stream)
    expected = json.loads((DATA / "buffers-0.2.0-fb5ec0b.json").read_text())
    per, fer = buffers["per"], buffers["fer"]
    np.random.seed(2)
    batch = per.sample(8)
    assert batch.ids.tolist() == expected["per_indices"]
    assert batch.weights.numpy().ravel().tolist() == expected["per_weights"]
    assert batch.observations.numpy().ravel().tolist() == expected["per_obs"]
    np.random.seed(3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # d_kl_mid without a KL reporter: warned, as it should be
        assert fer.sample(8).observations.numpy().ravel().tolist() == expected["fer_obs"]
    per.update_priorities(batch.ids, np.arange(8.0))  # ids of 0.2.0 are still understood
    row = np.zeros((2, 2), dtype=np.float32)
    per.add(row, row, np.zeros((2, 1), dtype=np.float32), np.zeros(2), np.zeros(2), [{}, {}])
    assert per.tree.get(np.array([per.pos * 2 - 2]))[0] == per.max_priority
