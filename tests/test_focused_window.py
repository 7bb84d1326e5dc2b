import inspect
import math
import statistics

import numpy as np
import pytest

from sb3_fer.buffers.focused_window import FocusedWindow, truncated_half_normal_ages
from tests.helpers import chi_square_pvalue, half_normal_pmf


@pytest.mark.parametrize(
    ("n", "sigma"),
    [(1000, 1000 / 3), (1000, 100.0), (5000, 5000 / 10), (300, 1e4), (50, 1e9), (1000, 0.7)],
)
def test_ages_follow_truncated_half_normal(n, sigma):
    rng = np.random.default_rng(123)
    ages = truncated_half_normal_ages(n, sigma, 200_000, rng)
    assert ages.dtype == np.int64
    assert ages.min() >= 0 and ages.max() < n
    assert chi_square_pvalue(ages, half_normal_pmf(n, sigma)) > 1e-3


def test_truncation_does_not_pile_mass_on_oldest_row():
    # Clipping |Z| sigma at n - 1 would put ~P(|Z| > 1) = 32% on the oldest row for sigma = n.
    n = 100
    ages = truncated_half_normal_ages(n, float(n), 100_000, np.random.default_rng(0))
    share_oldest = np.mean(ages == n - 1)
    assert share_oldest == pytest.approx(half_normal_pmf(n, float(n))[-1], abs=0.002)


def test_limits_newest_only_and_uniform():
    rng = np.random.default_rng(1)
    assert np.all(truncated_half_normal_ages(1000, 1e-9, 10_000, rng) == 0)
    wide = truncated_half_normal_ages(1000, 1e12, 200_000, rng)
    assert chi_square_pvalue(wide, np.full(1000, 1e-3)) > 1e-3


def test_single_row():
    assert np.all(truncated_half_normal_ages(1, 0.1, 100, np.random.default_rng(0)) == 0)


def test_uses_global_numpy_state_by_default():
    np.random.seed(7)
    first = truncated_half_normal_ages(100, 30.0, 64)
    np.random.seed(7)
    assert np.array_equal(first, truncated_half_normal_ages(100, 30.0, 64))


@pytest.mark.parametrize("beta1", [0.0, -0.1, math.nan, math.inf, "wide", None, True])
def test_bad_beta1_is_refused_by_name(beta1):
    with pytest.raises((ValueError, TypeError), match="beta1"):
        FocusedWindow(beta1=beta1)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"d_kl_mid": -1.0}, "d_kl_mid"),
        ({"d_kl_mid": "median"}, "d_kl_mid"),
        ({"ratio_bounds": (2.0, 3.0)}, "ratio_bounds"),
        ({"ratio_bounds": (0.0, 3.0)}, "ratio_bounds"),
        ({"ratio_bounds": 3.0}, "ratio_bounds"),
        ({"kl_smoothing": 1.5}, "kl_smoothing"),
    ],
)
def test_bad_local_adjustment_parameters(kwargs, name):
    with pytest.raises((ValueError, TypeError), match=name):
        FocusedWindow(**kwargs)


def test_sigma_without_kl_is_general_sizing():
    window = FocusedWindow(beta1=0.25)
    assert window.sigma(1000) == pytest.approx(250.0)
    assert window.beta2(1000) == 0.0


def test_local_adjustment_eq17():
    window = FocusedWindow(beta1=0.5, d_kl_mid=2.0, ratio_bounds=(0.25, 4.0), kl_smoothing=1.0)
    window.report_kl(1.0)  # D_mid / D_KL = 2: window doubles
    assert window.sigma(100) == pytest.approx(100.0)
    assert window.beta2(100) == pytest.approx(0.5 * 100 * (2.0 / 1.0 - 1))
    window.report_kl(2.0)  # D_KL == D_mid: beta2 = 0 (the package's reading of the paper, docs/algorithm.md section 4)
    assert window.beta2(100) == pytest.approx(0.0)
    window.report_kl(1e-9)
    assert window.sigma(100) == pytest.approx(0.5 * 100 * 4.0)
    window.report_kl(0.0)
    assert window.sigma(100) == pytest.approx(0.5 * 100 * 4.0)
    window.report_kl(1e9)
    assert window.sigma(100) == pytest.approx(0.5 * 100 * 0.25)


def test_kl_is_smoothed_and_auto_median():
    window = FocusedWindow(beta1=1.0, d_kl_mid="auto", kl_smoothing=0.5, ratio_bounds=(0.1, 10.0))
    assert window.kl_mid is None and window.sigma(10) == pytest.approx(10.0)
    for kl in [1.0, 3.0, 2.0]:
        window.report_kl(kl)
    assert window.kl == pytest.approx((1.0 + 0.5 * 2.0) + 0.5 * (2.0 - 2.0))
    assert window.kl_mid == pytest.approx(2.0)
    assert window.ratio() == pytest.approx(2.0 / window.kl)


def test_auto_median_is_taken_once_per_report_and_equals_recomputing_it(monkeypatch):
    kl_window = 7  # small, so that the ring of recent KLs wraps
    window = FocusedWindow(beta1=0.5, d_kl_mid="auto", ratio_bounds=(0.1, 10.0), kl_window=kl_window)
    medians = []
    median = np.median
    monkeypatch.setattr(np, "median", lambda values: medians.append(1) or median(values))
    reported = np.random.default_rng(0).exponential(1.0, 40)
    for n, kl in enumerate(reported, start=1):
        window.report_kl(float(kl))
        recent = reported[max(0, n - kl_window) : n]
        expected = 0.5 * 100 * min(max(statistics.median(recent) / window.kl, 0.1), 10.0)
        for _ in range(3):  # sample() and the logged sigma and beta2 each read it
            assert window.sigma(100) == pytest.approx(expected, rel=1e-12)
        assert window.kl_mid == statistics.median(recent)
    assert len(medians) == len(reported)


def test_disabled_local_adjustment_ignores_reports():
    window = FocusedWindow(beta1=0.2, d_kl_mid=None)
    window.report_kl(10.0)
    assert window.sigma(50) == pytest.approx(10.0)


@pytest.mark.parametrize("bad", [math.nan, -1.0, math.inf])
def test_bad_kl_report_is_refused(bad):
    with pytest.raises(ValueError, match="batch_kl"):
        FocusedWindow().report_kl(bad)


def test_window_defaults_are_defined_once_for_the_window_and_both_fer_buffers():
    from gymnasium import spaces

    from sb3_fer.buffers import focused_window
    from sb3_fer.buffers.fer import FERDictReplayBuffer, FERReplayBuffer

    defaults = {
        "beta1": focused_window.DEFAULT_BETA1,
        "d_kl_mid": focused_window.DEFAULT_D_KL_MID,
        "ratio_bounds": focused_window.DEFAULT_RATIO_BOUNDS,
        "kl_smoothing": focused_window.DEFAULT_KL_SMOOTHING,
    }
    for cls in (FocusedWindow, FERReplayBuffer, FERDictReplayBuffer):
        parameters = inspect.signature(cls).parameters
        assert {name: parameters[name].default for name in defaults} == defaults, cls.__name__
        assert all(parameters[name].default is value for name, value in defaults.items()), cls.__name__
    box = spaces.Box(-1.0, 1.0, (1,), np.float32)
    window = FERReplayBuffer(10, box, box, device="cpu").window
    assert (window.beta1, window.d_kl_mid, window.ratio_bounds, window.kl_smoothing) == tuple(defaults.values())
    assert window.kl_window == focused_window.DEFAULT_KL_WINDOW
