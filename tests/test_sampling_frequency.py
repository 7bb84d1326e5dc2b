import subprocess
import sys

import numpy as np
import pytest

from sb3_fer.diagnostics import (
    fer_age_sampler,
    imbalance,
    simulate_draw_counts,
    uniform_age_sampler,
    uniform_expected_counts,
)


def test_uniform_matches_eq13():
    n_rows, batch = 20_000, 32
    counts = simulate_draw_counts(uniform_age_sampler, n_rows, batch, seed=0)
    assert counts.sum() == n_rows * batch
    expected = uniform_expected_counts(n_rows, batch)
    # Independent check of the closed form against b * log(N / m) away from the ends.
    m = np.arange(1, n_rows + 1)
    np.testing.assert_allclose(expected[999:-999], batch * np.log(n_rows / m[999:-999]), rtol=0.02, atol=0.6)
    # Binned means (200 rows a bin) against eq. 13: Poisson noise of a bin mean is ~sqrt(f/200).
    binned = counts.reshape(-1, 200).mean(axis=1)
    binned_expected = expected.reshape(-1, 200).mean(axis=1)
    z = (binned - binned_expected) / np.sqrt(binned_expected / 200)
    assert np.abs(z).max() < 4.5
    assert np.mean(z) == pytest.approx(0.0, abs=0.3)


def test_fer_balances_old_and_new():
    n_rows = 20_000
    uniform = imbalance(simulate_draw_counts(uniform_age_sampler, n_rows, 32, seed=0))
    narrow = imbalance(simulate_draw_counts(fer_age_sampler(0.1), n_rows, 32, seed=0))
    third = imbalance(simulate_draw_counts(fer_age_sampler(1 / 3), n_rows, 32, seed=0))
    assert uniform["oldest/newest"] > 30
    assert narrow["oldest/newest"] < third["oldest/newest"] < uniform["oldest/newest"] / 3
    assert narrow["oldest/middle"] == pytest.approx(1.0, abs=0.1)


def test_cli_writes_png_and_prints_imbalance(tmp_path):
    out = tmp_path / "freq.png"
    result = subprocess.run(
        [sys.executable, "-m", "sb3_fer.cli.main", "sampling-frequency", "-N", "3000", "--beta1", "0.333", "-o", out],
        capture_output=True,
        text=True,
        check=True,
    )
    assert out.stat().st_size > 10_000 and out.read_bytes()[:4] == b"\x89PNG"
    assert "uniform" in result.stdout and "oldest/newest" in result.stdout


def test_cli_user_error_is_one_line(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "sb3_fer.cli.main", "sampling-frequency", "--beta1", "-1", "-o", tmp_path / "x.png"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0 and "--beta1" in result.stderr


@pytest.mark.parametrize("name", ["per", "lap"])
def test_the_prioritized_figure_samplers_are_the_buffers_fed_exponential_td_errors(name, monkeypatch):
    """Draw for draw what the buffer's own sample() + update_priorities() make with the same stream."""
    from gymnasium import spaces

    from sb3_fer.buffers import get_buffer_class
    from sb3_fer.diagnostics import AGE_SAMPLERS

    n_rows, batch = 200, 8
    box = spaces.Box(-1.0, 1.0, (1,), np.float32)
    buffer = get_buffer_class(name)(n_rows, box, box, device="cpu")
    buffer.priorities_fed_back = True
    rng = np.random.default_rng(3)
    monkeypatch.setattr(np.random, "random", rng.random)  # the tree draws its positions from np.random
    counts = np.zeros(n_rows, dtype=np.int64)
    row = np.zeros((1, 1), dtype=np.float32)
    for _ in range(n_rows):
        buffer.add(row, row, row, np.zeros(1), np.zeros(1), [{}])
        samples = buffer.sample(batch)
        buffer.update_priorities(samples.indices, rng.exponential(1.0, batch))
        np.add.at(counts, samples.indices % n_rows, 1)
    simulated = simulate_draw_counts(AGE_SAMPLERS[name](capacity=n_rows), n_rows, batch, seed=3)
    assert np.array_equal(counts, simulated)
    assert buffer.max_priority > 1.0  # the TD errors did move the priorities


def test_cli_sizes_every_extra_sampler_to_the_simulated_buffer(tmp_path, monkeypatch, capsys):
    """tgeom's scale, the trees of CUER, PER and LAP and ERE's schedule are the N rows drawn, not a default."""
    from sb3_fer.cli.main import main
    from sb3_fer.diagnostics import AGE_SAMPLERS

    names = ["ere", "cer", "per", "lap", "cuer", "tgeom"]
    made = {}

    def recording(name, factory):
        def make(**kwargs):
            made[name] = kwargs
            return factory(**kwargs)

        return make

    for name in names:
        monkeypatch.setitem(AGE_SAMPLERS, name, recording(name, AGE_SAMPLERS[name]))
    out = tmp_path / "freq.png"
    assert main(["sampling-frequency", "-N", "300", "--beta1", "0.3", "--samplers", *names, "-o", str(out)]) == 0
    sized = {"capacity": 300}
    assert made == {"ere": {"n_insertions": 300}, "cer": {}, "per": sized, "lap": sized, "cuer": sized, "tgeom": sized}
    printed = capsys.readouterr().out
    assert all(f"\n{name} " in printed for name in names) and out.stat().st_size > 10_000
