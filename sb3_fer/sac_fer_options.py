"""SAC-FER's options, defined once: their names, types, defaults, checks and meaning.

``sb3_fer.SAC`` takes them as keyword arguments (its signature and ``help()`` are built from the
fields), the zoo knows them as the keys stock SB3 lacks (``sb3_fer.zoo.hyperparams.SB3_FER_ONLY_KEYS``),
every variant sets each of them (``sb3_fer.zoo.variants``) and ``sb3-fer tune`` asks them whether
there is an eq. 18 term to tune ``d_kl_max`` for. A field added here reaches all four.

The module imports neither torch nor SB3: the command line reads it for ``--help``, and a module
under ``sb3_fer.algorithms`` would import them through that package's ``__init__``.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any, Literal, get_args, get_type_hints

from sb3_fer.validation import check_choice, check_number

WindowKL = Literal["mean", "median", "clamped_mean"]
KLForm = Literal["full", "mean_only"]
KLScale = Literal["none", "ent_coef"]


@dataclass(frozen=True)
class SACFEROptions:
    """What ``sb3_fer.SAC`` adds to SB3's SAC with a FER buffer: eq. 18's term and eq. 17's input.

    Parameters
    ----------
    kl_coef : float
        Weight of the KL-distance term (``>= 0``). Default 0: no term. The paper's is 1 (it has no
        coefficient).
    d_kl_max : float
        ``D_KL,max``: per-sample clamp of the KL term, beyond which it gives no gradient (``> 0``;
        paper: 5).
    window_kl : {"mean", "median", "clamped_mean"}
        Statistic of the batch's per-sample KLs reported for eq. 17: the paper's mean, the median, or
        the mean of ``min(KL, d_kl_max)``.
    kl_form : {"full", "mean_only"}
        Distance rewarded by eq. 18: the paper's full ``KL(pi || pi_old)``, or only its mean part
        ``0.5 * sum(((mu - mu_old) / sigma_old) ** 2)``, which shrinking ``sigma`` cannot raise.
    kl_scale : {"none", "ent_coef"}
        ``"ent_coef"`` multiplies the eq. 18 term by SAC's (detached) entropy coefficient, so the
        exploration push fades with the temperature.
    kl_diagnostics : bool or None
        Whether to log the KL diagnostics ``fer/kl_mean``, ``fer/kl_median``,
        ``fer/kl_clamped_fraction``, ``fer/log_std_mean`` (and ``fer/kl_term`` with eq. 18), each a
        mean over the gradient steps of one ``train()``. ``None`` (default): where the behaviour
        policy is stored anyway, for eq. 18 or eq. 17; the window alone then stores nothing and
        trains exactly as stock SAC does. ``True``: with the window alone too, which then stores the
        behaviour policy for them (an actor forward per env step). ``False``: never. Changes no
        learning either way.

    Raises
    ------
    TypeError, ValueError
        A value of the wrong type, or out of range (``sb3_fer.validation``'s messages).
    """

    kl_coef: float = 0.0
    d_kl_max: float = 5.0
    window_kl: WindowKL = "mean"
    kl_form: KLForm = "full"
    kl_scale: KLScale = "none"
    kl_diagnostics: bool | None = None

    def __post_init__(self) -> None:
        # Frozen: the checked values (an int made a float) are written past the dataclass's __setattr__.
        object.__setattr__(self, "kl_coef", check_number("kl_coef", self.kl_coef, 0.0))
        object.__setattr__(self, "d_kl_max", check_number("d_kl_max", self.d_kl_max, 0.0, low_inclusive=False))
        check_choice("window_kl", self.window_kl, get_args(WindowKL))
        check_choice("kl_form", self.kl_form, get_args(KLForm))
        check_choice("kl_scale", self.kl_scale, get_args(KLScale))
        if self.kl_diagnostics is not None and not isinstance(self.kl_diagnostics, bool):
            raise TypeError(
                f"kl_diagnostics must be True, False or None, got {self.kl_diagnostics!r} "
                f"of type {type(self.kl_diagnostics).__name__}"
            )

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """The options' names, in definition order."""
        return tuple(field.name for field in fields(cls))

    @classmethod
    def learning_names(cls) -> tuple[str, ...]:
        """The options that can change what is learnt: all but ``DIAGNOSTIC_OPTIONS``, in definition order."""
        return tuple(name for name in cls.names() if name not in DIAGNOSTIC_OPTIONS)

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> SACFEROptions:
        """The options among ``values``'s keys (any other key ignored), the defaults for the rest."""
        return cls(**{name: values[name] for name in cls.names() if name in values})

    @classmethod
    def keyword_parameters(cls) -> list[inspect.Parameter]:
        """The options as keyword-only parameters, annotated and with their defaults, for a signature."""
        types = get_type_hints(cls)  # the annotations are strings under ``from __future__ import annotations``
        keyword = inspect.Parameter.KEYWORD_ONLY
        return [inspect.Parameter(f.name, keyword, default=f.default, annotation=types[f.name]) for f in fields(cls)]

    @classmethod
    def documentation(cls) -> str:
        """The entries of the Parameters section of this docstring, as indented there ("" under ``-OO``)."""
        parts = (cls.__doc__ or "").split("----------\n", 1)
        return parts[1].split("\n\n", 1)[0] + "\n" if len(parts) == 2 else ""

    def as_kwargs(self) -> dict[str, Any]:
        """The options as keyword arguments of ``sb3_fer.SAC``, every one of them."""
        return asdict(self)

    def changed(self) -> dict[str, Any]:
        """The options away from their defaults."""
        values = self.as_kwargs()
        return {field.name: values[field.name] for field in fields(self) if values[field.name] != field.default}

    @property
    def has_kl_term(self) -> bool:
        """Whether the actor loss has eq. 18's term (``kl_coef > 0``)."""
        return self.kl_coef > 0


# Options that only choose what is logged. The variants leave them out (they pin what is learnt), so
# that a run's recorded hyperparameters, and with them its checkpoints' settings, do not carry them.
DIAGNOSTIC_OPTIONS = frozenset({"kl_diagnostics"})
