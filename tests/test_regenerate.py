"""``benchmarks/regenerate.py``: the committed reports are what their commands write today, its manifest
holds exactly the commands RESULTS.md quotes (as bash expands them) and every committed report folder,
and ``--check`` names each file that differs."""

import importlib.util
import sys
from pathlib import Path

import pytest
from PIL import Image

REPO = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("regenerate", REPO / "benchmarks" / "regenerate.py")
regenerate = importlib.util.module_from_spec(_spec)
sys.modules["regenerate"] = regenerate
_spec.loader.exec_module(regenerate)

# Two of the cheapest committed reports, of two algorithms (SAC, and DQN from three shards with a given
# threshold); `python benchmarks/regenerate.py --check` runs all of them.
CHECKED = ["benchmarks/results/pendulum-sac-20k/report", "benchmarks/results/cartpole-dqn-50k/report"]


@pytest.mark.parametrize("output", CHECKED)
def test_a_committed_report_is_what_its_command_writes(output):
    assert regenerate.check(regenerate.load_manifest(), [output]) == {output: []}


def test_the_manifest_holds_exactly_the_commands_results_quotes():
    quoted = regenerate.quoted_commands(regenerate.RESULTS.read_text())
    manifest = regenerate.load_manifest()
    by_output = {regenerate.output_of(argv): argv for argv in quoted}
    assert len(by_output) == len(quoted), "RESULTS.md quotes two commands for one output"
    assert sorted(set(by_output) - set(manifest)) == [], "quoted by RESULTS.md, not in the manifest"
    assert sorted(set(manifest) - set(by_output)) == [], "in the manifest, not quoted by RESULTS.md"
    for output, argv in by_output.items():
        assert manifest[output] == argv, output


def test_the_manifest_has_every_committed_report_folder_and_only_committed_outputs():
    manifest = regenerate.load_manifest()
    folders = {str(summary.parent.relative_to(REPO)) for summary in REPO.glob("benchmarks/results/**/summary.md")}
    assert folders <= set(manifest)
    assert all((REPO / output).exists() for output in manifest)


def test_quoted_shell_is_expanded_by_bash_and_never_run(tmp_path):
    shell = f"""R=benchmarks/results; DIRS=($R/lunarlander-dqn-100k/shard* $R/a-{{x,y}}-seed{{0,1}})
    touch {tmp_path}/ran; echo hi > {tmp_path}/redirected
    sb3-fer bench --algo sac -o {tmp_path}/bench
    sb3-fer report "${{DIRS[@]}}" --buffers "uniform per" -o $R/out"""
    shards = [f"benchmarks/results/lunarlander-dqn-100k/shard{name}" for name in ("0", "1", "2", "2-seed2")]
    pairs = [f"benchmarks/results/a-{arm}-seed{seed}" for arm in "xy" for seed in "01"]
    out = ["-o", "benchmarks/results/out"]
    assert regenerate.expand(shell) == [["report", *shards, *pairs, "--buffers", "uniform per", *out]]
    assert list(tmp_path.iterdir()) == []


def test_check_names_each_difference_and_regenerating_removes_it(tmp_path, capsys):
    output = tmp_path / "report"
    argv = ["report", "benchmarks/results/pendulum-sac-20k", "-o", str(output)]
    manifest = tmp_path / "manifest.yml"
    manifest.write_text(regenerate.yaml.safe_dump({str(output): argv}))
    flags = ["--manifest", str(manifest)]
    assert regenerate.main(flags) == 0
    assert regenerate.main([*flags, "--check"]) == 0
    # The same pixels in another PNG encoding (the matplotlib version in its text chunk, zlib's level)
    # are the same figure; a changed pixel, a changed number, a stale file and a missing one are not.
    (curves,) = output.glob("curves_*.png")
    with Image.open(curves) as image:
        pixels = image.copy()
    pixels.save(curves, compress_level=1)
    assert regenerate.main([*flags, "--check"]) == 0
    pixels.putpixel((0, 0), (1, 2, 3, 255))
    pixels.save(curves)
    summary = output / "summary.md"
    summary.write_text(summary.read_text().replace("-359.34", "-359.35"))
    (output / "runs.csv").unlink()
    (output / "stale.csv").write_text("env\n")
    capsys.readouterr()
    assert regenerate.main([*flags, "--check"]) == 1
    assert capsys.readouterr().out.splitlines() == [
        f"{output}/stale.csv: committed, not written any more",
        f"{output}/runs.csv: written, not committed",
        f"{output}/{curves.name}: pixels differ",
        f"{output}/summary.md: contents differ",
    ]
    assert regenerate.main(flags) == 0
    assert regenerate.main([*flags, "--check"]) == 0
    assert not (output / "stale.csv").exists()


def test_a_failing_command_is_one_line_and_leaves_the_committed_output(tmp_path, capsys):
    output = tmp_path / "report"
    output.mkdir()
    (output / "summary.md").write_text("committed\n")
    manifest = tmp_path / "manifest.yml"
    argv = ["report", str(tmp_path / "no-such-results"), "-o", str(output)]
    manifest.write_text(regenerate.yaml.safe_dump({str(output): argv}))
    assert regenerate.main(["--manifest", str(manifest)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and err.startswith(f"regenerate: sb3-fer report {tmp_path}/no-such-results")
    assert [p.name for p in output.iterdir()] == ["summary.md"]
    assert (output / "summary.md").read_text() == "committed\n"
