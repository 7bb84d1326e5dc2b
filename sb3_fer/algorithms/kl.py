"""Closed-form KL divergence between the diagonal Gaussians of SAC actors (docs/algorithm.md section 5)."""

from __future__ import annotations

import torch as th


def diagonal_gaussian_kl(
    mean: th.Tensor, log_std: th.Tensor, other_mean: th.Tensor, other_log_std: th.Tensor
) -> th.Tensor:
    """``KL(N(mean, exp(log_std)^2) || N(other_mean, exp(other_log_std)^2))`` summed over action dims.

    Taken before SAC's tanh squash: tanh is a bijection, so this equals the KL of the squashed policies.

    Parameters
    ----------
    mean, log_std : th.Tensor
        Shape ``(batch, action_dim)``: the current policy.
    other_mean, other_log_std : th.Tensor
        Shape ``(batch, action_dim)``: the policy that collected each transition.

    Returns
    -------
    th.Tensor
        Shape ``(batch,)``, non-negative.
    """
    variance_ratio = th.exp(2.0 * (log_std - other_log_std))
    scaled_mean_gap = (mean - other_mean) * th.exp(-other_log_std)
    per_dim = 0.5 * (variance_ratio + scaled_mean_gap.square() - 1.0) - (log_std - other_log_std)
    return per_dim.sum(dim=-1)


def mean_shift_kl(mean: th.Tensor, other_mean: th.Tensor, other_log_std: th.Tensor) -> th.Tensor:
    """The mean part of the KL: ``KL(N(mean, other_std^2) || N(other_mean, other_std^2))`` summed over dims.

    ``0.5 * sum(((mean - other_mean) / other_std) ** 2)``: how far the current mean moved, in units of
    the old policy's standard deviation. Unlike the full KL it cannot be raised by shrinking the current
    standard deviation. Shapes ``(batch, action_dim)`` in, ``(batch,)`` out.
    """
    return 0.5 * ((mean - other_mean) * th.exp(-other_log_std)).square().sum(dim=-1)


def kl_distance_term(kl: th.Tensor, kl_coef: float, d_kl_max: float) -> th.Tensor:
    """The per-sample reward for policy distance in eq. 18: ``kl_coef * min(KL, D_max)``.

    Clamped per sample before any averaging, so a sample already past ``d_kl_max`` contributes no
    gradient. Shape ``(batch,)`` in, ``(batch, 1)`` out (to line up with SAC's per-sample loss).
    """
    return kl_coef * th.clamp(kl, max=d_kl_max).reshape(-1, 1)
