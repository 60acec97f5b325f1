"""Nothing a user has is ever lost to an `--out` (issue 30).

`inrmotion export --out DIR` used to replace whatever DIR was: a folder of the user's files, the folder of runs
it was exporting from, the run itself; `--out .` crashed and left hidden `..export-*` / `..old-*` folders. Each
case is run through the real CLI on a real fitted run, and the folder is compared file by file afterwards.
The same rule for the commands that write a file the user names (generate, data preview, recognizer train,
evaluate, ablations): an existing file is replaced only with --force, a folder never.
"""

import hashlib
import os
import shutil
from pathlib import Path

import pytest

from fitted_run import FAST_FIT, make_run
from inrmotion import outputs
from inrmotion.cli import main
from inrmotion.export.bundle import export_model
from inrmotion.export.files import staged_folder
from inrmotion.generative.fit import FitConfig, fit_run
from inrmotion.generative.gmm import GMMConfig

QUIET = dict(log=lambda *a: None)
ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    """A fitted run and one model folder exported from it (copied wherever a test needs an earlier export)."""
    root = tmp_path_factory.mktemp("out-safety")
    run = make_run(root / "runs" / "tiny", "mlp", seed=5)
    fit_run(run, FitConfig(**FAST_FIT, gmm=GMMConfig(max_components=1, max_attempts=1, covariance="diag")), **QUIET)
    model = root / "model"
    export_model([run], model, **QUIET)
    return run, model


def _snapshot(folder: Path) -> dict:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def _hidden(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if ".export-" in p.name or ".old-" in p.name)


def _refused(argv, capsys, *words) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err  # one line
    for w in words:
        assert w in err, err
    return err


def _export(run, out, *flags):
    return ["export", "--run", str(run), "--out", str(out), "--no-budget", *flags]


def test_refuses_a_folder_of_the_users_files(fitted, tmp_path, capsys):
    run, model = fitted
    mine = tmp_path / "some" / "folder"
    mine.mkdir(parents=True)
    for name, data in (("sheet.png", b"\x89PNG"), ("walk.npz", b"PK"), ("walk.bvh", b"HIERARCHY"), ("walk.glb", b"glTF")):
        (mine / name).write_bytes(data)
    for i in range(3):
        shutil.copytree(model, mine / f"model-{i}")
    before = _snapshot(mine)
    for flags in ((), ("--force",)):  # --force replaces an export, never a folder of other files
        _refused(_export(run, mine, *flags), capsys, f"--out {mine}: exists and is not an exported model folder",
                 "nothing was written")
        assert _snapshot(mine) == before and _hidden(mine.parent) == []


def test_refuses_the_folder_that_holds_the_run(fitted, tmp_path, capsys):
    run, _ = fitted
    runs = tmp_path / "runs"
    shutil.copytree(run, runs / "tiny")
    shutil.copytree(run, runs / "other")
    before = _snapshot(runs)
    _refused(_export(runs / "tiny", runs, "--force"), capsys, f"--out {runs}: holds the input run {runs / 'tiny'}",
             "would delete the run")
    assert _snapshot(runs) == before and _hidden(tmp_path) == []


def test_refuses_the_run_folder_itself(fitted, tmp_path, capsys):
    run, _ = fitted
    mine = shutil.copytree(run, tmp_path / "tiny")
    before = _snapshot(mine)
    _refused(_export(mine, mine, "--force"), capsys, f"--out {mine}: is the input run {mine}")
    assert _snapshot(mine) == before


def test_refuses_a_folder_holding_another_run(fitted, tmp_path, capsys):
    run, model = fitted
    other = shutil.copytree(run, tmp_path / "elsewhere")
    _refused(_export(run, other, "--force"), capsys, f"--out {other}: holds a training run (checkpoint.pt)")
    # A run hidden inside an otherwise genuine model folder is found too.
    nested = shutil.copytree(model, tmp_path / "model")
    shutil.copytree(run, nested / "backup-run")
    before = _snapshot(nested)
    _refused(_export(run, nested, "--force"), capsys, "holds a training run", "backup-run")
    assert _snapshot(nested) == before


