"""sb3_fer's algorithms show SB3's whole constructor, then their own keywords (``help()``, ``inspect``)."""

import inspect
import pydoc

import pytest
import stable_baselines3

import sb3_fer

SAC_FER_DEFAULTS = {
    "kl_coef": 0.0,
    "d_kl_max": 5.0,
    "window_kl": "mean",
    "kl_form": "full",
    "kl_scale": "none",
    "kl_diagnostics": None,
}


@pytest.mark.parametrize("name, own", [("SAC", SAC_FER_DEFAULTS), ("TD3", {}), ("DDPG", {}), ("DQN", {})])
def test_signature_is_sb3s_then_our_keywords(name, own):
    stock = list(inspect.signature(getattr(stable_baselines3, name)).parameters.values())
    ours = list(inspect.signature(getattr(sb3_fer, name)).parameters.values())
    # Parameters compare by name, kind, default and annotation: SB3's, in its order, whatever its version.
    assert ours[: len(stock)] == stock
    assert {"policy", "env", "learning_rate", "buffer_size", "batch_size", "gamma", "seed"} <= {p.name for p in ours}
    extra = ours[len(stock) :]
    assert {p.name: p.default for p in extra} == own
    assert all(p.kind is p.KEYWORD_ONLY for p in extra)


def test_sac_signature_says_what_its_constructor_does():
    signature = inspect.signature(sb3_fer.SAC)
    # Positional arguments reach SB3 in its order, ours by keyword.
    model = sb3_fer.SAC("MlpPolicy", "Pendulum-v1", 1e-3, 500, kl_coef=0.5, replay_buffer_class=sb3_fer.FERReplayBuffer)
    assert (model.learning_rate, model.buffer_size, model.kl_coef) == (1e-3, 500, 0.5)
    defaults = sb3_fer.SAC("MlpPolicy", "Pendulum-v1", buffer_size=100)
    for key in ("learning_starts", "batch_size", "tau", "gamma", "ent_coef", *SAC_FER_DEFAULTS):
        assert getattr(defaults, key) == signature.parameters[key].default, key
    with pytest.raises(TypeError):
        signature.bind("MlpPolicy", "Pendulum-v1", no_such_argument=1)
    with pytest.raises(TypeError, match="no_such_argument"):
        sb3_fer.SAC("MlpPolicy", "Pendulum-v1", no_such_argument=1)


def test_help_shows_the_whole_sac_signature():
    text = pydoc.render_doc(sb3_fer.SAC, renderer=pydoc.plaintext)
    (line,) = [line for line in text.splitlines() if line.lstrip(" |").startswith("SAC(")]
    assert "*args" not in line and "**kwargs" not in line
    for name in ("policy", "env", "learning_rate", "buffer_size", "_init_setup_model", *SAC_FER_DEFAULTS):
        assert f"{name}:" in line, name
