"""Resumable training: a callback that checkpoints at clean step boundaries, and ``learn_resumable``.

A checkpoint is taken in ``on_rollout_start``: after the previous rollout's transitions were stored
and its gradient steps done, before the next action is drawn. At that point the model, its buffer,
the envs mid-episode, every RNG and every callback are in the state that the next step depends on,
so a run resumed from it continues as if it had never stopped (bit for bit; tested). Restoring
happens in two places for the same reason: the model, its buffer and the training env before
``learn()`` (which reads ``num_timesteps`` and ``_last_obs``), and what ``learn()`` resets or only
then makes known (the action noise, the RNGs, the callbacks and their evaluation envs) in
``on_training_start``.

SIGTERM and SIGINT, while ``learn()`` runs, ask for a checkpoint at the next boundary, after which
:class:`TrainingInterrupted` is raised out of ``learn()``.
"""

from __future__ import annotations

import contextlib
import pickle
import signal
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Protocol

from stable_baselines3.common.callbacks import BaseCallback, CallbackList, EvalCallback
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.type_aliases import MaybeCallback
from stable_baselines3.her.her_replay_buffer import HerReplayBuffer

from sb3_fer.checkpoint import env_state, store, training_state
from sb3_fer.checkpoint.signals import on_stop_signals
from sb3_fer.validation import check_int

FORMAT = 1
_LOGGER_STATE = ("name_to_value", "name_to_count", "name_to_excluded")


class Stateful(Protocol):
    def state_dict(self) -> Any: ...

    def load_state_dict(self, state: Any) -> None: ...


class TrainingInterrupted(Exception):
    """``learn()`` stopped on a signal, after writing a checkpoint to resume from."""

    def __init__(self, signum: int, checkpoint: Path | None) -> None:
        super().__init__(signum, checkpoint)  # as args, so that it pickles across processes
        self.signum, self.checkpoint = signum, checkpoint

    def __str__(self) -> str:
        where = "no checkpoint" if self.checkpoint is None else f"checkpoint {self.checkpoint}"
        return f"stopped by {signal.Signals(self.signum).name}; {where}"