@pytest.mark.parametrize("out", [".", ".."])
def test_refuses_the_current_folder_and_leaves_nothing_hidden(fitted, tmp_path, capsys, monkeypatch, out):
    run, _ = fitted
    work = tmp_path / "work"
    work.mkdir()
    (work / "notes.txt").write_text("mine")
    monkeypatch.chdir(work)
    before = _snapshot(tmp_path)
    _refused(_export(run, out, "--force"), capsys, f"--out {out}: is the current folder")
    assert _snapshot(tmp_path) == before and _hidden(work) == [] and _hidden(tmp_path) == []


def test_staged_folder_names_its_siblings_after_the_real_folder(tmp_path, monkeypatch):
    """`a/b/..` is the folder a: the siblings are `.a.export-*`, and a failure or a success leaves none."""
    (tmp_path / "a" / "b").mkdir(parents=True)
    (tmp_path / "a" / "old.txt").write_text("old")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(RuntimeError, match="half way"):
        with staged_folder(Path("a/b/..")) as tmp:
            assert tmp.parent == tmp_path and tmp.name.startswith(".a.export-")
            raise RuntimeError("half way")
    assert (tmp_path / "a" / "old.txt").read_text() == "old" and _hidden(tmp_path) == []
    with staged_folder(Path("a/b/..")) as tmp:
        (tmp / "new.txt").write_text("new")
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == ["new.txt"] and _hidden(tmp_path) == []


def test_replacing_an_export_needs_force_and_is_atomic(fitted, tmp_path, capsys):
    run, model = fitted
    out = shutil.copytree(model, tmp_path / "models" / "mine")
    (out / "stale.txt").write_text("left by the user in an exported folder")
    before, inode = _snapshot(out), out.stat().st_ino
    _refused(_export(run, out), capsys, f"--out {out}: already holds an exported model ('model')", "--force")
    assert _snapshot(out) == before and out.stat().st_ino == inode
    assert main(_export(run, out, "--force")) == 0
    assert out.stat().st_ino != inode and not (out / "stale.txt").exists() and (out / "manifest.json").is_file()
    assert sorted(p.name for p in out.parent.iterdir()) == ["mine"]  # no staging or old folder left


def test_new_and_empty_folders_need_no_flag(fitted, tmp_path):
    run, _ = fitted
    assert main(_export(run, tmp_path / "new" / "model")) == 0
    (tmp_path / "empty").mkdir()
    assert main(_export(run, tmp_path / "empty")) == 0
    assert (tmp_path / "new" / "model" / "manifest.json").is_file() and (tmp_path / "empty" / "manifest.json").is_file()


def test_the_shipped_model_needs_its_own_flag(fitted, tmp_path, capsys, monkeypatch):
    assert outputs.shipped_model_folder() == ROOT / "public" / "models" / "default"
    assert outputs.model_manifest(ROOT / "public" / "models" / "default")["name"] == "default"
    # The rule is exercised on a stand-in, so that a broken guard cannot overwrite the checkout's shipped model.
    run, model = fitted
    shipped = shutil.copytree(model, tmp_path / "public" / "models" / "default")
    monkeypatch.setattr(outputs, "shipped_model_folder", lambda: shipped)
    before = _snapshot(shipped)
    _refused(_export(run, shipped, "--force"), capsys, f"--out {shipped}: is the shipped model", "--replace-shipped")
    assert _snapshot(shipped) == before
    assert main(_export(run, shipped, "--force", "--replace-shipped")) == 0


def test_refuses_the_checkout(fitted, tmp_path, capsys, monkeypatch):
    run, _ = fitted
    checkout = tmp_path / "clone"
    (checkout / ".git").mkdir(parents=True)
    (checkout / "README.md").write_text("a clone")
    before = _snapshot(checkout)
    _refused(_export(run, checkout, "--force"), capsys, f"--out {checkout}: is a git checkout")
    monkeypatch.setattr(outputs, "repo_root", lambda: checkout)
    _refused(_export(run, tmp_path, "--force"), capsys, f"--out {tmp_path}: holds this checkout ({checkout})")
    _refused(_export(run, checkout, "--force"), capsys, f"--out {checkout}: is this checkout")
    assert _snapshot(checkout) == before


