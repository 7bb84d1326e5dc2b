"""benchmarks/critic_probe_reading.py: per-run means and the pre-registered verdicts, on a directory written by hand."""

import json

import pytest

from tests.helpers import load_benchmark_script


@pytest.fixture(scope="module")
def reading():
    return load_benchmark_script("critic_probe_reading")


def write_runs(directory, values):
    """``values[(buffer, seed)] = (q_bias_relative, loss_old, loss_recent, saturation, age, returns)``,
    each probe value constant over the steps 10000 (left out by --from-step 20000), 20000 and 30000."""
    (directory / "runs").mkdir(parents=True)
    results = ["env,algo,buffer,seed,step,return,wall"]
    diagnostics = ["env,algo,buffer,seed,step,name,value"]
    for (buffer, seed), (bias, old, recent, saturation, age, returns) in values.items():
        run = f"HalfCheetah-v5__td3__{buffer}__seed{seed}"
        (directory / "runs" / f"{run}.json").write_text(json.dumps({"run_id": run}))
        for step, ret in zip((0, 10000, 20000, 30000), returns):
            results.append(f"HalfCheetah-v5,td3,{buffer},{seed},{step},{ret},1.0")
        for step in (10000, 20000, 30000):
            early = step == 10000  # a value the reading must leave out
            named = {
                "probe/q_bias_relative": 99.0 if early else bias,
                "probe/critic_loss_old": old,
                "probe/critic_loss_recent": recent,
                "probe/saturation": saturation,
                "probe/age": age,
            }
            diagnostics += [f"HalfCheetah-v5,td3,{buffer},{seed},{step},{k},{v}" for k, v in named.items()]
    (directory / "results.csv").write_text("\n".join(results) + "\n")
    (directory / "diagnostics.csv").write_text("\n".join(diagnostics) + "\n")


def test_means_finals_and_verdicts(tmp_path, reading):
    values = {
        # FER: more over-estimation than every uniform seed, a loss ratio above only some, less saturation.
        ("fer", 0): (0.50, 4.0, 1.0, 0.1, 0.05, (0, 1, 2, 3)),
        ("fer", 1): (0.60, 1.0, 1.0, 0.2, 0.06, (0, 4, 5, 6)),
        ("fer", 2): (0.70, 1.5, 1.0, 0.3, 0.07, (0, 7, 8, 9)),
        ("uniform", 0): (0.10, 1.2, 1.0, 0.5, 0.5, (0, 1, 1, 1)),
        ("uniform", 1): (0.20, 1.2, 1.0, 0.6, 0.5, (0, 2, 2, 2)),
        ("uniform", 2): (0.30, 1.2, 1.0, 0.7, 0.5, (0, 3, 3, 3)),
    }
    write_runs(tmp_path, values)
    table = reading.run_values(tmp_path, from_step=20000).set_index(["buffer", "seed"])
    assert table.loc[("fer", 0), "probe/q_bias_relative"] == pytest.approx(0.50)  # step 10000's 99 left out
    assert table.loc[("fer", 0), "loss_ratio"] == pytest.approx(4.0)
    assert table.loc[("fer", 2), "final"] == pytest.approx((7 + 8 + 9) / 3)  # the last 3 evaluations
    lines = reading.read(table.reset_index(), "fer", "uniform")
    rows = {line.split(" | ")[0].lstrip("| "): line.split(" | ")[1:3] for line in lines[2:]}
    assert rows["H1 over-estimation (q_bias_relative)"] == ["9 of 9", "supported"]
    # Ratios 4.0, 1.0, 1.5 against 1.2 three times: 6 of 9 above, between 4 and 9.
    assert rows["H2 forgetting (loss old / recent)"] == ["6 of 9", "not shown either way"]
    assert rows["H3 saturation"] == ["0 of 9", "ruled out"]
    assert rows["precondition: age (lower)"] == ["9 of 9", "holds"]
    # Within FER, over-estimation rises with the final return: rho +1.
    assert lines[2].rstrip(" |").endswith("1.00")


def test_the_command_line_prints_the_tables(tmp_path, reading, capsys):
    values = {
        (buffer, seed): (0.1 * seed, 1.0, 1.0, 0.1, 0.1 if buffer == "fer" else 0.5, (0, 1, 2, seed))
        for buffer in ("fer", "uniform")
        for seed in range(2)
    }
    write_runs(tmp_path, values)
    assert reading.main([str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "| fer | 0 |" in out and "| precondition: age (lower) | 4 of 4 | holds |" in out
    assert reading.main([str(tmp_path), "--from-step", "50000"]) == 1
