"""The flags that ``train``, ``tune`` and ``bench`` share, defined once, importable without torch or SB3.

``sb3-fer --help`` builds every subcommand's parser; anything a parser needs must therefore be known
without importing the algorithms or buffers (which import torch: seconds). The checks that run a
verb import them.

Each ``add_*`` function adds one flag with every spelling it has anywhere (``-conf``, ``--conf-file``
and ``--conf`` alike); its arguments say only how a verb's flag differs: required or not, its default.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from collections.abc import Sequence
from importlib import metadata
from pathlib import Path

from sb3_fer.cli.errors import UserError
from sb3_fer.zoo.variants import get_variant, variant_names

# The keys of ``sb3_fer.algorithms.ALGOS`` (tests/test_cli_startup.py keeps the two equal).
ALGORITHMS = ("ddpg", "dqn", "sac", "td3")
# The names ``sb3_fer.buffers`` registers, in its order (tests/test_cli_startup.py keeps the two equal): the
# flags are checked against them before the registry's import, which imports torch.
BUFFERS = ("uniform", "fer", "ere", "cer", "per", "tgeom", "lap", "cuer")
# The device types ``torch.device`` accepts, as its error message lists them (tests/test_cli_startup.py
# keeps the two equal).
TORCH_DEVICE_TYPES = (
    *("cpu", "cuda", "ipu", "xpu", "mkldnn", "opengl", "opencl", "ideep", "hip", "ve", "fpga", "maia", "xla"),
    *("lazy", "vulkan", "mps", "meta", "hpu", "mtia", "privateuseone"),
)
_DEVICE = re.compile(r"([a-zA-Z_]+)(?::(0|[1-9][0-9]*))?")  # torch's own pattern: a type, an optional index

PARAMS_HELP = (
    'override hyperparameters, e.g. learning_starts:100 policy_kwargs:"dict(net_arch=[64])" '
    'replay_buffer_kwargs:"dict(beta1=0.2)" (replaces the entry\'s buffer kwargs, as in rl_zoo3). '
    "Shortcut: a key that is an argument of the buffer but not of the algorithm (beta1:0.2, d_kl_mid:auto, "
    "alpha:0.7 for per) is merged into the entry's replay_buffer_kwargs instead"
)


def add_algo_argument(parser: argparse.ArgumentParser, required: bool = True, shown_default: str | None = None) -> None:
    """``--algo``: one of ``ALGORITHMS`` (sb3_fer's classes).

    ``shown_default`` is only shown: bench leaves the flag None, to tell it from a ``--grid`` file's.
    """
    help_text = "algorithm (sb3_fer's classes)" + (f"; default {shown_default}" if shown_default else "")
    parser.add_argument("--algo", required=required, choices=ALGORITHMS, help=help_text)


def add_env_argument(parser: argparse.ArgumentParser, several: bool = False) -> None:
    """``--env``: one gymnasium id (required), or with ``several`` one or more (optional: a grid file may name them)."""
    if several:
        parser.add_argument("--env", nargs="+", metavar="ID", help="gymnasium env ids, e.g. Pendulum-v1 Hopper-v5")
    else:
        parser.add_argument(
            "--env", required=True, metavar="ID", help="gymnasium env id, e.g. Pendulum-v1, racetrack-v1"
        )


def add_conf_argument(parser: argparse.ArgumentParser, dest: str = "conf_file") -> None:
    """``-conf``, ``--conf-file`` (rl_zoo3's spelling) and ``--conf``: the hyperparameter source.

    ``dest`` is the attribute the verb reads: ``conf_file`` for train and tune (rl_zoo3's name, and the
    key of train's args.yml, which a rerun compares to resume a run), ``conf`` for bench.
    """
    parser.add_argument(
        "-conf",
        "--conf-file",
        "--conf",
        dest=dest,
        metavar="FILE",
        help="hyperparameter source: a .yml file, a run's config.yml or a module with `hyperparams` "
        "(default: the package's hyperparams/<algo>.yml)",
    )


def add_params_argument(parser: argparse.ArgumentParser, default: list[str] | None = None) -> None:
    """``-params``/``--hyperparams KEY:VALUE ...``; bench's default None tells "not given" from "given empty"."""
    parser.add_argument("-params", "--hyperparams", nargs="+", default=default, metavar="KEY:VALUE", help=PARAMS_HELP)


def add_n_timesteps_argument(parser: argparse.ArgumentParser, help_text: str, required: bool = False) -> None:
    """``-n``/``--n-timesteps``: training steps (per run, per trial: ``help_text`` says)."""
    parser.add_argument("-n", "--n-timesteps", type=int, required=required, help=help_text)


def add_eval_episodes_argument(parser: argparse.ArgumentParser, default: int | None, shown_default: int) -> None:
    """``--eval-episodes``; bench's ``default`` None tells it from a ``--grid`` file's (``shown_default`` is shown)."""
    parser.add_argument(
        "--eval-episodes", type=int, default=default, help=f"episodes per evaluation (default {shown_default})"
    )


def add_checkpoint_freq_argument(parser: argparse.ArgumentParser, detail: str) -> None:
    """``--checkpoint-freq K`` (default 10000; 0: none); ``detail`` says where they go and what resumes."""
    parser.add_argument(
        "--checkpoint-freq",
        type=int,
        default=10_000,
        metavar="K",
        help=f"checkpoint every K env steps (and on SIGTERM/SIGINT) {detail} (default 10000)",
    )


def add_checkpoint_dir_argument(parser: argparse.ArgumentParser, layout: str) -> None:
    """``--checkpoint-dir DIR``: checkpoints outside the results (``layout`` says where under DIR)."""
    parser.add_argument(
        "--checkpoint-dir",
        type=Path,
        metavar="DIR",
        help=f"keep checkpoints in {layout} instead (a scratch disk, ~/.cache): a rerun given the same "
        "--checkpoint-dir resumes from them even in a fresh clone that lost the unfinished runs",
    )


def add_run_arguments(parser: argparse.ArgumentParser, eval_episodes: int, verbose: int) -> None:
    """The flags of one training run that ``train`` and ``tune`` share (named as in rl_zoo3's ``train.py``)."""
    add_algo_argument(parser)
    add_env_argument(parser)
    add_conf_argument(parser)
    add_params_argument(parser, default=[])
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument("-f", "--log-folder", type=Path, default=Path("logs"), metavar="LOGDIR", help="default logs")
    add_eval_episodes_argument(parser, eval_episodes, eval_episodes)
    parser.add_argument("--n-envs", type=int, help="parallel training envs (default: the entry's n_envs or 1)")
    parser.add_argument("--device", default="auto", help="torch device (default auto)")
    parser.add_argument("-v", "--verbose", type=int, default=verbose, help=f"SB3 verbosity 0, 1 or 2 ({verbose})")


def check_run_arguments(args: argparse.Namespace) -> None:
    """Refuse values of ``add_run_arguments``' flags that SB3 would take without meaning them (one-line errors)."""
    if args.seed < 0:
        raise ValueError(f"--seed must be >= 0, got {args.seed}")
    if args.verbose not in (0, 1, 2):
        raise ValueError(f"-v/--verbose must be 0, 1 or 2, got {args.verbose}")
    if args.eval_episodes < 1:
        raise ValueError(f"--eval-episodes must be >= 1, got {args.eval_episodes}")
    if args.n_envs is not None and args.n_envs < 1:
        raise ValueError(f"--n-envs must be >= 1, got {args.n_envs}")
    check_device(args.device)


def check_device(device: str) -> None:
    """Refuse a ``--device`` that ``torch.device`` would refuse, without importing torch (seconds).

    A type torch does not build in is asked of torch itself when a package registers a backend with it
    (the ``torch.backends`` entry points, such as an ``npu`` plug-in), else refused.
    """
    if device == "auto":
        return
    match = _DEVICE.fullmatch(device)
    if match is not None and match.group(1) in TORCH_DEVICE_TYPES:
        return
    if match is not None and metadata.entry_points(group="torch.backends"):
        import torch as th

        try:
            th.device(device)
            return
        except (RuntimeError, ValueError):
            pass
    raise ValueError(f"--device must be a torch device (auto, cpu, cuda, cuda:0, mps), got {device!r}")


def check_buffer_names(flag: str, names: Sequence[str], case_sensitive: bool = False) -> None:
    """Refuse a name in ``names`` that is neither a buffer of :data:`BUFFERS` nor a SAC-FER variant.

    The registry takes names in any case (``train --buffer FER``); ``case_sensitive`` is bench's, whose run
    ids spell the name as given.
    """
    # A process that imported the registry already (``main()`` called after ``register_buffer``) may hold more.
    registry = sys.modules.get("sb3_fer.buffers.registry")
    known = list(dict.fromkeys([*BUFFERS, *(registry.buffer_names() if registry is not None else [])]))
    for name in names:
        if (name if case_sensitive else name.lower()) not in known and get_variant(name) is None:
            raise UserError(
                f"{flag}: unknown buffer {name!r}; choose from {', '.join(known)} "
                f"or the SAC-FER variants {', '.join(variant_names())}"
            )


def check_output_dir(flag: str, path: Path | str | None) -> None:
    """Refuse an output folder that cannot be one, naming the flag, before any work (nothing is created).

    It may not exist yet; then its nearest existing ancestor must be a directory that can be written.
    What only creating it can tell (a read-only file system, ``/proc``) is reported by ``main`` as an
    ``OSError``, in one line too.
    """
    if path is None:
        return
    path = Path(path)
    if path.exists():
        if not path.is_dir():
            raise ValueError(f"{flag} {str(path)!r} is a file, not a directory")
        return
    ancestor = path.parent
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise ValueError(f"{flag} {str(path)!r} cannot be created: {str(ancestor)!r} is a file, not a directory")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise ValueError(f"{flag} {str(path)!r} cannot be created: {str(ancestor)!r} is not writable")
