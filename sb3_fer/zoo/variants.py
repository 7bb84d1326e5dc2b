"""Named variants of SAC-FER: which of the paper's three parts (window, eq. 17, eq. 18) are on.

A variant is used wherever a buffer name is (``sb3-fer train --buffer``, ``sb3-fer bench --buffers``):
with ``--algo sac``, and with TD3, DDPG and DQN when it needs nothing only SAC has
(``Variant.needs_sac``: no eq. 17, no eq. 18), where it is its buffer and buffer arguments. With SAC
it selects its buffer, sets every SAC-FER option of ``sb3_fer.SAC`` that can change the learning (so
that it means the same whatever the defaults are; not ``kl_diagnostics``) and the buffer keys it
names, on top of the entry's own values (so ``beta1`` comes from the entry unless the variant fixes
it; an entry's ``uniform_share`` is dropped unless the variant names one, ``Variant.resets``).
``fer-paper`` is the paper's method; ``fer-window`` is the window alone: the package's ``fer`` entries
for SAC (since 0.2.0) and DDPG, and TD3's before they took half of each batch uniform (``fer-mix50``);
the others are the ablation arms and repair candidates of ``docs/sac-fer-variants.md``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from sb3_fer.sac_fer_options import SACFEROptions

# Buffer keys an entry may set that change what a variant is: one that does not name them returns them to
# the buffer's default (the window alone), whatever the entry says. Dropped rather than set to the default
# so that a variant resolves to the same keys, in the same order, as before TD3's entries named one.
RESET_KEYS = ("uniform_share",)


@dataclass(frozen=True)
class Variant:
    """A buffer plus the buffer and algorithm arguments that define one SAC-FER variant."""

    buffer: str
    description: str
    buffer_kwargs: dict[str, Any] = field(default_factory=dict)
    model_kwargs: dict[str, Any] = field(default_factory=dict)

    @property
    def needs_sac(self) -> bool:
        """Whether it has a part only ``sb3_fer.SAC`` has (eq. 17's ``d_kl_mid`` or eq. 18's ``kl_coef > 0``).

        A variant without one is its buffer and buffer arguments for TD3, DDPG and DQN (its SAC-FER
        options, all off, are SAC's only)."""
        return self.model_kwargs.get("kl_coef", 0.0) > 0 or self.buffer_kwargs.get("d_kl_mid") is not None

    @property
    def resets(self) -> tuple[str, ...]:
        """The entry's buffer keys this variant drops (:data:`RESET_KEYS` it does not name)."""
        return tuple(key for key in RESET_KEYS if key not in self.buffer_kwargs)


# What a variant gives the SAC-FER options it does not name: the paper's (D_max = 5, eq. 17 fed by the
# batch mean, the full KL, unscaled). Written out, not read from SACFEROptions' defaults, so that a
# variant means the same whatever those are.
_UNNAMED_OPTIONS = {"d_kl_max": 5.0, "window_kl": "mean", "kl_form": "full", "kl_scale": "none"}


def _sac(kl_coef: float, **named: Any) -> dict[str, Any]:
    """Every SAC-FER option that can change the learning (``SACFEROptions.learning_names``), checked:
    ``kl_coef``, ``named``, the rest ``_UNNAMED_OPTIONS``. The diagnostic ones (``kl_diagnostics``) are
    left to the entry, ``-params`` or their default.

    Raises
    ------
    TypeError
        ``SACFEROptions`` has an option that ``_UNNAMED_OPTIONS`` does not give a value: at import,
        so that a new option cannot silently take its default in every variant.
    """
    values = {"kl_coef": kl_coef, **_UNNAMED_OPTIONS, **named}
    missing = set(SACFEROptions.learning_names()) - values.keys()
    if missing:
        raise TypeError(f"no value for SAC-FER option(s) {sorted(missing)} in the variants: add to _UNNAMED_OPTIONS")
    return {name: value for name, value in SACFEROptions(**values).as_kwargs().items() if name in values}


VARIANTS: dict[str, Variant] = {
    "fer-paper": Variant(
        "fer",
        "the paper's SAC-FER: window, eq. 17 local adjustment fed by the batch mean KL, eq. 18 KL term",
        {"d_kl_mid": 1.0},
        _sac(kl_coef=1.0),
    ),
    "fer-window": Variant("fer", "the FER window only (general sizing)", {"d_kl_mid": None}, _sac(kl_coef=0.0)),
    "fer-eq17": Variant("fer", "window + eq. 17 local adjustment, no KL term", {"d_kl_mid": 1.0}, _sac(kl_coef=0.0)),
    "fer-eq18": Variant("fer", "window + eq. 18 KL term, no local adjustment", {"d_kl_mid": None}, _sac(kl_coef=1.0)),
    "fer-window-narrow": Variant(
        "fer",
        "window only, beta1 fixed at 1/9 (the width eq. 17 pins the paper's method to)",
        {"d_kl_mid": None, "beta1": 1.0 / 9.0},
        _sac(kl_coef=0.0),
    ),
}


# Repair candidates, defined before any of them was run: the ablation showed the eq. 18 term
# alone collapsing on racetrack (per-sample KLs past D_max for half the batch, ent_coef held high) and
# eq. 17 fed by the outlier-dominated batch mean pinning the window low on Pendulum.
VARIANTS.update(
    {
        "fer-robust": Variant(
            "fer",
            "repair candidate: eq. 17 fed by the batch median KL; eq. 18 on the mean shift only "
            "(no reward for shrinking the std), scaled by SAC's entropy coefficient",
            {"d_kl_mid": 1.0},
            _sac(kl_coef=1.0, window_kl="median", kl_form="mean_only", kl_scale="ent_coef"),
        ),
        "fer-weak-kl": Variant(
            "fer",
            "repair candidate: eq. 17 fed by the batch median KL; the paper's eq. 18 term at a tenth of its weight",
            {"d_kl_mid": 1.0},
            _sac(kl_coef=0.1, window_kl="median"),
        ),
    }
)


# Issue #37's repair candidates for TD3-FER (RESULTS 8.5), named before any of their runs: the window
# keeps beta1 (the entry's) and a share of each batch is drawn uniformly over all rows, since the critic
# probe (RESULTS 8.4) found FER's critic drifting on the rows its window leaves out. They need nothing
# only SAC has, so TD3, DDPG and DQN take them too.
VARIANTS.update(
    {
        f"fer-mix{round(100 * share)}": Variant(
            "fer",
            f"repair candidate: the window alone, with {share:.0%} of each batch uniform over all rows",
            {"d_kl_mid": None, "uniform_share": share},
            _sac(kl_coef=0.0),
        )
        for share in (0.5, 0.25)
    }
)

# The third, fer-tuned: the window with the beta1 of the best complete trial (0.187) of item 4's study
# (TD3 on HalfCheetah-v5, RESULTS 8.7), rounded to 2 significant digits, as RESULTS 8.5 fixed before
# the study ran.
VARIANTS["fer-tuned"] = Variant(
    "fer",
    "repair candidate: the window alone, beta1 0.19 (tuned for TD3 on HalfCheetah-v5)",
    {"d_kl_mid": None, "beta1": 0.19},
    _sac(kl_coef=0.0),
)


def variant_kwargs(name: str) -> dict[str, Any]:
    """Keyword arguments that make ``sb3_fer.SAC(policy, env, **variant_kwargs(name))`` the variant ``name``.

    ``replay_buffer_class`` is the variant's buffer class, ``replay_buffer_kwargs`` its buffer
    arguments (the buffer's defaults for the rest, e.g. ``beta1 = 1/3``), and the variant's SAC
    arguments (``kl_coef``, ``window_kl``, ...) follow. Raises ValueError for an unknown name.
    """
    from sb3_fer.buffers.registry import get_buffer_class  # imports torch: not for `sb3-fer train --help`

    variant = get_variant(name)
    if variant is None:
        raise ValueError(f"name must be one of {', '.join(VARIANTS)}; got {name!r}")
    return {
        "replay_buffer_class": get_buffer_class(variant.buffer),
        "replay_buffer_kwargs": dict(variant.buffer_kwargs),
        **variant.model_kwargs,
    }


def variant_names() -> list[str]:
    """Names of the variants, in definition order."""
    return list(VARIANTS)


def get_variant(name: str) -> Variant | None:
    """The variant called ``name``, or None when ``name`` is not a variant (e.g. a plain buffer name)."""
    return VARIANTS.get(name.lower()) if isinstance(name, str) else None
