"""Which install extra provides a module the command line needs: ``pip install sb3-fer`` is the library alone.

The library (buffers, algorithms, checkpoint/resume) needs only SB3, torch, gymnasium, numpy, numba and
scipy. The command line, the zoo files, the benchmark envs, tuning and reports need the ``lab`` extra;
``bench --ray`` the ``ray`` extra, rl_zoo3 the ``zoo`` extra. A verb that reaches a module of a missing
extra says which ``pip install`` to run, in one line (``sb3_fer.cli.main``), instead of a traceback.
"""

from __future__ import annotations

# Top-level import name -> the extra whose requirement provides it (tests/test_extras.py keeps this in
# step with pyproject.toml).
EXTRA_OF_MODULE = {
    "yaml": "lab",
    "pandas": "lab",
    "optuna": "lab",
    "matplotlib": "lab",
    "tqdm": "lab",
    "rich": "lab",
    "tensorboard": "lab",
    "mujoco": "lab",
    "highway_env": "lab",
    "ale_py": "lab",
    "cv2": "lab",
    "Box2D": "lab",
    "ray": "ray",
    "rl_zoo3": "zoo",
}


def missing_extra(error: ModuleNotFoundError) -> str | None:
    """The one-line explanation of ``error`` when an extra provides the missing module, else None."""
    top = (error.name or "").split(".")[0]
    extra = EXTRA_OF_MODULE.get(top)
    if extra is None:
        return None
    return f"this needs the {extra!r} extra ({top} is not installed): pip install 'sb3-fer[{extra}]'"
