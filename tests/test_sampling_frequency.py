import subprocess
import sys

import numpy as np
import pytest

from sb3_fer.diagnostics import (
    buffer_age_sampler,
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
    narrow = imbalance(simulate_draw_counts(buffer_age_sampler("fer", n_rows, beta1=0.1), n_rows, 32, seed=0))
    third = imbalance(simulate_draw_counts(buffer_age_sampler("fer", n_rows, beta1=1 / 3), n_rows, 32, seed=0))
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
        buffer.update_priorities(samples.ids, rng.exponential(1.0, batch))
        np.add.at(counts, samples.ids % n_rows, 1)
    simulated = simulate_draw_counts(buffer_age_sampler(name, n_rows), n_rows, batch, seed=3)
    assert np.array_equal(counts, simulated)
    assert buffer.max_priority > 1.0  # the TD errors did move the priorities


def test_cli_sizes_every_extra_sampler_to_the_simulated_buffer(tmp_path, monkeypatch, capsys):
    """Every sampler is its buffer of N rows over N insertions (ERE's schedule, tgeom's scale, the trees)."""
    from sb3_fer.buffers import buffer_names
    from sb3_fer.cli.main import main
    from sb3_fer.diagnostics import age_samplers

    names = [name for name in buffer_names() if name != "uniform"]
    made = []
    factory = age_samplers.buffer_age_sampler

    def recording(name, capacity, **kwargs):
        made.append((name, capacity, kwargs))
        return factory(name, capacity, **kwargs)

    monkeypatch.setattr(age_samplers, "buffer_age_sampler", recording)
    monkeypatch.setattr("sb3_fer.diagnostics.buffer_age_sampler", recording)
    out = tmp_path / "freq.png"
    assert main(["sampling-frequency", "-N", "300", "--beta1", "0.3", "--samplers", *names, "-o", str(out)]) == 0
    assert made == [("fer", 300, {"beta1": 0.3}), *((name, 300, {}) for name in names)]
    printed = capsys.readouterr().out
    assert all(f"\n{name} " in printed for name in names) and out.stat().st_size > 10_000


def test_every_registered_buffer_is_a_sampler():
    from sb3_fer.buffers import buffer_names

    rng = np.random.default_rng(0)
    for name in buffer_names():
        sampler = buffer_age_sampler(name, 50)
        ages = np.concatenate([sampler(n_filled, 4, rng) for n_filled in range(1, 51)])
        assert ages.min() >= 0 and ages.max() < 50, name
    with pytest.raises(ValueError, match="n_filled = 1, 2, ..."):  # stateful, as the buffer
        buffer_age_sampler("fer", 50)(3, 4, rng)
