"""Train one run of a benchmark grid, resumably: evaluation rows as it goes, checkpoints, a summary at the end.

A run checkpoints every ``checkpoint_freq`` env steps into ``DIR/checkpoints/<run>/``, or
``ROOT/<name of DIR>/<run>/`` with a ``checkpoint_root`` (``sb3_fer.checkpoint``), and on SIGTERM/SIGINT;
rerun, it continues from the newest complete one, so that its rows, diagnostics and final weights are
those of an uninterrupted run. Its wall clock continues too. The checkpoints are removed once the
run's summary is written.

Invariant: a checkpoint holds every row the run has written up to its step (:class:`RunRows`), and a
resumed run's rows in ``DIR`` are replaced by those, so it needs nothing of ``DIR`` but the checkpoint:
a fresh clone of a results directory that lost the unfinished runs' rows resumes them as they were.
"""

from __future__ import annotations

import hashlib
import math
import shutil
import time
import warnings
from dataclasses import asdict
from typing import TYPE_CHECKING, Any, cast

from sb3_fer.benchmark.provenance import package_versions
from sb3_fer.benchmark.results_dir import ResultsDir
from sb3_fer.benchmark.schema import DIAGNOSTICS_CSV, RESULTS_CSV
from sb3_fer.benchmark.spec import ResolvedRun, RunSpec
from sb3_fer.checkpoint import TrainingInterrupted
from sb3_fer.checkpoint.callback import Stateful
from sb3_fer.checkpoint.signals import on_stop_signals

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm

    from sb3_fer.diagnostics.critic_probe import CriticProbe
    from sb3_fer.zoo.hyperparams import RunConfig

DEFAULT_CHECKPOINT_FREQ = 10_000