class ResumableCheckpoint(BaseCallback):
    """Checkpoint every ``save_freq`` env steps, and on SIGTERM/SIGINT, to resume training exactly.

    Use :func:`learn_resumable`, or by hand::

        checkpoint = ResumableCheckpoint("ckpt", save_freq=10_000)
        resumed = checkpoint.restore(model)  # False when there is no checkpoint yet
        model.learn(total - model.num_timesteps, callback=[eval_callback, checkpoint],
                    reset_num_timesteps=not resumed)

    Put it last in the callback list, so that it captures (and restores) the others after their hooks.

    Parameters
    ----------
    directory : str or Path
        Checkpoint root (``step-<n>/`` directories, see ``sb3_fer.checkpoint.store``).
    save_freq : int
        Env steps between checkpoints (``>= 1``), counted over all envs.
    keep : int
        Complete checkpoints kept on disk.
    state : mapping of str to Stateful
        Further objects to checkpoint, each with ``state_dict()`` and ``load_state_dict(state)``.
    settings : dict, optional
        What defines the run (JSON-like). A checkpoint made with other settings is refused on restore.
    handle_signals : bool
        Turn SIGTERM/SIGINT into a checkpoint and :class:`TrainingInterrupted` (main thread only).
    """

    def __init__(
        self,
        directory: str | Path,
        save_freq: int,
        keep: int = 1,
        state: Mapping[str, Stateful] | None = None,
        settings: dict[str, Any] | None = None,
        handle_signals: bool = True,
    ) -> None:
        super().__init__(verbose=0)
        self.directory = Path(directory)
        self.save_freq = check_int("save_freq", save_freq, 1)
        self.keep = check_int("keep", keep, 1)
        self.state = dict(state or {})
        self.settings = settings
        self.handle_signals = handle_signals
        self.restored_from: Path | None = None
        self._pending: dict[str, Any] | None = None
        self._root: BaseCallback | None = None
        self._next_save = save_freq
        self._stop_signum: int | None = None
        self._signals: contextlib.ExitStack | None = None

    # -- restoring -------------------------------------------------------------------------------
    def restore(self, model: OffPolicyAlgorithm) -> bool:
        """Restore ``model`` (constructed as the checkpointed one was) from the newest checkpoint.

        Returns
        -------
        bool
            Whether a checkpoint was found; then pass ``reset_num_timesteps=False`` to ``learn()``.
        """
        path = store.latest_checkpoint(self.directory)
        if path is None:
            return False
        metadata = store.read_manifest(path)["metadata"]
        if metadata.get("format") != FORMAT:
            raise ValueError(f"checkpoint {path} has format {metadata.get('format')}, this sb3_fer reads {FORMAT}")
        if self.settings is not None and metadata["settings"] != self.settings:
            changed = sorted(
                key
                for key in set(metadata["settings"]) | set(self.settings)
                if metadata["settings"].get(key) != self.settings.get(key)
            )
            raise ValueError(f"checkpoint {path} was made with other settings ({', '.join(changed)} differ)")
        with open(path / "state.pkl", "rb") as stream:
            state = pickle.load(stream)
        missing = sorted(set(self.state) - set(state["extra"]))
        if missing:
            raise ValueError(f"checkpoint {path} holds no state for {', '.join(missing)}: it was made for another use")
        training_state.restore_model(model, path / "model.zip")
        model.replay_buffer = training_state.load_buffer(path / "replay_buffer.pkl", model.device)
        env = model.get_env()
        assert env is not None, "restore() needs the model's training env"
        env_state.restore_vec_env(env, state["training_env"])
        for name, obj in self.state.items():
            obj.load_state_dict(state["extra"][name])
        self._pending = state
        self.restored_from = path
        self._next_save = self._following_save(model.num_timesteps)
        return True

    def _following_save(self, step: int) -> int:
        return (step // self.save_freq + 1) * self.save_freq

    def _on_training_start(self) -> None:
        self._root = self.locals.get("callback")
        self._check_supported()
        if self._pending is not None:
            state, self._pending = self._pending, None
            training_state.restore_callbacks(self._other_callbacks(), state["callbacks"])
            for venv, venv_state in zip(self._eval_envs(), state["eval_envs"]):
                env_state.restore_vec_env(venv, venv_state)
            self.model.action_noise = state["action_noise"]
            # Scalars recorded but not dumped yet: the new logger of learn() would miss them.
            for name, values in state["logger"].items():
                getattr(self.model.logger, name).update(values)
            training_state.restore_rng(state["rng"])
        if self.handle_signals and self._signals is None:
            self._signals = contextlib.ExitStack()
            self._signals.enter_context(on_stop_signals(self.request_stop))

    def _check_supported(self) -> None:
        """Refuse, before the first step, what the first checkpoint could not capture."""
        if isinstance(getattr(self.model, "replay_buffer", None), HerReplayBuffer):
            raise env_state.UnsupportedEnvError("sb3_fer.checkpoint does not support HerReplayBuffer (it holds envs)")
        env = self.model.get_env()
        assert env is not None
        for venv in (env, *self._eval_envs()):
            env_state.check_supported(venv)
        if self.model.use_sde:
            warnings.warn(
                "use_sde=True: SB3 redraws the gSDE noise at every rollout start, so a run resumed from a "
                "checkpoint draws it anew and differs from an uninterrupted one",
                UserWarning,
                stacklevel=2,
            )

    def _other_callbacks(self) -> list[BaseCallback]:
        return [callback for callback in training_state.walk_callbacks(self._root) if callback is not self]

    def _eval_envs(self) -> list[Any]:
        return [callback.eval_env for callback in self._other_callbacks() if isinstance(callback, EvalCallback)]

    # -- saving ----------------------------------------------------------------------------------
    def request_stop(self, signum: int) -> None:
        """Checkpoint at the next step boundary, then raise :class:`TrainingInterrupted` out of ``learn()``."""
        self._stop_signum = signum

    def _on_step(self) -> bool:
        return True

    def _on_rollout_start(self) -> None:
        if self._stop_signum is not None:
            signum, self._stop_signum = self._stop_signum, None
            path = self.save()
            raise TrainingInterrupted(signum, path)
        if self.model.num_timesteps >= self._next_save:
            self.save()

    def save(self) -> Path:
        """Write a checkpoint of the current state (call only between two rollouts); returns its path."""
        model = self.model
        if not isinstance(model, OffPolicyAlgorithm):
            raise TypeError(f"ResumableCheckpoint is for SB3's off-policy algorithms, not {type(model).__name__}")
        env = model.get_env()
        assert env is not None
        state = {
            "training_env": env_state.capture_vec_env(env),
            "eval_envs": [env_state.capture_vec_env(venv) for venv in self._eval_envs()],
            "callbacks": [training_state.capture_callback(callback) for callback in self._other_callbacks()],
            "extra": {name: obj.state_dict() for name, obj in self.state.items()},
            "action_noise": model.action_noise,
            "logger": {name: dict(getattr(model.logger, name)) for name in _LOGGER_STATE},
            "rng": training_state.capture_rng(),
        }

        def write(directory: Path) -> None:
            model.save(directory / "model.zip")
            assert model.replay_buffer is not None
            training_state.dump_buffer(model.replay_buffer, directory / "replay_buffer.pkl")
            with open(directory / "state.pkl", "wb") as stream:
                pickle.dump(state, stream, protocol=pickle.HIGHEST_PROTOCOL)

        metadata = {"format": FORMAT, "settings": self.settings}
        path = store.write_checkpoint(self.directory, model.num_timesteps, write, self.keep, metadata)
        self._next_save = self._following_save(model.num_timesteps)
        return path

    def _on_training_end(self) -> None:
        self._restore_handlers()

    def _restore_handlers(self) -> None:
        if self._signals is not None:
            self._signals.close()
            self._signals = None


def learn_resumable(
    model: OffPolicyAlgorithm,
    total_timesteps: int,
    checkpoint_dir: str | Path,
    save_freq: int = 10_000,
    callback: MaybeCallback = None,
    keep: int = 1,
    **learn_kwargs: Any,
) -> OffPolicyAlgorithm:
    """``model.learn(total_timesteps)``, resumed from ``checkpoint_dir`` if a checkpoint is there.

    ``model`` must be constructed as in the first call (same arguments, seed, env and callbacks); it
    then trains to ``total_timesteps`` in all, checkpointing every ``save_freq`` steps, and ends in the
    state an uninterrupted ``learn(total_timesteps)`` would have left. Raises
    :class:`TrainingInterrupted` after a checkpoint if SIGTERM/SIGINT arrives.
    """
    checkpoint = ResumableCheckpoint(checkpoint_dir, save_freq, keep=keep)
    resumed = checkpoint.restore(model)
    callbacks = callback if isinstance(callback, list) else ([] if callback is None else [callback])
    if not all(isinstance(item, BaseCallback) for item in callbacks):
        raise TypeError("learn_resumable takes BaseCallback instances (or a list of them) as callback")
    try:
        model.learn(
            max(total_timesteps - model.num_timesteps, 0),
            callback=CallbackList([*callbacks, checkpoint]),
            reset_num_timesteps=not resumed,
            **learn_kwargs,
        )
    finally:
        checkpoint._restore_handlers()
    return model
