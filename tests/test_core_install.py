"""The library without the lab: the core works with the lab's packages made unimportable.

A fresh interpreter gets an import hook that makes the lab's modules (``sb3_fer.cli``, ``zoo``,
``benchmark``, ``tuning``, ``diagnostics``, ``envs``) and its third-party packages (MuJoCo, Optuna,
PyYAML, highway-env, ALE, OpenCV, Box2D, TensorBoard, rich, tqdm, rl_zoo3, Ray) unimportable, and
records every attempt to import one made *by sb3_fer's code* (SB3's own optional imports, such as its
``try: import tqdm``, are its business). Then it imports every core module and trains, saves, loads and
resumes. The contract: nothing fails, and no sb3_fer module tried to import a lab module; the MuJoCo
state capture (``sb3_fer.checkpoint.mujoco_state``, which imports MuJoCo) is not even loaded.
"""

import json
import subprocess
import sys
import textwrap

LAB_MODULES = (
    "sb3_fer.cli",
    "sb3_fer.zoo",
    "sb3_fer.benchmark",
    "sb3_fer.tuning",
    "sb3_fer.diagnostics",
    "sb3_fer.envs",
)
LAB_PACKAGES = (
    "mujoco", "gymnasium.envs.mujoco", "optuna", "yaml", "highway_env", "ale_py", "cv2", "Box2D",
    "tensorboard", "rich", "tqdm", "rl_zoo3", "ray",
)  # fmt: skip

HOOK = textwrap.dedent(
    """
    import importlib.abc, json, sys
    BLOCKED = tuple(json.loads(sys.argv[1]))
    attempts = []

    def _importer():
        frame = sys._getframe(2)
        while frame is not None and frame.f_globals.get("__name__", "").startswith(("importlib", "_frozen_importlib")):
            frame = frame.f_back
        return "" if frame is None else frame.f_globals.get("__name__", "")

    def _probing():
        # importlib.util.find_spec (torch probes for optional packages that way) asks, it does not import.
        frame = sys._getframe(2)
        while frame is not None and frame.f_globals.get("__name__", "").startswith(("importlib", "_frozen_importlib")):
            if frame.f_code.co_name == "find_spec" and frame.f_globals.get("__name__") == "importlib.util":
                return True
            frame = frame.f_back
        return False

    class Block(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if any(name == b or name.startswith(b + ".") for b in BLOCKED) and not _probing():
                importer = _importer()
                if importer.startswith("sb3_fer"):
                    attempts.append(f"{importer} -> {name}")
                raise ModuleNotFoundError(f"blocked for this test: {name}", name=name)
            return None

    sys.meta_path.insert(0, Block())
    """
)

SCRIPT = textwrap.dedent(
    """
    import importlib, pkgutil, tempfile
    from pathlib import Path

    MUJOCO_STATE = "sb3_fer.checkpoint.mujoco_state"

    import sb3_fer
    for package in ("sb3_fer.buffers", "sb3_fer.algorithms", "sb3_fer.checkpoint"):
        for info in pkgutil.walk_packages(importlib.import_module(package).__path__, package + "."):
            if info.name != MUJOCO_STATE:  # the contract's one exception: imported for MuJoCo envs only
                importlib.import_module(info.name)
    for module in ("sb3_fer.validation", "sb3_fer.testing", "sb3_fer.sac_fer_options", "sb3_fer.settings"):
        importlib.import_module(module)

    import gymnasium as gym
    from stable_baselines3 import SAC as StockSAC
    from sb3_fer.buffers import buffer_names, get_buffer_class
    from sb3_fer.checkpoint import learn_resumable

    small = dict(learning_starts=50, batch_size=16, buffer_size=500, policy_kwargs=dict(net_arch=[16]), seed=0)
    done = []
    for name in buffer_names():
        model = StockSAC("MlpPolicy", "Pendulum-v1", replay_buffer_class=get_buffer_class(name), **small)
        model.learn(120)
        done.append(f"stock SAC + {name}")
    fer = sb3_fer.SAC("MlpPolicy", "Pendulum-v1", replay_buffer_class=sb3_fer.FERReplayBuffer, **small)
    fer.learn(120)
    dqn = sb3_fer.DQN(
        "MlpPolicy", "CartPole-v1", replay_buffer_class=sb3_fer.PERReplayBuffer, n_steps=3,
        learning_starts=50, batch_size=16, buffer_size=500, policy_kwargs=dict(net_arch=[16]), seed=0,
    )
    dqn.learn(150)
    done += ["sb3_fer.SAC + FER", "sb3_fer.DQN + PER, n_steps=3"]
    with tempfile.TemporaryDirectory() as tmp:
        fer.save(Path(tmp) / "model.zip")
        fer.save_replay_buffer(Path(tmp) / "buffer.pkl")
        loaded = sb3_fer.SAC.load(Path(tmp) / "model.zip", env=gym.make("Pendulum-v1"))
        loaded.load_replay_buffer(Path(tmp) / "buffer.pkl")
        assert loaded.replay_buffer.size() == fer.replay_buffer.size() > 0
        done.append("save and load a model and a buffer")
        resumable = sb3_fer.SAC("MlpPolicy", "Pendulum-v1", replay_buffer_class=sb3_fer.FERReplayBuffer, **small)
        learn_resumable(resumable, 150, Path(tmp) / "ckpt", save_freq=100)
        assert resumable.num_timesteps == 150 and (Path(tmp) / "ckpt").is_dir()
        done.append("learn_resumable on Pendulum-v1")
    lab = sorted(name for name in sys.modules if name.startswith((*BLOCKED, MUJOCO_STATE)))
    print(json.dumps({"done": done, "attempts": attempts, "lab_modules_loaded": lab}))
    """
)


def run_core_only():
    blocked = json.dumps([*LAB_MODULES, *LAB_PACKAGES])
    process = subprocess.run(
        [sys.executable, "-c", HOOK + SCRIPT, blocked], capture_output=True, text=True, timeout=600, check=False
    )
    assert process.returncode == 0, process.stderr[-3000:]
    return json.loads(process.stdout.strip().splitlines()[-1])


def test_the_core_trains_saves_and_resumes_without_the_labs_packages():
    from sb3_fer.buffers import buffer_names

    result = run_core_only()
    assert result["attempts"] == []  # no sb3_fer module reached for a lab module or package
    assert result["lab_modules_loaded"] == []
    assert result["done"] == [
        *(f"stock SAC + {name}" for name in buffer_names()),
        "sb3_fer.SAC + FER",
        "sb3_fer.DQN + PER, n_steps=3",
        "save and load a model and a buffer",
        "learn_resumable on Pendulum-v1",
    ]


def test_the_hook_catches_a_core_module_that_imports_the_lab(tmp_path):
    # The contract's own check: an sb3_fer module that imports yaml is reported, not silently tolerated.
    script = HOOK + "\ntry:\n    import sb3_fer.zoo.hyperparams\nexcept ImportError:\n    pass\nprint(attempts)\n"
    blocked = json.dumps([m for m in (*LAB_MODULES, *LAB_PACKAGES) if m != "sb3_fer.zoo"])  # zoo importable, yaml not
    process = subprocess.run([sys.executable, "-c", script, blocked], capture_output=True, text=True, check=False)
    assert process.returncode == 0, process.stderr[-2000:]
    assert "-> yaml" in process.stdout
