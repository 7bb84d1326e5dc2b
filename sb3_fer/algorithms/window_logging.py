"""TensorBoard scalars of the FER window, recorded by every algorithm in the package after ``train()``."""

from __future__ import annotations

from typing import Any

from stable_baselines3.common.logger import Logger

from sb3_fer.buffers.fer import FERDictReplayBuffer, FERReplayBuffer
from sb3_fer.buffers.rows import n_valid_rows


def record_window(logger: Logger, buffer: Any) -> None:
    """Record ``fer/sigma``, ``fer/sigma_over_n`` (the effective ``beta1``) and ``fer/beta2`` for a FER buffer."""
    if isinstance(buffer, (FERReplayBuffer, FERDictReplayBuffer)):
        sigma = buffer.sigma
        logger.record("fer/sigma", sigma)
        logger.record("fer/sigma_over_n", sigma / max(n_valid_rows(buffer), 1))
        logger.record("fer/beta2", buffer.beta2)
