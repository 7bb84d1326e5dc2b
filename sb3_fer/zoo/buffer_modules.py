"""``sb3_fer.zoo.<algo>_<buffer>``: an rl-baselines3-zoo ``-conf`` module for every registered buffer, made on import.

``python -m rl_zoo3.train --algo sac -conf sb3_fer.zoo.sac_per`` imports the module and reads its
``hyperparams``: the package's ``<algo>`` entries switched to that buffer with its default arguments
(``sb3_fer.zoo.rl_zoo.rl_zoo_hyperparams``), as ``--buffer`` does for ``sb3-fer train``. Importing
``sb3_fer.zoo`` adds :class:`BufferModuleFinder` to ``sys.meta_path``, which makes such a module for
every algorithm with a hyperparameter file and every registered buffer but ``fer`` (the plain
``sb3_fer.zoo.<algo>`` modules are the entries as shipped, FER's): a buffer registered with
``sb3_fer.register_buffer`` gets its modules without a file of its own.
"""

from __future__ import annotations

import importlib.abc
import importlib.util
import sys
from importlib.machinery import ModuleSpec
from types import ModuleType

_PREFIX = "sb3_fer.zoo."
_ALGORITHMS = ("ddpg", "dqn", "sac", "td3")  # the hyperparameter files (tests/test_zoo.py keeps them equal)


def parse_module_name(fullname: str) -> tuple[str, str] | None:
    """``(algo, buffer)`` of ``sb3_fer.zoo.<algo>_<buffer>``, or None for any other name."""
    if not fullname.startswith(_PREFIX):
        return None
    algo, separator, buffer = fullname[len(_PREFIX) :].partition("_")
    if not separator or algo not in _ALGORITHMS or buffer == "fer":
        return None
    from sb3_fer.buffers import buffer_names

    return (algo, buffer) if buffer in buffer_names() else None


class BufferModuleFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds and executes the ``sb3_fer.zoo.<algo>_<buffer>`` modules (no file behind them)."""

    def find_spec(self, fullname: str, path: object = None, target: object = None) -> ModuleSpec | None:
        if parse_module_name(fullname) is None:
            return None
        return importlib.util.spec_from_loader(fullname, self, origin=__name__)

    def create_module(self, spec: ModuleSpec) -> None:
        return None  # the default module

    def exec_module(self, module: ModuleType) -> None:
        from sb3_fer.buffers import get_buffer_class
        from sb3_fer.zoo.rl_zoo import rl_zoo_hyperparams

        parsed = parse_module_name(module.__name__)
        assert parsed is not None  # find_spec parsed it
        algo, buffer = parsed
        note = ""
        if hasattr(get_buffer_class(buffer), "update_priorities"):
            note = " Stock SB3 algorithms feed no priorities back: the buffer warns at its first sample()."
        module.__doc__ = (
            f"{algo.upper()} with the {buffer!r} buffer for rl-baselines3-zoo: "
            f"``python -m rl_zoo3.train --algo {algo} -conf {module.__name__}``.{note}"
        )
        module.hyperparams = rl_zoo_hyperparams(algo, buffer)  # type: ignore[attr-defined]


def install() -> None:
    """Add the finder to ``sys.meta_path`` once, after the file finders (a real file of that name wins)."""
    if not any(isinstance(finder, BufferModuleFinder) for finder in sys.meta_path):
        sys.meta_path.append(BufferModuleFinder())
