"""How rl_zoo3 names a class inside a hyperparameter, and the YAML loader that reads it back safely.

A ``-conf`` module for rl_zoo3 writes ``replay_buffer_class`` as the string
``"get_class_by_name('module.Class')"`` (``class_reference``), which rl_zoo3 ``eval``s; a run's
config.yml written by rl_zoo3 holds classes as ``!!python/name:module.Class`` tags and its entry as an
``OrderedDict``. ``ConfigLoader`` reads those two tags and no other Python tag.
"""

from __future__ import annotations

import importlib
import re
from typing import Any

import yaml

# rl_zoo3 ``eval``s a string replay_buffer_class in the namespace of rl_zoo3.exp_manager, which
# imports rl_zoo3's own get_class_by_name; a class object instead ends up in rl_zoo3's config.yml as a
# python/name tag, on which rl_zoo3.enjoy fails (it tests ``"HerReplayBuffer" in replay_buffer_class``).
_CLASS_REFERENCE = re.compile(r"get_class_by_name\(\s*(['\"])([A-Za-z_][\w.]*)\1\s*\)")
_ORDERED_DICT_TAG = "tag:yaml.org,2002:python/object/apply:collections.OrderedDict"
_PYTHON_NAME_TAG = "tag:yaml.org,2002:python/name:"


def class_reference(cls: type) -> str:
    """``cls`` as a string that rl_zoo3 turns back into the class: ``"get_class_by_name('module.Class')"``."""
    return f"get_class_by_name({cls.__module__ + '.' + cls.__qualname__!r})"


def import_class(path: str, key: str) -> Any:
    """The object a dotted ``module.Name`` path names (``key``: the hyperparameter, for the error)."""
    module, _, name = path.rpartition(".")
    try:
        return getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError, ValueError) as error:
        raise ValueError(f"hyperparameter {key}: cannot import {path!r}: {error}") from None


def referenced_class(value: Any, key: str) -> Any:
    """The class a ``class_reference`` string names; any other value unchanged."""
    if isinstance(value, str) and (match := _CLASS_REFERENCE.fullmatch(value.strip())):
        return import_class(match.group(2), key)
    return value


class ConfigLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that also reads the two Python tags of rl_zoo3's config.yml: its entry, an
    ``OrderedDict`` of ``[key, value]`` pairs, and classes (``!!python/name:module.Class``), imported as
    a ``-conf`` module is; nothing else of Python's tags, which the safe loader refuses."""


def _construct_ordered_dict(loader: yaml.SafeLoader, node: yaml.Node) -> dict[str, Any]:
    if not isinstance(node, yaml.SequenceNode):
        raise yaml.constructor.ConstructorError(
            None, None, "expected the OrderedDict's [key, value] pairs", node.start_mark
        )
    (pairs,) = loader.construct_sequence(node, deep=True)  # apply:OrderedDict's one argument
    return dict(pairs)


def _construct_python_name(loader: yaml.SafeLoader, suffix: str, node: yaml.Node) -> Any:
    try:
        return import_class(suffix, "!!python/name")
    except ValueError as error:  # reported with the file and line, as a YAML error is
        raise yaml.constructor.ConstructorError(None, None, str(error), node.start_mark) from None


ConfigLoader.add_constructor(_ORDERED_DICT_TAG, _construct_ordered_dict)
ConfigLoader.add_multi_constructor(_PYTHON_NAME_TAG, _construct_python_name)
