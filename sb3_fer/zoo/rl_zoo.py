"""The package's hyperparameter files as rl-baselines3-zoo reads a ``-conf`` Python module.

rl_zoo3 ``eval``s string values in its own namespace, where ``"fer"`` means nothing, and it builds
stock SB3 algorithms, whose constructors reject sb3-fer's own keys. So the modules
``sb3_fer.zoo.sac``/``td3``/``ddpg`` expose the YAML content with dicts instead of kwargs strings,
the buffer as ``"get_class_by_name('sb3_fer.buffers.fer.FERReplayBuffer')"`` (which rl_zoo3 evaluates
to the class, and which its config.yml keeps as a string that ``rl_zoo3.enjoy`` and ``sb3-fer train
-conf`` read back; see ``class_reference``), and without ``SB3_FER_ONLY_KEYS``: rl_zoo3 runs get FER
sampling (and eq. 17's window is inert, since stock SB3 reports no KL), but not the KL-distance term
of eq. 18.

The modules ``sb3_fer.zoo.<algo>_<buffer>`` (``sac_per``, ``td3_ere``, ``ddpg_cer``, ...) are the same
entries switched to another buffer, with that buffer's default arguments, as ``--buffer`` does for
``sb3-fer train``. Stock SB3 algorithms cannot feed PER's or LAP's priorities back (nor take LAP's
loss): those buffers warn once then.
"""

from __future__ import annotations

from typing import Any

from sb3_fer.buffers import get_buffer_class
from sb3_fer.zoo.hyperparams import SB3_FER_ONLY_KEYS, _evaluate, load_entries
from sb3_fer.zoo.references import class_reference


def rl_zoo_entry(entry: dict[str, Any], buffer: str | None = None) -> dict[str, Any]:
    """One YAML entry as rl_zoo3 needs it: buffer name -> class reference, kwargs strings -> dicts, no
    sb3-fer keys.

    ``buffer`` switches the entry to another registered buffer; the entry's buffer kwargs are then
    dropped (they belong to its own buffer), and a schedule over the run (ERE's ``anneal_timesteps``)
    is set to the entry's ``n_timesteps``.
    """
    converted = {key: value for key, value in entry.items() if key not in SB3_FER_ONLY_KEYS}
    if buffer is not None and buffer != converted.get("replay_buffer_class"):
        converted["replay_buffer_class"] = buffer
        converted.pop("replay_buffer_kwargs", None)
        run_length_kwarg = getattr(get_buffer_class(buffer), "run_length_kwarg", None)
        if run_length_kwarg is not None:
            converted["replay_buffer_kwargs"] = {run_length_kwarg: int(float(converted["n_timesteps"]))}
    for key in ("policy_kwargs", "replay_buffer_kwargs"):
        if key in converted:
            converted[key] = _evaluate(converted[key], key)
    if isinstance(converted.get("replay_buffer_class"), str):
        converted["replay_buffer_class"] = class_reference(get_buffer_class(converted["replay_buffer_class"]))
    return converted


def rl_zoo_hyperparams(algo: str, buffer: str | None = None) -> dict[str, dict[str, Any]]:
    """All entries of ``hyperparams/<algo>.yml`` converted by ``rl_zoo_entry``, keyed by env id."""
    return {env_id: rl_zoo_entry(entry, buffer) for env_id, entry in load_entries(algo).items()}
