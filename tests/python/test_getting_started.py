"""docs/README.md, the getting-started page, walked end to end (issue 30).

Every command of the page's ```bash blocks runs in a scratch folder as a user would type it — `inrmotion …` in
this process (the same argv through the same main), the shell lines (mkdir, cp) through bash — with train's
epochs cut to 5 so the walk takes about a minute. The first line of each ```text block after a command block
must be printed (numbers may differ); the exported folders must be what the app verifies: every file's sha256
as the manifest says, and a decoder onnxruntime runs. `npm start` and `source …` are not run (the README's URL is
checked against scripts/start.sh in test_cli_messages.py; the e2e suite opens CLI-exported folders in Chromium).
"""

import contextlib
import hashlib
import io
import json
import re
import shlex
import subprocess
from pathlib import Path

import numpy as np
import pytest

from inrmotion.cli import main

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "README.md"
DEBIAN_BVH = Path("/usr/share/assimp/models/BVH")
NUMBER = r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?"


def blocks(text: str) -> list[tuple[str, list[str]]]:
    """[(language, lines)] of the page's fenced blocks, in order."""
    out, lang, lines = [], None, []
    for line in text.splitlines():
        if line.startswith("```"):
            if lang is None:
                lang, lines = line[3:].strip() or "text", []
            else:
                out.append((lang, lines))
                lang = None
            continue
        if lang is not None:
            lines.append(line)
    return out


def steps(text: str) -> list[tuple[list[str], str | None]]:
    """[(commands of a bash block, the first line it should print or None)]."""
    found, bl = [], blocks(text)
    for i, (lang, lines) in enumerate(bl):
        if lang != "bash":
            continue
        follow = bl[i + 1] if i + 1 < len(bl) and bl[i + 1][0] == "text" else None
        found.append(([ln for ln in lines if ln.strip()], follow[1][0] if follow and follow[1] else None))
    return found


def as_pattern(line: str) -> re.Pattern:
    parts = re.split(NUMBER, line.strip())
    return re.compile(NUMBER.join(re.escape(p) for p in parts))


def run(command: str, cwd: Path) -> str:
    words = shlex.split(command)
    if words[0] == "inrmotion":
        argv = words[1:]
        if argv[0] == "train":
            argv += ["--epochs", "5", "--no-progress"]  # the page's 150 / 100 epochs, cut for the suite
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = main(argv)
        assert rc == 0, f"`{command}` exited {rc}: {err.getvalue()[-2000:]}"
        return out.getvalue() + err.getvalue()
    done = subprocess.run(["bash", "-c", command], cwd=cwd, capture_output=True, text=True)
    assert done.returncode == 0, f"`{command}`: {done.stderr}"
    return done.stdout + done.stderr


def check_model_folder(folder: Path) -> dict:
    import onnxruntime as ort

    manifest = json.loads((folder / "manifest.json").read_text())
    entries = [manifest["skeleton"], manifest["real_samples"]]
    for d in manifest["decoders"]:
        entries += [d["onnx"], *d["gmm"].values()]
    for e in entries:
        data = (folder / e["file"]).read_bytes()
        assert len(data) == e["bytes"] and hashlib.sha256(data).hexdigest() == e["sha256"], e["file"]
    d = manifest["decoders"][0]
    session = ort.InferenceSession(str(folder / d["onnx"]["file"]), providers=["CPUExecutionProvider"])
    (motion,) = session.run(None, {"code": np.zeros((1, d["code_dim"]), np.float32),
                                   "t": np.arange(60, dtype=np.float32)})
    assert motion.shape == (1, 60, d["output_dim"]) and np.isfinite(motion).all()
    return manifest


@pytest.mark.slow
def test_the_getting_started_page_runs_as_written(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    walked = 0
    for commands, first_line in steps(PAGE.read_text()):
        runnable = [c for c in commands if not c.startswith(("npm ", "source "))]
        if not runnable:
            continue
        if any("/usr/share/assimp" in c for c in runnable) and not (DEBIAN_BVH / "01_01.bvh").is_file():
            pytest.skip("Debian's assimp-testmodels is not installed (the page's BVH step)")
        printed = "".join(run(c, tmp_path) for c in runnable)
        if first_line is not None:
            pattern = as_pattern(first_line)
            assert any(pattern.fullmatch(ln.strip()) for ln in printed.splitlines()), \
                f"docs/README.md says `{runnable[-1]}` prints\n  {first_line}\nbut it printed:\n{printed[-3000:]}"
        walked += len(runnable)
    assert walked >= 10
    first = check_model_folder(tmp_path / "public" / "models" / "first")
    assert len(first["actions"]) == 15
    bvh = check_model_folder(tmp_path / "public" / "models" / "bvh")
    assert sorted(a["name"] for a in bvh["actions"]) == ["climb", "jump"]
    assert (tmp_path / "walk.bvh").read_text().startswith("HIERARCHY")
