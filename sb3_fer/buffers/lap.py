"""LAP, loss-adjusted prioritized replay (Fujimoto, Meger & Precup, NeurIPS 2020): PER's tree, LAP's rule.

Invariants (beyond ``PERReplayBuffer``'s, whose sum tree, row versions and stale-safe updates it keeps)
-----------------------------------------------------------------------------------------------------
- Priority ``p = max(|delta|, min_priority) ** alpha`` (``alpha = 0.4``, ``min_priority = 1``), as in
  the authors' code (github.com/sfujim/LAP-PAL, ``LAP_TD3.py``): the TD error is floored at
  ``min_priority`` *before* the exponent, so every priority is ``>= min_priority ** alpha``.
- A new transition gets ``max_priority``, the largest priority given so far (1.0 to begin with); it
  is never reset (LAP-PAL; TD7 resets it periodically, which is not done here).
- No importance weights: ``weights`` is all ones and ``beta`` stays 0. The correction LAP makes
  instead is in the loss: an algorithm sampling this buffer uses a Huber loss with threshold
  ``min_priority`` (``sb3_fer.algorithms.prioritized.lap_critic_loss``), and feeds back the largest
  of its critics' ``|Q_i - y|``.
"""

from __future__ import annotations

from typing import Any

from sb3_fer.buffers.per import PERReplayBuffer
from sb3_fer.validation import check_buffer_arguments, check_number


class LAPReplayBuffer(PERReplayBuffer):
    """Replay buffer sampling proportionally to ``max(|delta|, min_priority) ** alpha``, without IS weights.

    Use it with ``sb3_fer.SAC``, ``TD3``, ``DDPG`` or ``DQN``, which then take LAP's Huber loss, feed
    back ``max_i |Q_i - y|`` and use no weights. Stock SB3 algorithms accept it but feed nothing
    back: it warns at its first ``sample()``, as ``PERReplayBuffer`` does.

    Parameters
    ----------
    buffer_size, observation_space, action_space, device, n_envs, optimize_memory_usage,
    handle_timeout_termination
        As in ``stable_baselines3.common.buffers.ReplayBuffer``.
    alpha : float
        Priority exponent, ``>= 0``. Default 0.4 (the paper's, for continuous control).
    min_priority : float
        Floor of ``|delta|`` in the priority and threshold of the Huber loss, ``> 0``. Default 1.
    n_steps, gamma
        n-step returns (``sb3_fer.buffers.gather.FlatGather``); default 1-step.
    """

    uses_importance_weights = False

    def __init__(self, *args: Any, alpha: float = 0.4, min_priority: float = 1.0, **kwargs: Any) -> None:
        check_buffer_arguments("LAPReplayBuffer", args, kwargs)
        for key in ("beta0", "eps"):
            if key in kwargs:
                raise TypeError(
                    f"LAPReplayBuffer takes no {key} (got {key}={kwargs[key]!r}): "
                    "LAP uses no importance weights nor eps"
                )
        self.min_priority = check_number("min_priority", min_priority, 0.0, low_inclusive=False)
        super().__init__(*args, alpha=alpha, beta0=0.0, **kwargs)
        self.td_floor = self.min_priority
        self.eps = 0.0  # max(|delta|, min_priority) > 0 already keeps every valid leaf non-empty