class RunClock:
    """Seconds since the run started and seconds spent in ``learn()``, carried across resumes, with
    the steps the run resumed at and its last evaluation (step, mean return)."""

    def __init__(self) -> None:
        self._origin = time.perf_counter()
        self._offset = 0.0
        self._learn_offset = 0.0
        self._learn_origin: float | None = None
        self.resumed_at: list[int] = []
        self.last_evaluation: tuple[int, float] | None = None

    def elapsed(self) -> float:
        return self._offset + time.perf_counter() - self._origin

    def start_learning(self) -> None:
        self._learn_origin = time.perf_counter()

    def learn_seconds(self) -> float:
        running = 0.0 if self._learn_origin is None else time.perf_counter() - self._learn_origin
        return self._learn_offset + running

    def state_dict(self) -> dict[str, Any]:
        return {
            "elapsed": self.elapsed(),
            "learn": self.learn_seconds(),
            "resumed_at": list(self.resumed_at),
            "last_evaluation": self.last_evaluation,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self._origin, self._offset = time.perf_counter(), state["elapsed"]
        self._learn_offset, self._learn_origin = state["learn"], None
        self.resumed_at = list(state["resumed_at"])
        # Checkpoints of 3dc6bc8 (the first ones) did not record it; their runs evaluate at eval_freq
        # multiples only, so the final evaluation is one of those.
        self.last_evaluation = state.get("last_evaluation")


class RunRows:
    """The rows a run has appended to ``results.csv`` and ``diagnostics.csv``, as written (strings).

    Checkpointed with the run, so that a resumed run can write them back into a results directory
    that does not hold them (``_Run.train``)."""

    def __init__(self) -> None:
        self.rows: dict[str, list[dict[str, object]]] = {RESULTS_CSV: [], DIAGNOSTICS_CSV: []}

    def append(self, results: ResultsDir, rows: list[dict[str, object]], name: str) -> None:
        results.append(rows, name)
        self.rows[name].extend(rows)

    def write_back(self, results: ResultsDir, run_id: str) -> None:
        """Make the run's rows in ``results`` exactly these: drop whatever it has there, append these."""
        results.prune_run(run_id, -1)
        for name, rows in self.rows.items():
            if rows:
                results.append(rows, name)

    def state_dict(self) -> dict[str, list[dict[str, object]]]:
        return {name: list(rows) for name, rows in self.rows.items()}

    def load_state_dict(self, state: dict[str, list[dict[str, object]]]) -> None:
        self.rows = {name: list(rows) for name, rows in state.items()}


def params_digest(model: BaseAlgorithm) -> str:
    """SHA-256 of the policy's weights, in state-dict order: equal digests, equal final weights."""
    digest = hashlib.sha256()
    for name, tensor in model.policy.state_dict().items():
        digest.update(name.encode())
        digest.update(tensor.detach().cpu().contiguous().numpy().tobytes())
    return digest.hexdigest()


def execute_run(
    run: RunSpec | ResolvedRun,
    results: ResultsDir,
    checkpoint_freq: int = DEFAULT_CHECKPOINT_FREQ,
    device: str = "cpu",
) -> dict[str, object]:
    """Train one run on ``device``, appending an evaluation row at step 0, every ``eval_freq`` steps
    and at the last step (whatever ``eval_freq`` is): the last evaluation is always the trained policy's.

    ``run`` is resolved here when it is a ``RunSpec`` (a spawned process or a Ray task, which receive the
    spec); a ``ResolvedRun`` is trained as resolved (the process that planned the grid, ``--jobs 1``).

    ``checkpoint_freq <= 0`` turns checkpoints off; they are kept in ``results.checkpoint_dir(run)``
    (outside the directory with a checkpoint root); envs whose state cannot be restored
    (``sb3_fer.checkpoint.UnsupportedEnvError``) run without them, with a warning. A run already
    finished (a retried Ray task whose worker died after the summary) returns its summary. SIGTERM or
    SIGINT, at any moment of the run, checkpoint at the next step boundary and raise
    ``TrainingInterrupted``; one after the last boundary lets the run finish, then raises it.
    """
    spec = run.spec if isinstance(run, ResolvedRun) else run
    done = results.summary(spec.run_id)
    if done is not None:
        return done
    resolved = run if isinstance(run, ResolvedRun) else spec.resolve()
    job: _Run | None = None

    def stop(signum: int) -> None:
        # With a checkpoint, stop at its next step boundary; without one there is nothing to save.
        checkpoint = None if job is None else job.training.checkpoint
        if checkpoint is None:
            raise TrainingInterrupted(signum, None)
        checkpoint.request_stop(signum)

    with on_stop_signals(stop) as received:
        job = _Run(resolved, results, checkpoint_freq, device)  # restores the checkpoint: inside the handler
        try:
            summary = job.train()
        finally:
            job.training.close()
    if received:
        raise TrainingInterrupted(received[0], None)
    return summary


class _Run:
    """One run's model, envs, checkpoint and rows (``execute_run``'s body, in named steps)."""

    def __init__(self, run: ResolvedRun, results: ResultsDir, checkpoint_freq: int, device: str) -> None:
        import torch as th

        from sb3_fer.benchmark.training_diagnostics import ScalarAverager
        from sb3_fer.zoo.training import Training

        th.set_num_threads(1)
        spec, config = run.spec, run.config
        self.spec, self.settings, self.results = spec, run.settings, results
        self.checkpoints = results.checkpoint_dir(spec.run_id)
        self.training = Training(spec.algo, spec.env, config, spec.seed, device=device)
        self.model = self.training.model
        self.clock, self.averager, self.rows = RunClock(), ScalarAverager(), RunRows()
        self.probe = self._critic_probe(config) if spec.critic_probe else None
        state: dict[str, Stateful] = {"clock": self.clock, "diagnostics": self.averager, "rows": self.rows}
        unsupported = self.training.add_checkpoint(
            self.checkpoints,
            checkpoint_freq,
            self.settings,
            state={**state, **({} if self.probe is None else {"probe": self.probe})},
            handle_signals=False,  # execute_run's on_stop_signals covers the whole run
        )
        if unsupported is not None:
            warnings.warn(f"{spec.run_id}: {unsupported}; this run is not checkpointed", UserWarning, stacklevel=3)

    def _critic_probe(self, config: RunConfig) -> CriticProbe:
        from sb3_fer.diagnostics.critic_probe import CriticProbe

        if config.env_wrapper or config.frame_stack or config.normalize is not None:
            raise ValueError(
                f"{self.spec.run_id}: --critic-probe runs its episodes in the bare env, but the entry wraps it "
                "(env_wrapper, frame_stack or normalize)"
            )
        probe = CriticProbe(self.spec.env, probe_freq=self.spec.n_timesteps + 1, seed=self.spec.seed + 20_000)
        probe.init_callback(self.model)  # the bench calls probe() at each evaluation
        return probe

    def record(self, step: int, mean_return: float) -> None:
        """Append the evaluation row of ``step`` and the diagnostics averaged since the last one."""
        if not math.isfinite(mean_return):
            raise ValueError(f"{self.spec.run_id}: the evaluation at step {step} returned {mean_return}")
        self.clock.last_evaluation = (step, mean_return)
        wall = self.clock.elapsed()
        labels = {**self.spec.labels(), "step": step}
        self.rows.append(self.results, [{**labels, "return": f"{mean_return:.4f}", "wall": f"{wall:.2f}"}], RESULTS_CSV)
        means = [*self.averager.pop_means().items(), *(self.probe.probe().items() if self.probe else ())]
        diagnostics: list[dict[str, object]] = [
            {**labels, "name": key, "value": f"{value:.6g}"} for key, value in means
        ]
        if diagnostics:
            self.rows.append(self.results, diagnostics, DIAGNOSTICS_CSV)
        print(f"[{self.spec.run_id}] step {step:>8d}  return {mean_return:9.2f}  wall {wall:8.1f}s", flush=True)

    def evaluate_now(self) -> None:
        from stable_baselines3.common.evaluation import evaluate_policy
        from stable_baselines3.common.vec_env import sync_envs_normalization

        env, eval_env = self.training.env, self.training.eval_env
        assert eval_env is not None  # Training builds one unless with_eval=False
        sync_envs_normalization(env, eval_env)  # as EvalCallback does (VecNormalize statistics)
        # Without return_episode_rewards: the mean and the std of the returns.
        mean, _ = cast(
            "tuple[float, float]",
            evaluate_policy(self.model, eval_env, n_eval_episodes=self.spec.eval_episodes, deterministic=True),
        )
        self.record(self.model.num_timesteps, float(mean))

    def train(self) -> dict[str, object]:
        from stable_baselines3.common.callbacks import BaseCallback, EvalCallback

        spec, model, run = self.spec, self.model, self
        # The checkpoint's rows (none when starting at 0) replace whatever DIR holds of the run: rows a
        # cut attempt wrote after the checkpoint, or nothing at all in a fresh clone of DIR.
        self.rows.write_back(self.results, spec.run_id)

        class RecordEvaluation(BaseCallback):
            def _on_step(self) -> bool:
                assert isinstance(self.parent, EvalCallback)  # the callback_after_eval of `evaluation`
                run.record(self.num_timesteps, float(self.parent.last_mean_reward))
                return True

        if self.training.resumed:
            self.clock.resumed_at.append(model.num_timesteps)
            print(
                f"[{spec.run_id}] resuming at step {model.num_timesteps} from {self.checkpoints}",
                flush=True,
            )
        else:
            self.evaluate_now()
        assert self.training.eval_env is not None  # Training builds one unless with_eval=False
        evaluation = EvalCallback(
            self.training.eval_env,
            n_eval_episodes=spec.eval_episodes,
            eval_freq=self.training.evaluation_calls(spec.eval_freq),
            deterministic=True,
            callback_after_eval=RecordEvaluation(),
            verbose=0,
        )
        self.clock.start_learning()
        self.training.learn(spec.n_timesteps, [self.averager, evaluation])
        if self.clock.last_evaluation is None or self.clock.last_evaluation[0] != model.num_timesteps:
            self.evaluate_now()
        assert self.clock.last_evaluation is not None
        summary = {
            **asdict(spec),
            "run_id": spec.run_id,
            "wall": self.clock.elapsed(),
            "env_steps_per_second": model.num_timesteps / self.clock.learn_seconds(),
            "last_evaluation_return": self.clock.last_evaluation[1],
            "learning_starts": model.learning_starts,
            "params_sha256": params_digest(model),
            "resumed_at": self.clock.resumed_at,
            "settings": self.settings,
            "versions": package_versions(),
        }
        self.results.write_summary(spec.run_id, summary)
        shutil.rmtree(self.checkpoints, ignore_errors=True)
        return summary
