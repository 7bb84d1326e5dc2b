"""What the PER-aware algorithms share: detecting a prioritized buffer, IS-weighted TD loss, beta annealing.

docs/algorithm.md section 7: the critic loss is weighted per sample by the IS weights, priorities are updated with
the mean over critics of ``|Q_i(s, a) - y|``, and ``beta`` anneals linearly from ``beta0`` to 1.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import torch as th
import torch.nn.functional as F


def is_prioritized(buffer: Any) -> bool:
    """Whether ``buffer`` takes TD errors back (``update_priorities``) and returns IS ``weights``."""
    return callable(getattr(buffer, "update_priorities", None))


def anneal_beta(buffer: Any, progress_remaining: float) -> None:
    """Set ``buffer.beta`` linearly from ``buffer.beta0`` (start of training) to 1 (end)."""
    buffer.beta = buffer.beta0 + (1.0 - buffer.beta0) * (1.0 - progress_remaining)


def weighted_critic_loss(
    current_q_values: Sequence[th.Tensor], target_q_values: th.Tensor, weights: th.Tensor, loss: str = "mse"
) -> tuple[th.Tensor, th.Tensor]:
    """IS-weighted TD loss summed over critics, and the new priorities' TD errors.

    Parameters
    ----------
    current_q_values : sequence of th.Tensor
        One ``(batch, 1)`` tensor per critic.
    target_q_values : th.Tensor
        Shape ``(batch, 1)``.
    weights : th.Tensor
        Shape ``(batch, 1)``: importance-sampling weights.
    loss : {"mse", "huber"}
        Per-sample loss: squared TD error (SAC, TD3, DDPG) or SB3's ``smooth_l1_loss`` (DQN).

    Returns
    -------
    loss : th.Tensor
        Scalar, ``sum_i mean(w * l(Q_i - y))`` (SB3's ``sum_i mse(Q_i, y)`` when all ``w = 1``).
    td_errors : th.Tensor
        Shape ``(batch,)``, detached: ``mean_i |Q_i - y|``.
    """
    td_errors = th.cat([current_q - target_q_values for current_q in current_q_values], dim=1)
    if loss == "huber":
        per_sample = th.cat([F.smooth_l1_loss(q, target_q_values, reduction="none") for q in current_q_values], dim=1)
    else:
        per_sample = td_errors.square()
    total = (weights * per_sample).mean(dim=0).sum()
    return total, td_errors.detach().abs().mean(dim=1)
