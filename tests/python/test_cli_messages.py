"""A user's first hour (issue 30): every message says what happened and what to run next.

The parser imports no torch (a fast --help; the timing itself is `inrmotion bench cli`, docs/performance.md);
a misspelt flag gets its own command's usage; --set lists every settable field; the README's command lines
parse and its URL is the one `npm start` serves; a subset preset, a --window and a missing GMM are explained;
Ctrl-C in training ends with the resume line; HumanAct12's confusing refusals name the real problem.
"""

import json
import os
import re
import shlex
import signal
import subprocess
import sys
import time
from pathlib import Path

import joblib
import numpy as np
import pytest

from inrmotion.cli import build_parser, main
from inrmotion.data.preview import length_histogram

ROOT = Path(__file__).resolve().parents[2]
PY = sys.executable
DEBIAN_BVH = Path("/usr/share/assimp/models/BVH")


def _err(argv, capsys) -> str:
    assert main(argv) == 2
    return capsys.readouterr().err


# ---- a fast parser -------------------------------------------------------------------------------------------

def test_building_the_parser_imports_no_torch():
    code = ("import sys; from inrmotion.cli import build_parser; build_parser(); "
            "print([m for m in ('torch', 'sklearn', 'scipy', 'matplotlib', 'onnx', 'onnxruntime') if m in sys.modules])")
    out = subprocess.run([PY, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


@pytest.mark.parametrize("argv,usage,hint", [
    (["export", "--run", "r", "--out", "o", "--rnu", "x"], "usage: inrmotion export ", "--rnu → did you mean --run?"),
    (["data", "preview", "--out", "a.png", "--posse", "3"], "usage: inrmotion data preview ", "did you mean --poses?"),
    (["train", "--preset", "tiny", "--epoch", "3", "--bogus"], "usage: inrmotion train ", "unrecognized arguments: --bogus"),
])
def test_a_misspelt_flag_prints_its_own_commands_usage(capsys, argv, usage, hint):
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith(usage) and hint in err, err


def test_set_lists_every_settable_field_of_every_group(capsys):
    from inrmotion.train.cli import settable_fields
    from inrmotion.train.presets import get_preset

    err = _err(["train", "--set", "lr=0.01"], capsys)
    assert "config has no field 'lr'; did you mean optim.decoder_lr or optim.sequence_lr" in err
    fields = settable_fields(get_preset("default-mlp"))
    assert {"epochs", "max_sequences", "model.hidden", "optim.decoder_lr", "loss.kl"} <= set(fields)
    listed = err.split("settable: ", 1)[1].strip().split(", ")
    assert listed == fields


def test_help_states_the_config_defaults():
    """evaluate's parser keeps no copy of EvalConfig (it would import torch): its help must still be right."""
    from inrmotion.evaluate.protocol import EvalConfig
    from inrmotion.evaluate.recognizer_train import RecognizerTrainConfig

    parser = build_parser()
    sub = parser._subparsers._group_actions[0].choices
    helps = {a.dest: a.help for a in sub["evaluate"]._actions}
    ec = EvalConfig()
    assert f"(default {ec.replications})" in helps["replications"]
    assert f"(default {ec.diversity_pairs})" in helps["diversity_pairs"]
    assert f"(default {ec.multimodality_pairs})" in helps["multimodality_pairs"]
    assert f"(default {ec.seed})" in helps["seed"]
    train = sub["recognizer"]._subparsers._group_actions[0].choices["train"]
    helps = {a.dest: a.help for a in train._actions}
    rc = RecognizerTrainConfig()
    assert f"(default {rc.epochs})" in helps["epochs"] and f"(default {rc.batch_size})" in helps["batch_size"]
    assert f"(default {rc.lr:g})" in helps["lr"] and f"(default {rc.seed})" in helps["seed"]


# ---- the README ----------------------------------------------------------------------------------------------

def _command_lines(md: Path) -> list[str]:
    """The lines of the ```bash blocks that call the CLI (output blocks are ```text)."""
    lines, lang = [], None
    for raw in md.read_text().splitlines():
        if raw.startswith("```"):
            lang = (raw[3:].strip() or "text") if lang is None else None
            continue
        text = raw.split("  #", 1)[0].strip()
        if lang == "bash" and "inrmotion " in text:
            lines.append(text)
    return lines


@pytest.mark.parametrize("doc", ["README.md", "docs/README.md"])
def test_the_docs_command_lines_parse(doc):
    lines = _command_lines(ROOT / doc)
    assert len(lines) >= 8, lines
    parser = build_parser()
    parsed = 0
    for line in lines:
        for part in line.split("&&"):
            words = shlex.split(part)
            if "inrmotion" in words:
                words = words[words.index("inrmotion") + 1:]
            elif "-m" in words and words[words.index("-m") + 1] == "inrmotion":
                words = words[words.index("-m") + 2:]
            else:
                continue  # not the CLI (python -m inrmotion.<module> tools have their own parsers)
            try:
                parser.parse_args(words)
            except SystemExit as exit_:
                pytest.fail(f"{doc}: `{part.strip()}` does not parse (exit {exit_.code})")
            parsed += 1
    assert parsed >= 8


def test_the_readme_url_is_the_one_npm_start_serves():
    start = (ROOT / "scripts" / "start.sh").read_text()
    port = re.search(r'PORT="\$\{PORT:-(\d+)\}"', start).group(1)
    served = re.search(r"served at\s+(http://[\d.]+):\$\{PORT\}/", start).group(1) + f":{port}/"
    for doc in ("README.md", "docs/README.md"):
        urls = re.findall(r"http://(?:localhost|127\.0\.0\.1)(?::\d+)?/[^\s`)]*", (ROOT / doc).read_text())
        assert urls, doc
        for url in urls:
            assert url.startswith(served), f"{doc}: {url} is not what `npm start` serves ({served})"


# ---- a tiny run, trained for real ----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """`train --preset tiny` (its first 4 sequences: walks only) for a few epochs, fitted."""
    run = tmp_path_factory.mktemp("tiny") / "run"
    proc = subprocess.run([PY, "-m", "inrmotion", "train", "--preset", "tiny", "--epochs", "3", "--out", str(run),
                           "--no-progress"], capture_output=True, text=True, env={**os.environ, "PYTHONHASHSEED": "0"})
    assert proc.returncode == 0, proc.stderr
    assert main(["fit", "--run", str(run), "--samples", "4", "--min-sequences", "1", "--max-components", "1",
                 "--max-attempts", "1", "--d-min", "10", "--d-overlap", "0"]) == 0
    return run, proc.stdout


def test_train_says_when_a_preset_trains_on_a_subset(tiny):
    _, printed = tiny
    assert ("inrmotion train: note: the 'tiny' preset trains on the first 4 of 600 sequences (max_sequences=4): "
            "1 of 15 actions (walk); fit, generate and the app offer only these; train on every sequence with "
            "--set max_sequences=null") in printed, printed


def test_generate_explains_an_action_without_training_sequences(tiny, tmp_path, capsys):
    run, _ = tiny
    out = str(tmp_path / "m.npz")
    err = _err(["generate", "--run", str(run), "--action", "run", "--length", "40", "--out", out], capsys)
    assert (f"--action 'run': {run} had no training sequence of 'run' (the 'tiny' preset trained on the first 4 "
            "sequences only (--set max_sequences=null trains on all)), so fit made no GMM for it; this run can "
            "generate: walk") in err, err
    assert "inrmotion fit" not in err
    err = _err(["generate", "--run", str(run), "--action", "nosuch", "--length", "40", "--out", out], capsys)
    assert err.rstrip().endswith(f"--action 'nosuch' is not an action of {run}; this run can generate: walk"), err


def test_generate_names_the_length_conditional_gmm(tiny, tmp_path, capsys):
    run, _ = tiny
    assert main(["generate", "--run", str(run), "--action", "walk", "--length", "40", "--out",
                 str(tmp_path / "m.npz")]) == 0
    printed = capsys.readouterr().out
    assert "-> length-conditional GMM, component 0;" in printed and "interval" not in printed, printed


def test_evaluate_names_the_recognizer_command_for_the_runs_dataset(tiny, tmp_path, capsys):
    run, _ = tiny
    rec = tmp_path / "none.pt"
    err = _err(["evaluate", "--run", str(run), "--recognizer", str(rec), "--out", str(tmp_path)], capsys)
    assert f"`inrmotion recognizer train --run {run} --out {rec}`" in err, err


def test_ctrl_c_ends_with_the_resume_line(tmp_path):
    out = tmp_path / "run"
    argv = ["train", "--preset", "tiny", "--epochs", "400", "--checkpoint-every", "5", "--out", str(out),
            "--no-progress"]
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    proc = subprocess.Popen([PY, "-m", "inrmotion", *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env)
    log = out / "losses.jsonl"
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None:
        if (out / "checkpoint.pt").is_file() and log.is_file() and len(log.read_text().splitlines()) >= 7:
            break
        time.sleep(0.2)
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and "KeyboardInterrupt" not in stderr, stderr
    last = stderr.strip().splitlines()[-1]
    m = re.fullmatch(r"inrmotion train: stopped at epoch (\d+) of 400; the last checkpoint is epoch (\d+) "
                     rf"\({re.escape(str(out / 'checkpoint.pt'))}\); continue with `(.+)`", last)
    assert m, last
    stopped, saved = int(m.group(1)), int(m.group(2))
    assert saved % 5 == 0 and 5 <= saved <= stopped
    resume = shlex.split(m.group(3))
    assert resume == ["inrmotion", *argv, "--resume"]
    # The printed command continues the run: from the checkpoint's epoch, to the end.
    done = subprocess.run([PY, "-m", *resume[:1], *resume[1:]], capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr
    assert f"from epoch {saved} -> {out}" in done.stdout and "done, 400 epochs" in done.stdout, done.stdout


# ---- --window and the length histogram ------------------------------------------------------------------------

def test_one_length_gives_one_histogram_bin():
    assert length_histogram(np.full(12, 90)) == [(90, 90, 12)]
    assert length_histogram(np.array([40, 41, 41])) == [(40, 40, 1), (41, 41, 2)]
    bins = length_histogram(np.arange(30, 200))
    assert len(bins) == 8 and all(lo <= hi for lo, hi, _ in bins) and sum(c for *_, c in bins) == 170


@pytest.mark.skipif(not (DEBIAN_BVH / "01_01.bvh").is_file(), reason="Debian's assimp-testmodels is not installed")
def test_data_info_warns_that_window_removes_variable_length(tmp_path, capsys):
    (tmp_path / "jump").mkdir()
    (tmp_path / "jump" / "01_01.bvh").symlink_to(DEBIAN_BVH / "01_01.bvh")
    assert main(["data", "info", "--dataset", "bvh", "--path", str(tmp_path), "--window", "90"]) == 0
    out = capsys.readouterr().out
    assert "note: every sequence is 90 frames (--window 90): the model learns that one length" in out, out
    assert "90-89" not in out and re.search(r"^\s+90-90\s+7 ", out, re.M), out


# ---- HumanAct12's refusals ------------------------------------------------------------------------------------

def test_a_json_file_given_as_humanact12_is_named_json(tmp_path, capsys):
    path = tmp_path / "humanact12poses.pkl"
    path.write_text(json.dumps({"123": [1, 2]}))
    err = _err(["data", "info", "--dataset", "humanact12", "--path", str(path)], capsys)
    assert f"{path}: is JSON text, not a Python pickle; expected ACTOR's humanact12poses.pkl" in err, err


def test_an_all_zero_humanact12_file_says_the_joints_are_zero(tmp_path, capsys):
    data = {"poses": [np.zeros((10, 72), np.float32) for _ in range(12)],
            "joints3D": [np.zeros((10, 24, 3), np.float32) for _ in range(12)], "y": list(range(12))}
    path = tmp_path / "zeros.pkl"
    joblib.dump(data, path)
    err = _err(["data", "info", "--dataset", "humanact12", "--path", str(path)], capsys)
    assert "field 'joints3D' has head and pelvis 0.000 m apart on average (all joints span 0.000 m); the joints " \
           "are all zero; expected SMPL-24 joint positions in metres" in err, err
    assert "direction along" not in err
