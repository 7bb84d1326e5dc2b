"""TensorBoard scalars of the FER window, recorded by every algorithm in the package after ``train()``."""

from __future__ import annotations

from typing import Any

from stable_baselines3.common.logger import Logger

from sb3_fer.buffers.fer import FERDictReplayBuffer, FERReplayBuffer


def record_window(logger: Logger, buffer: Any) -> None:
    """Record ``fer/sigma`` and ``fer/beta2`` when ``buffer`` is a FER buffer."""
    if isinstance(buffer, (FERReplayBuffer, FERDictReplayBuffer)):
        logger.record("fer/sigma", buffer.sigma)
        logger.record("fer/beta2", buffer.beta2)
