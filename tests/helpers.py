"""Shared test helpers: fill buffers with counters and compare distributions."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path
from types import ModuleType

import gymnasium as gym
import numpy as np
from scipy import stats


class DictObservation(gym.ObservationWrapper):
    """An env's array observation as ``{"state": obs}``: a Dict-observation env available offline.

    Usable as a zoo entry's ``env_wrapper: tests.helpers.DictObservation``.
    """

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.observation_space = gym.spaces.Dict({"state": env.observation_space})

    def observation(self, observation: np.ndarray) -> dict[str, np.ndarray]:
        return {"state": observation}


def fill_with_counter(buffer, n_steps: int, start: int = 0) -> None:
    """Add ``n_steps`` rows; observation ``[t, env]``, next observation ``[t + 1, env]``."""
    n_envs = buffer.n_envs
    for t in range(start, start + n_steps):
        env_ids = np.arange(n_envs, dtype=np.float64)
        obs = np.stack([np.full(n_envs, t, dtype=np.float64), env_ids], axis=1)
        next_obs = obs.copy()
        next_obs[:, 0] += 1
        buffer.add(obs, next_obs, np.zeros((n_envs, 1)), np.zeros(n_envs), np.zeros(n_envs), [{}] * n_envs)


def half_normal_pmf(n: int, sigma: float) -> np.ndarray:
    """Exact P(floor(|Z| sigma) = k | < n) for k = 0..n-1, computed independently with scipy."""
    edges = np.arange(n + 1) / sigma
    cdf = stats.halfnorm.cdf(edges)
    return np.diff(cdf) / cdf[-1]


def chi_square_pvalue(observed_ages: np.ndarray, pmf: np.ndarray, min_expected: float = 20.0) -> float:
    """Goodness of fit of integer draws to ``pmf``; neighbouring cells are pooled to >= min_expected."""
    n_draws = len(observed_ages)
    observed = np.bincount(observed_ages, minlength=len(pmf)).astype(float)
    assert len(observed) == len(pmf), "a draw fell outside the support"
    expected = pmf * n_draws
    pooled_obs, pooled_exp, acc_o, acc_e = [], [], 0.0, 0.0
    for o, e in zip(observed, expected):
        acc_o, acc_e = acc_o + o, acc_e + e
        if acc_e >= min_expected:
            pooled_obs.append(acc_o)
            pooled_exp.append(acc_e)
            acc_o = acc_e = 0.0
    if acc_e > 0:
        if pooled_exp:
            pooled_obs[-1] += acc_o
            pooled_exp[-1] += acc_e
        else:
            pooled_obs.append(acc_o)
            pooled_exp.append(acc_e)
    if len(pooled_exp) < 2:
        return 1.0 if math.isclose(sum(pooled_obs), n_draws) else 0.0
    return float(stats.chisquare(pooled_obs, pooled_exp).pvalue)


BENCHMARKS = Path(__file__).parent.parent / "benchmarks"


def load_benchmark_script(name: str) -> ModuleType:
    """``benchmarks/<name>.py`` as a module (the folder is not a package), without running its ``main``."""
    spec = importlib.util.spec_from_file_location(name, BENCHMARKS / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def write_finished_runs(
    directory: Path, curves: dict, steps: tuple[int, ...], algo: str = "td3", learning_starts: int | None = None
) -> None:
    """A results directory by hand: ``curves[(env, buffer, seed)]`` = returns at ``steps``, each run finished
    (its ``runs/<run>.json`` written, recording no settings but ``learning_starts`` where given)."""
    import json

    (directory / "runs").mkdir(parents=True)
    lines = ["env,algo,buffer,seed,step,return,wall"]
    for (env, buffer, seed), returns in curves.items():
        run = f"{env}__{algo}__{buffer}__seed{seed}"
        summary = {"run_id": run, "env": env, "algo": algo, "buffer": buffer, "seed": seed}
        if learning_starts is not None:
            summary["learning_starts"] = learning_starts
        (directory / "runs" / f"{run}.json").write_text(json.dumps(summary))
        lines += [f"{env},{algo},{buffer},{seed},{step},{ret},1.0" for step, ret in zip(steps, returns)]
    (directory / "results.csv").write_text("\n".join(lines) + "\n")
