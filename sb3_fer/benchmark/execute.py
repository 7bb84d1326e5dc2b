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
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

from sb3_fer.benchmark.provenance import package_versions
from sb3_fer.benchmark.schema import DIAGNOSTICS_CSV, RESULTS_CSV, checkpoint_dir, read_summary
from sb3_fer.benchmark.spec import ResolvedRun, RunSpec
from sb3_fer.checkpoint import ResumableCheckpoint, TrainingInterrupted, UnsupportedEnvError
from sb3_fer.checkpoint.signals import on_stop_signals

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm
    from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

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

    def append(self, out: Path, rows: list[dict[str, object]], name: str) -> None:
        from sb3_fer.benchmark.files import append_rows

        append_rows(out, rows, name)
        self.rows[name].extend(rows)

    def write_back(self, out: Path, run_id: str) -> None:
        """Make the run's rows in ``out`` exactly these: drop whatever it has there, append these."""
        from sb3_fer.benchmark.files import append_rows, prune_run_rows

        prune_run_rows(out, run_id, -1)
        for name, rows in self.rows.items():
            if rows:
                append_rows(out, rows, name)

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
    out_dir: str,
    checkpoint_freq: int = DEFAULT_CHECKPOINT_FREQ,
    device: str = "cpu",
    checkpoint_root: str | None = None,
) -> dict[str, object]:
    """Train one run on ``device``, appending an evaluation row at step 0, every ``eval_freq`` steps
    and at the last step (whatever ``eval_freq`` is): the last evaluation is always the trained policy's.

    ``run`` is resolved here when it is a ``RunSpec`` (a spawned process or a Ray task, which receive the
    spec); a ``ResolvedRun`` is trained as resolved (the process that planned the grid, ``--jobs 1``).

    ``checkpoint_freq <= 0`` turns checkpoints off; with ``checkpoint_root`` they are kept in
    ``checkpoint_root/<name of out_dir>/<run>/``, outside ``out_dir``; envs whose state cannot be restored
    (``sb3_fer.checkpoint.UnsupportedEnvError``) run without them, with a warning. A run already
    finished (a retried Ray task whose worker died after the summary) returns its summary. SIGTERM or
    SIGINT, at any moment of the run, checkpoint at the next step boundary and raise
    ``TrainingInterrupted``; one after the last boundary lets the run finish, then raises it.
    """
    out = Path(out_dir)
    spec = run.spec if isinstance(run, ResolvedRun) else run
    done = read_summary(out, spec.run_id)
    if done is not None:
        return done
    resolved = run if isinstance(run, ResolvedRun) else spec.resolve()
    training = _Run(resolved, out, checkpoint_freq, device, checkpoint_dir(out, spec.run_id, checkpoint_root))

    def stop(signum: int) -> None:
        # With a checkpoint, stop at its next step boundary; without one there is nothing to save.
        if training.checkpoint is None:
            raise TrainingInterrupted(signum, None)
        training.checkpoint.request_stop(signum)

    with on_stop_signals(stop) as received:
        summary = training.train()
    if received:
        raise TrainingInterrupted(received[0], None)
    return summary


