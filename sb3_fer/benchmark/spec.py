"""One run of a benchmark grid: what it asks for (:class:`RunSpec`) and what that resolves to (:class:`ResolvedRun`).

A run's hyperparameters are resolved, by the path ``sb3-fer train`` takes, in :meth:`RunSpec.config`, and its
settings (what a rerun must match to reuse it) are built from them in :meth:`RunSpec.resolve`: once in the
process that plans the grid, which checks every run before any trains, and once in the process that trains it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from sb3_fer.benchmark import schema

if TYPE_CHECKING:
    from sb3_fer.zoo.hyperparams import RunConfig


@dataclass(frozen=True)
class RunSpec:
    """One training run of the grid: (env, algo, buffer, seed), its budget and its hyperparameter sources."""

    env: str
    algo: str
    buffer: str
    seed: int
    n_timesteps: int
    eval_freq: int
    eval_episodes: int = 10
    conf: str | None = None
    params: tuple[str, ...] = ()
    critic_probe: bool = False  # sb3_fer.diagnostics.critic_probe's probe/* rows at every evaluation

    @property
    def run_id(self) -> str:
        return schema.run_id(self.env, self.algo, self.buffer, self.seed)

    def labels(self) -> dict[str, object]:
        """The run's :data:`~sb3_fer.benchmark.schema.RUN_KEY` columns, as its CSV rows carry them."""
        return {key: getattr(self, key) for key in schema.RUN_KEY}

    def config(self) -> RunConfig:
        """The run's hyperparameters, resolved anew from the files at each call (hold them with :meth:`resolve`).

        Raises
        ------
        ValueError
            Whatever ``sb3_fer.zoo.resolve.resolve_config`` refuses, naming it.
        """
        from sb3_fer.zoo.resolve import resolve_config

        return resolve_config(self.algo, self.env, self.conf, self.buffer, self.params, self.n_timesteps)

    def resolve(self) -> ResolvedRun:
        """The run's hyperparameters and settings, resolved once."""
        from sb3_fer import __version__

        config = self.config()
        settings: dict[str, object] = {
            "hyperparameters": config.snapshot(),
            "n_timesteps": self.n_timesteps,
            "eval_freq": self.eval_freq,
            "eval_episodes": self.eval_episodes,
            "sb3_fer_version": __version__,
            "critic_probe": self.critic_probe,
        }
        return ResolvedRun(self, config, settings)


@dataclass(frozen=True)
class ResolvedRun:
    """A run with its resolved hyperparameters and its settings (JSON-serialisable; never modify them).

    Attributes
    ----------
    spec : RunSpec
        The run.
    config : RunConfig
        What its model and envs are built from.
    settings : dict
        What defines its results (the seed and labels aside): resolved hyperparameters, ``n_timesteps``,
        ``eval_freq``, ``eval_episodes``, sb3_fer version. Recorded in its summary and checkpoints, and
        compared before a finished or checkpointed run is reused (``sb3_fer.benchmark.provenance``).
    """

    spec: RunSpec
    config: RunConfig
    settings: dict[str, object]
