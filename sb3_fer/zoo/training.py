"""One training run as ``sb3-fer train``, ``bench`` and ``tune`` set it up: the env pair, the model and,
for train and bench, the checkpoint, given the settings snapshot (``RunConfig.snapshot``) a resume must
match.

Each command adds only what is its own around a :class:`Training`: ``train`` its rl_zoo3 folders,
progress bar and TensorBoard; ``bench`` its evaluation rows and summary; ``tune`` its trial reports and
pruning. What they share is here, so that a resumed ``train`` and a resumed bench run restore the same
way, and a trial trains what a bench run of the same entry trains.

Invariant: the checkpoint, when there is one, is the last callback of :meth:`Training.learn`, so that it
saves after every other callback has seen the step (a resumed run's evaluations and diagnostics are
then those of an uncut one).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, cast

from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.vec_env import VecEnv

from sb3_fer.checkpoint import ResumableCheckpoint, UnsupportedEnvError, check_supported
from sb3_fer.checkpoint.callback import Stateful
from sb3_fer.zoo.builder import build_model, make_env_pair
from sb3_fer.zoo.hyperparams import RunConfig


class Training:
    """The envs and model of one run of ``algo`` on ``env_id`` from ``config``, and its checkpoint.

    Parameters
    ----------
    algo, env_id, config, seed
        What to build (``sb3_fer.zoo.builder.make_env_pair`` and ``build_model``); the evaluation env is
        seeded ``seed + 10000``.
    with_eval : bool
        Whether to build the evaluation env (``eval_env`` is None otherwise).
    device, tensorboard_log, verbose
        ``build_model``'s.
    """

    def __init__(
        self,
        algo: str,
        env_id: str,
        config: RunConfig,
        seed: int,
        with_eval: bool = True,
        device: str = "auto",
        tensorboard_log: str | None = None,
        verbose: int = 0,
    ) -> None:
        self.config = config
        self.env: VecEnv
        self.eval_env: VecEnv | None
        self.env, self.eval_env = make_env_pair(env_id, config, seed, with_eval=with_eval)
        try:
            model = build_model(algo, self.env, config, seed, tensorboard_log, verbose, device)
        except BaseException:
            self.close()
            raise
        self.model = cast(OffPolicyAlgorithm, model)  # every algorithm of sb3_fer.algorithms.ALGOS is one
        self.checkpoint: ResumableCheckpoint | None = None
        self.resumed = False

    def evaluation_calls(self, eval_freq: int) -> int:
        """``EvalCallback``'s ``eval_freq`` for one evaluation every ``eval_freq`` env steps: it counts
        ``env.step()`` calls, each of which advances ``n_envs`` steps."""
        return max(eval_freq // self.config.n_envs, 1)

    def add_checkpoint(
        self,
        directory: str | Path,
        checkpoint_freq: int,
        settings: Mapping[str, Any],
        state: Mapping[str, Stateful] | None = None,
        handle_signals: bool = True,
    ) -> str | None:
        """Checkpoint the run every ``checkpoint_freq`` steps into ``directory`` and restore its newest
        checkpoint there, if any (:attr:`resumed`); ``checkpoint_freq <= 0`` adds none.

        ``state`` and ``handle_signals`` are ``ResumableCheckpoint``'s; a checkpoint of other ``settings``
        is refused there, naming the difference. Returns None, or why these envs cannot be checkpointed
        (``UnsupportedEnvError``'s message): the run then trains without, and the caller says so.
        """
        if checkpoint_freq <= 0:
            return None
        try:
            for venv in (self.env, self.eval_env):
                if venv is not None:
                    check_supported(venv)
        except UnsupportedEnvError as error:
            return str(error)
        self.checkpoint = ResumableCheckpoint(
            directory, checkpoint_freq, state=state, settings=dict(settings), handle_signals=handle_signals
        )
        self.resumed = self.checkpoint.restore(self.model)
        return None

    def learn(self, n_timesteps: int, callbacks: Sequence[BaseCallback] = (), **learn_kwargs: Any) -> None:
        """Train to ``n_timesteps`` steps in all, from where the model stands (a restored checkpoint's
        step), with ``callbacks`` and then the checkpoint; ``learn_kwargs`` go to ``model.learn``."""
        every = [*callbacks, *([self.checkpoint] if self.checkpoint is not None else [])]
        self.model.learn(
            n_timesteps - self.model.num_timesteps,
            callback=CallbackList(every),
            reset_num_timesteps=not self.resumed,
            **learn_kwargs,
        )

    def close(self) -> None:
        self.env.close()
        if self.eval_env is not None:
            self.eval_env.close()
