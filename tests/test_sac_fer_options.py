"""SAC-FER's options are defined once (``SACFEROptions``) and read by the algorithm, the zoo, the variants and tune."""

import inspect
import json
import pydoc
import subprocess
import sys
from types import SimpleNamespace

import pytest

import sb3_fer
from sb3_fer.sac_fer_options import SACFEROptions
from sb3_fer.tuning.space import has_kl_term, search_space
from sb3_fer.zoo.hyperparams import SB3_FER_ONLY_KEYS
from sb3_fer.zoo.variants import VARIANTS

NAMES = ("kl_coef", "d_kl_max", "window_kl", "kl_form", "kl_scale", "kl_diagnostics")
# What the variants pin: all but the diagnostics flag, which changes no learning.
LEARNING_NAMES = NAMES[:-1]


def test_options_have_their_defaults_and_check_their_values():
    assert SACFEROptions.names() == NAMES
    assert SACFEROptions().as_kwargs() == {
        "kl_coef": 0.0,
        "d_kl_max": 5.0,
        "window_kl": "mean",
        "kl_form": "full",
        "kl_scale": "none",
        "kl_diagnostics": None,
    }
    assert SACFEROptions.learning_names() == LEARNING_NAMES
    options = SACFEROptions(kl_coef=1, window_kl="median")
    assert type(options.kl_coef) is float and options.has_kl_term and not SACFEROptions().has_kl_term
    assert options.changed() == {"kl_coef": 1.0, "window_kl": "median"}
    assert SACFEROptions.from_mapping({"d_kl_max": 2.0, "learning_rate": 1e-3}) == SACFEROptions(d_kl_max=2.0)
    for bad, error in [
        ({"kl_coef": -1.0}, ValueError),
        ({"d_kl_max": 0.0}, ValueError),
        ({"kl_coef": "1"}, TypeError),
        ({"window_kl": "max"}, ValueError),
        ({"kl_form": "half"}, ValueError),
        ({"kl_scale": None}, TypeError),
        ({"kl_diagnostics": 1}, TypeError),
        ({"kl_diagnostics": "yes"}, TypeError),
    ]:
        with pytest.raises(error, match=next(iter(bad))):
            SACFEROptions(**bad)


def test_sac_takes_the_options_as_keywords_and_keeps_them_as_attributes():
    extra = list(inspect.signature(sb3_fer.SAC).parameters.values())[-len(NAMES) :]
    assert extra == SACFEROptions.keyword_parameters()
    model = sb3_fer.SAC(
        "MlpPolicy",
        "Pendulum-v1",
        buffer_size=100,
        replay_buffer_class=sb3_fer.FERReplayBuffer,
        kl_form="mean_only",
        d_kl_max=2,
    )
    assert (model.kl_form, model.d_kl_max) == ("mean_only", 2.0)
    assert model.fer_options == SACFEROptions(kl_form="mean_only", d_kl_max=2.0)
    with pytest.raises(ValueError, match="kl_scale"):
        sb3_fer.SAC("MlpPolicy", "Pendulum-v1", buffer_size=100, kl_scale="temperature")


def test_help_of_sac_shows_the_options_documentation():
    text = pydoc.render_doc(sb3_fer.SAC, renderer=pydoc.plaintext)
    for line in SACFEROptions.documentation().splitlines():
        assert line.strip() in text


def test_zoo_key_set_is_the_options():
    assert SB3_FER_ONLY_KEYS == set(NAMES)


@pytest.mark.parametrize("name", sorted(VARIANTS))
def test_every_variant_sets_every_learning_option_to_a_valid_value(name):
    kwargs = VARIANTS[name].model_kwargs
    assert tuple(kwargs) == LEARNING_NAMES
    assert SACFEROptions(**kwargs).as_kwargs() == {**kwargs, "kl_diagnostics": None}


def test_tune_reads_kl_coef_and_its_default_from_the_options():
    assert not has_kl_term("sac", SimpleNamespace(model_kwargs={}))  # SACFEROptions' default, 0
    assert has_kl_term("sac", SimpleNamespace(model_kwargs={"kl_coef": 0.5}))
    assert not has_kl_term("td3", SimpleNamespace(model_kwargs={"kl_coef": 0.5}))
    with pytest.raises(ValueError, match="kl_coef"):
        has_kl_term("sac", SimpleNamespace(model_kwargs={"kl_coef": -1.0}))
    # What tune searches for SAC beyond FER's beta1 is an option, over values the option accepts.
    space = search_space("sac")
    tuned = set(space) - {"beta1"}
    assert tuned and tuned <= set(NAMES)
    for key in tuned:
        for bound in (space[key].low, space[key].high):
            assert getattr(SACFEROptions(**{key: bound}), key) == bound


# A new option, and a new default for kl_coef, given to SACFEROptions before anything reads it.
EXTENDED = """
import dataclasses, inspect, json
from types import SimpleNamespace
import sb3_fer.sac_fer_options as module

@dataclasses.dataclass(frozen=True)
class Extended(module.SACFEROptions):
    kl_coef: float = 1.0
    kl_extra: float = 0.5

module.SACFEROptions = Extended
import sb3_fer
from sb3_fer.tuning.space import has_kl_term
from sb3_fer.zoo.hyperparams import SB3_FER_ONLY_KEYS

fer = sb3_fer.FERReplayBuffer
model = sb3_fer.SAC("MlpPolicy", "Pendulum-v1", buffer_size=10, replay_buffer_class=fer, kl_extra=0.25)
defaults = {p.name: p.default for p in inspect.signature(sb3_fer.SAC).parameters.values() if p.name.startswith("kl_")}
try:
    import sb3_fer.zoo.variants
    variants = "imported"
except TypeError as error:
    variants = str(error)
print(json.dumps({
    "zoo": sorted(SB3_FER_ONLY_KEYS),
    "signature": defaults,
    "model": [model.kl_coef, model.kl_extra, model.fer_options.kl_extra],
    "tune": has_kl_term("sac", SimpleNamespace(model_kwargs={})),
    "variants": variants,
}))
"""


def test_an_option_added_to_the_dataclass_reaches_the_algorithm_zoo_tune_and_variants():
    done = subprocess.run([sys.executable, "-c", EXTENDED], capture_output=True, text=True, timeout=300, check=True)
    seen = json.loads(done.stdout.splitlines()[-1])
    assert seen["zoo"] == sorted([*NAMES, "kl_extra"])
    assert seen["signature"] == {
        "kl_coef": 1.0,
        "kl_form": "full",
        "kl_scale": "none",
        "kl_diagnostics": None,
        "kl_extra": 0.5,
    }
    assert seen["model"] == [1.0, 0.25, 0.25]
    assert seen["tune"] is True  # the new default kl_coef=1 has an eq. 18 term
    # The variants pin every option (so that they do not move with the defaults): a new one must be given a value.
    assert "kl_extra" in seen["variants"] and "_UNNAMED_OPTIONS" in seen["variants"]