def test_refuses_a_file(fitted, tmp_path, capsys):
    run, _ = fitted
    (tmp_path / "model").write_text("a file")
    _refused(_export(run, tmp_path / "model", "--force"), capsys, "is a file, not a folder")
    assert (tmp_path / "model").read_text() == "a file"


# ---- the commands that write one file the user names ---------------------------------------------------------

def test_generate_replaces_an_existing_file_only_with_force(fitted, tmp_path, capsys):
    run, _ = fitted
    action = "walk"
    (tmp_path / "walk_001.bvh").write_text("a colleague's motion")
    argv = ["generate", "--run", str(run), "--action", action, "--length", "40", "--count", "2",
            "--out", str(tmp_path / "walk.bvh")]
    _refused(argv, capsys, f"--out {tmp_path / 'walk_001.bvh'}: already exists; pass --force")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["walk_001.bvh"]  # walk_000 was not written either
    assert main([*argv, "--force"]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["walk_000.bvh", "walk_001.bvh"]
    assert (tmp_path / "walk_001.bvh").read_text().startswith("HIERARCHY")
    (tmp_path / "folder.npz").mkdir()
    _refused(["generate", "--run", str(run), "--action", action, "--length", "40", "--out", str(tmp_path / "folder.npz"),
              "--force"], capsys, "is a folder; give a file name")


def test_data_preview_replaces_an_existing_sheet_only_with_force(tmp_path, capsys):
    sheet = tmp_path / "sheet.png"
    sheet.write_bytes(b"the user's own picture")
    _refused(["data", "preview", "--out", str(sheet)], capsys, f"--out {sheet}: already exists; pass --force")
    assert sheet.read_bytes() == b"the user's own picture"


def test_recognizer_train_and_evaluate_refuse_to_overwrite(tmp_path, capsys):
    rec = tmp_path / "rec.pt"
    rec.write_bytes(b"someone's recognizer")
    _refused(["recognizer", "train", "--out", str(rec), "--epochs", "1"], capsys,
             f"--out {rec}: already exists; pass --force")
    _refused(["recognizer", "train", "--out", str(tmp_path / "rec.json")], capsys, "give a name ending in .pt")
    (tmp_path / "rec2.json").write_text("{}")  # the sidecar of --out rec2.pt
    _refused(["recognizer", "train", "--out", str(tmp_path / "rec2.pt"), "--epochs", "1"], capsys,
             f"--out {tmp_path / 'rec2.json'}: already exists")
    reports = tmp_path / "reports"
    reports.mkdir()
    (reports / "tiny.md").write_text("last week's report")
    _refused(["evaluate", "--run", str(tmp_path / "runs" / "tiny"), "--out", str(reports)], capsys,
             f"report {reports / 'tiny.md'}: already exists; pass --force")
    (tmp_path / "ablations.md").write_text("mine")
    _refused(["ablations", "--out", str(tmp_path / "ablations.md")], capsys, "already exists; pass --force")
    assert rec.read_bytes() == b"someone's recognizer" and (reports / "tiny.md").read_text() == "last week's report"


def test_train_refuses_a_folder_of_other_files(fitted, tmp_path, capsys):
    _, model = fitted
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "thesis.tex").write_text("years of work")
    (mine / "config.json").write_text('{"not": "a run"}')
    _refused(["train", "--preset", "tiny", "--out", str(mine)], capsys,
             f"--out {mine}: holds files that are not a run's (thesis.tex)")
    assert (mine / "config.json").read_text() == '{"not": "a run"}'
    _refused(["train", "--preset", "tiny", "--out", str(model)], capsys, "holds an exported model, not a run")
