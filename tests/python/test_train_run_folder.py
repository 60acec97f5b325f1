"""A run is never lost: `inrmotion train` (the CLI entry point, as a user runs it) refuses to start over a
folder that holds a run, to --resume without a checkpoint, and to --resume with a changed config; each
refusal names the file or folder and what to do, and leaves every file of the run byte-for-byte as it was."""

import subprocess
import sys

import pytest

TRAIN = [sys.executable, "-m", "inrmotion", "train", "--preset", "tiny", "--epochs", "3", "--no-progress"]
RUN_FILES = ("losses.jsonl", "config.json", "checkpoint.pt")


def _train(out, *extra):
    return subprocess.run([*TRAIN, "--out", str(out), *extra], capture_output=True, text=True, timeout=300)


def _snapshot(folder):
    """Every file of the run folder: name -> bytes."""
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A finished 3-epoch tiny run and the bytes of its files right after training."""
    out = tmp_path_factory.mktemp("runs") / "tiny"
    done = _train(out)
    assert done.returncode == 0, done.stdout + done.stderr
    files = _snapshot(out)
    assert set(RUN_FILES) <= set(files), sorted(files)
    assert files["losses.jsonl"].count(b"\n") == 3
    return out, files


def _assert_untouched(out, before):
    after = _snapshot(out)
    assert sorted(after) == sorted(before)
    for name in before:
        assert after[name] == before[name], f"{name} changed"


def test_training_again_into_a_run_folder_refuses_and_keeps_the_run(run):
    out, before = run
    again = _train(out)
    assert again.returncode == 2, again.stdout + again.stderr
    msg = again.stderr.strip()
    assert msg.startswith(f"inrmotion train: error: {out}: already holds a run"), msg
    assert "--resume" in msg and "another --out folder" in msg
    assert len(msg.splitlines()) == 1, "one message, no traceback"
    _assert_untouched(out, before)


def test_resume_without_a_checkpoint_refuses_naming_it(tmp_path):
    out = tmp_path / "fresh"
    done = _train(out, "--resume")
    assert done.returncode == 2, done.stdout + done.stderr
    msg = done.stderr.strip()
    assert msg.startswith(f"inrmotion train: error: {out / 'checkpoint.pt'}: --resume given but there is no "
                          "checkpoint"), msg
    assert "start without --resume" in msg
    assert not (out / "config.json").exists() and not (out / "losses.jsonl").exists()


def test_resume_with_a_changed_config_refuses_naming_config_json(run):
    out, before = run
    changed = _train(out, "--resume", "--set", "loss.kl=0.5")
    assert changed.returncode == 2, changed.stdout + changed.stderr
    msg = changed.stderr.strip()
    assert msg.startswith(f"inrmotion train: error: {out / 'config.json'}: the run was started with a "
                          "different config"), msg
    assert "same preset/flags" in msg and "new --out folder" in msg
    _assert_untouched(out, before)
