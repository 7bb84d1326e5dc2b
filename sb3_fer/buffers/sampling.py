"""One ``sample()`` for the package's array buffers: a buffer writes only how it draws.

``DrawReplayBuffer.sample`` checks ``batch_size``, refuses an empty buffer, asks the subclass for the
batch's flat indices (``row * n_envs + env``, ``sb3_fer.buffers.gather``), gathers them (n-step
returns included) and lets the subclass finish the batch. The hooks:

- ``_draw_ages(batch_size, n_rows, rng)``: a row sampler's law, as ages (0 = the newest of the
  ``n_rows`` valid rows). The rows are found from the ages and the env column is drawn uniformly, by
  the very draw SB3 makes (``gather.flat_indices``); ERE, CER, FER and ``tgeom`` write only this.
- ``_draw(batch_size, n_rows, rng)``: the flat indices themselves, for a sampler over transitions
  rather than rows (the sum trees of PER, LAP and CUER, whose leaves are flat indices).
- ``_batch(indices, fields)``: the returned batch from the gathered fields, by default SB3's
  ``ReplayBufferSamples``; FER adds the behaviour policy, the sum trees IS weights and ids.

What a draw changes (ERE's update counter, CUER's decay) happens inside the draw hook, so that
``sb3_fer.diagnostics.age_samplers`` simulates a registered buffer by calling its hook alone.

``rng`` is None in ``sample()``: numpy's global state, which SB3 seeds (``set_random_seed``) and draws
from, so a seeded run samples what it sampled before this hook existed. The diagnostics pass a
``numpy.random.Generator`` instead (:func:`integers` is the one draw both take).
"""

from __future__ import annotations

import sys
from pathlib import Path
from types import FrameType
from typing import Any

import numpy as np
import torch as th
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.type_aliases import ReplayBufferSamples
from stable_baselines3.common.vec_env import VecNormalize

from sb3_fer.buffers.gather import FlatGather, flat_indices, gather_transitions
from sb3_fer.buffers.rows import check_not_empty, rows_from_ages
from sb3_fer.validation import check_int

Fields = tuple[th.Tensor, th.Tensor, th.Tensor, th.Tensor, th.Tensor, "th.Tensor | None"]
"""``gather_transitions``' ``(observations, actions, next_observations, dones, rewards, discounts)``."""


def integers(high: int, size: int, rng: np.random.Generator | None) -> np.ndarray:
    """``size`` integers uniform in ``[0, high)``: numpy's global ``randint`` (SB3's draw) when ``rng`` is None."""
    return np.random.randint(0, high, size=size) if rng is None else rng.integers(0, high, size=size)


_BUFFERS_DIR = str(Path(__file__).resolve().parent)


def caller_stacklevel() -> int:
    """``warnings.warn``'s ``stacklevel`` of the first caller outside ``sb3_fer.buffers``, when called by the
    function that warns: the line that sampled (an algorithm's ``train()``), whichever hooks lie between."""
    level = 2  # 1: the function that warns; 2: its caller
    frame: FrameType | None = sys._getframe(2)
    while frame is not None and str(Path(frame.f_code.co_filename).resolve().parent) == _BUFFERS_DIR:
        level, frame = level + 1, frame.f_back
    return level


class DrawReplayBuffer(FlatGather, ReplayBuffer):
    """SB3's ``ReplayBuffer`` whose ``sample()`` is drawn by a hook and gathered by ``sb3_fer.buffers.gather``.

    Parameters
    ----------
    *args, **kwargs
        Those of ``stable_baselines3.common.buffers.ReplayBuffer`` and ``FlatGather`` (``n_steps``, ``gamma``).
    """

    def sample(self, batch_size: int, env: VecNormalize | None = None) -> Any:
        """Draw ``batch_size`` transitions by the subclass's law and gather them.

        Parameters
        ----------
        batch_size : int
            Number of transitions, ``>= 1``.
        env : VecNormalize, optional
            Normalises observations and rewards at sample time, as in SB3.
        """
        batch_size = check_int("batch_size", batch_size, 1)
        indices = self._draw(batch_size, check_not_empty(self), None)
        return self._batch(indices, gather_transitions(self, indices, env))

    @classmethod
    def draws_ages(cls) -> bool:
        """Whether it is a row sampler (``_draw_ages``), rather than a sampler of flat indices (``_draw``)."""
        return cls._draw is DrawReplayBuffer._draw

    def _draw(self, batch_size: int, n_rows: int, rng: np.random.Generator | None) -> np.ndarray:
        """Flat indices of one batch: rows of the ages ``_draw_ages`` draws, env columns uniform."""
        return flat_indices(self, rows_from_ages(self, self._draw_ages(batch_size, n_rows, rng)))

    def _draw_ages(self, batch_size: int, n_rows: int, rng: np.random.Generator | None) -> np.ndarray:
        """``batch_size`` ages in ``[0, n_rows)``; a row sampler's one method."""
        raise NotImplementedError(f"{type(self).__name__} draws neither ages (_draw_ages) nor indices (_draw)")

    def _batch(self, indices: np.ndarray, fields: Fields) -> Any:
        """The batch ``sample()`` returns, from the drawn ``indices`` and their gathered ``fields``."""
        return ReplayBufferSamples(*fields)
