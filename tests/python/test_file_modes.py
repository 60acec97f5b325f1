"""Files the CLI writes for the user get the mode the umask gives a new file (issue 30, item 9).

A temporary file renamed into place keeps mkstemp's private 0600: a run's checkpoint, config, summary and loss
plot and a generated .npz/.bvh/.glb were unreadable to anyone else under umask 022. Each command runs for real
under umask 022 (0644 / 0755 expected) and under 027 (0640 / 0750: the umask, not a fixed mode).
"""

import os
import stat
from pathlib import Path

import pytest

from inrmotion.cli import main
from inrmotion.evaluate.report import atomic_write_text as report_write


@pytest.fixture
def umask():
    previous = os.umask(0o022)
    try:
        yield os.umask
    finally:
        os.umask(previous)


def _modes(root: Path) -> dict:
    return {str(p.relative_to(root)): stat.S_IMODE(p.stat().st_mode) for p in sorted(root.rglob("*"))}


@pytest.mark.parametrize("mask", [0o022, 0o027])
def test_every_file_of_the_pipeline_gets_the_umask_mode(tmp_path, umask, mask):
    umask(mask)
    file_mode, dir_mode = 0o666 & ~mask, 0o777 & ~mask
    run, model, motions = tmp_path / "run", tmp_path / "model", tmp_path / "motions"
    assert main(["train", "--preset", "tiny", "--epochs", "2", "--out", str(run), "--no-progress"]) == 0
    assert main(["fit", "--run", str(run), "--samples", "4", "--min-sequences", "1", "--max-components", "1",
                 "--max-attempts", "1", "--d-min", "10", "--d-overlap", "0"]) == 0
    for ext in ("npz", "bvh", "glb"):
        assert main(["generate", "--run", str(run), "--action", "walk", "--length", "30",
                     "--out", str(motions / f"walk.{ext}")]) == 0
    assert main(["export", "--run", str(run), "--out", str(model), "--no-budget"]) == 0
    report_write(tmp_path / "reports" / "run.md", "# a report\n")  # evaluate's and ablations' writer
    written = {}
    for root in (run, model, motions, tmp_path / "reports"):
        written.update({f"{root.name}/{k}": v for k, v in _modes(root).items()})
    for name in ("run/config.json", "run/checkpoint.pt", "run/summary.json", "run/losses.png", "run/losses.jsonl",
                 "run/gmm/walk.json", "motions/walk.npz", "motions/walk.bvh", "motions/walk.glb",
                 "model/manifest.json", "model/mlp/decoder.onnx", "model/mlp/gmm/walk.json", "reports/run.md"):
        assert name in written, sorted(written)
    wrong = {k: oct(v) for k, v in written.items()
             if v != (dir_mode if (tmp_path / k).is_dir() else file_mode)}
    assert wrong == {}, f"expected {oct(file_mode)} / {oct(dir_mode)}"
    assert stat.S_IMODE(model.stat().st_mode) == dir_mode  # the renamed staging folder (mkdtemp: 0700)