class _Run:
    """One run's model, envs, checkpoint and rows (``execute_run``'s body, in named steps)."""

    def __init__(self, run: ResolvedRun, out: Path, checkpoint_freq: int, device: str, checkpoints: Path) -> None:
        import torch as th

        from sb3_fer.benchmark.training_diagnostics import ScalarAverager
        from sb3_fer.checkpoint import check_supported
        from sb3_fer.zoo.builder import build_model, make_env_pair

        th.set_num_threads(1)
        spec, config = run.spec, run.config
        self.spec, self.settings, self.out, self.checkpoints = spec, run.settings, out, checkpoints
        self.eval_freq = max(spec.eval_freq // config.n_envs, 1)
        self.env, eval_env = make_env_pair(spec.env, config, spec.seed)
        assert eval_env is not None  # make_env_pair(with_eval=True) returns one
        self.eval_env = eval_env
        self.model = cast("OffPolicyAlgorithm", build_model(spec.algo, self.env, config, seed=spec.seed, device=device))
        self.clock, self.averager, self.rows = RunClock(), ScalarAverager(), RunRows()
        self.probe = self._critic_probe(config) if spec.critic_probe else None
        self.checkpoint: ResumableCheckpoint | None = None
        if checkpoint_freq > 0:
            try:
                check_supported(self.env)
                check_supported(self.eval_env)
            except UnsupportedEnvError as error:
                warnings.warn(f"{spec.run_id}: {error}; this run is not checkpointed", UserWarning, stacklevel=3)
            else:
                self.checkpoint = ResumableCheckpoint(
                    checkpoints,
                    checkpoint_freq,
                    state={
                        "clock": self.clock,
                        "diagnostics": self.averager,
                        "rows": self.rows,
                        **({} if self.probe is None else {"probe": self.probe}),
                    },
                    settings=self.settings,
                    handle_signals=False,  # execute_run's on_stop_signals covers the whole run
                )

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
        self.rows.append(self.out, [{**labels, "return": f"{mean_return:.4f}", "wall": f"{wall:.2f}"}], RESULTS_CSV)
        means = [*self.averager.pop_means().items(), *(self.probe.probe().items() if self.probe else ())]
        diagnostics: list[dict[str, object]] = [
            {**labels, "name": key, "value": f"{value:.6g}"} for key, value in means
        ]
        if diagnostics:
            self.rows.append(self.out, diagnostics, DIAGNOSTICS_CSV)
        print(f"[{self.spec.run_id}] step {step:>8d}  return {mean_return:9.2f}  wall {wall:8.1f}s", flush=True)

    def evaluate_now(self) -> None:
        from stable_baselines3.common.evaluation import evaluate_policy
        from stable_baselines3.common.vec_env import sync_envs_normalization

        sync_envs_normalization(self.env, self.eval_env)  # as EvalCallback does (VecNormalize statistics)
        # Without return_episode_rewards: the mean and the std of the returns.
        mean, _ = cast(
            "tuple[float, float]",
            evaluate_policy(self.model, self.eval_env, n_eval_episodes=self.spec.eval_episodes, deterministic=True),
        )
        self.record(self.model.num_timesteps, float(mean))

    def train(self) -> dict[str, object]:
        from stable_baselines3.common.callbacks import BaseCallback, CallbackList, EvalCallback

        from sb3_fer.benchmark.files import write_summary

        spec, model, run = self.spec, self.model, self
        resumed = self.checkpoint is not None and self.checkpoint.restore(model)
        # The checkpoint's rows (none when starting at 0) replace whatever DIR holds of the run: rows a
        # cut attempt wrote after the checkpoint, or nothing at all in a fresh clone of DIR.
        self.rows.write_back(self.out, spec.run_id)

        class RecordEvaluation(BaseCallback):
            def _on_step(self) -> bool:
                assert isinstance(self.parent, EvalCallback)  # the callback_after_eval of `evaluation`
                run.record(self.num_timesteps, float(self.parent.last_mean_reward))
                return True

        if resumed:
            self.clock.resumed_at.append(model.num_timesteps)
            print(
                f"[{spec.run_id}] resuming at step {model.num_timesteps} from {self.checkpoints}",
                flush=True,
            )
        else:
            self.evaluate_now()
        evaluation = EvalCallback(
            self.eval_env,
            n_eval_episodes=spec.eval_episodes,
            eval_freq=self.eval_freq,
            deterministic=True,
            callback_after_eval=RecordEvaluation(),
            verbose=0,
        )
        callbacks: list[BaseCallback] = [self.averager, evaluation]
        callbacks += [self.checkpoint] if self.checkpoint is not None else []
        self.clock.start_learning()
        model.learn(
            spec.n_timesteps - model.num_timesteps, callback=CallbackList(callbacks), reset_num_timesteps=not resumed
        )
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
        write_summary(self.out, spec.run_id, summary)
        shutil.rmtree(self.checkpoints, ignore_errors=True)
        return summary
