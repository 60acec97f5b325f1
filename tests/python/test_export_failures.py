"""Export can't hurt the shipped model (issue 19, gap 1).

Failures injected *inside* staging — after some files of the new folder are already written — must leave an
existing --out folder byte for byte as it was and no staging folder behind; and ONNX-vs-torch parity is
checked on decoders whose output statistics are not the identity (non-zero means, scales and time slopes),
so a graph that drops the root's time-dependent term cannot pass.
"""

import copy
import errno
import hashlib
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import torch

from fitted_run import FAST_FIT, make_run
from inrmotion.cli import main
from inrmotion.errors import UserError
from inrmotion.export import bundle
from inrmotion.export.bundle import ExportConfig, export_model
from inrmotion.export.onnx_export import PARITY_FRAMES, PARITY_TOLERANCE, check_parity, export_decoder, onnx_session
from inrmotion.generative.fit import FitConfig, fit_run
from inrmotion.generative.gmm import GMMConfig
from inrmotion.train.checkpoint import load_checkpoint, save_checkpoint
from inrmotion.train.run import load_run

QUIET = dict(log=lambda *a: None)
ROOT_SLOPE = (0.02, 0.001, -0.03)  # metres per frame: at T = 60 the root's time term is 1.2 / 0.06 / 1.8 m


def _statistics(dim: int) -> dict:
    """Output statistics like a trained run's: non-zero means, non-unit scales, root slopes in mean and scale."""
    rng = np.random.default_rng(4)
    mean, scale = rng.normal(0, 0.5, dim), rng.uniform(0.3, 2.0, dim)
    mean_slope, scale_slope = np.zeros(dim), np.zeros(dim)
    mean_slope[:3], scale_slope[:3] = ROOT_SLOPE, (0.004, 0.0, 0.006)  # the 6D channels have zero slopes
    return {"output.mean": mean, "output.scale": scale, "output.mean_slope": mean_slope,
            "output.scale_slope": scale_slope}


def set_output_statistics(run_path: Path) -> None:
    """Give a make_run run's decoder non-identity output statistics (fit does not read the decoder)."""
    path = run_path / "checkpoint.pt"
    state = load_checkpoint(path)
    dim = state["decoder"]["output.mean"].shape[0]
    for key, value in _statistics(dim).items():
        state["decoder"][key] = torch.as_tensor(value, dtype=torch.float32)
    save_checkpoint(path, state)


def drop_root_time_term(decoder: torch.nn.Module) -> torch.nn.Module:
    """The regression the parity check must catch: an exported graph without the root's mean_slope·t."""
    mutant = copy.deepcopy(decoder)
    with torch.no_grad():
        mutant.output.mean_slope[:3] = 0
    return mutant


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("export-failures")
    cfg = FitConfig(**FAST_FIT, gmm=GMMConfig(max_components=2, max_attempts=2, covariance="diag"))
    paths = [make_run(root / "mlp", "mlp", seed=3), make_run(root / "transformer", "transformer", seed=4)]
    for p in paths:
        fit_run(p, cfg, **QUIET)
        set_output_statistics(p)
    return paths


@pytest.fixture
def shipped(runs, tmp_path):
    """An existing model folder at <tmp>/public/models/default, as a previous export left it."""
    out = tmp_path / "public" / "models" / "default"
    export_model(runs, out, **QUIET)
    return out


def _snapshot(folder: Path) -> dict:
    """Every file's bytes (by hash) and mode, and every directory: "byte for byte untouched"."""
    return {str(p.relative_to(folder)): (hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "dir",
                                         p.stat().st_mode, p.stat().st_mtime_ns)
            for p in sorted(folder.rglob("*"))}


def _assert_untouched(out: Path, before: dict) -> None:
    assert _snapshot(out) == before
    assert sorted(p.name for p in out.parent.iterdir()) == ["default"]  # no staging or .old folder left


def _staged_files(path: Path) -> list[str]:
    """The files already written in the staging folder that holds `path` (<staging>/<id>/decoder.onnx)."""
    staging = path.parent.parent
    assert staging.name.startswith(".default.export-"), staging  # really inside staging, not --out
    return sorted(str(p.relative_to(staging)) for p in staging.rglob("*") if p.is_file())


def test_statistics_are_not_the_identity(runs):
    """The fixture's point: the root's time term moves the output by metres at T = 60, so dropping it shows."""
    decoder = load_run(runs[0]).decoder
    code, t = torch.zeros(1, decoder.code_dim), torch.arange(60, dtype=torch.float32)
    with torch.no_grad():
        gap = (decoder(code, t) - drop_root_time_term(decoder)(code, t))[0, -1, :3].abs()
    np.testing.assert_allclose(gap.numpy(), np.abs(ROOT_SLOPE) * 59, rtol=1e-4)


@pytest.mark.parametrize("which", [0, 1], ids=["mlp", "transformer"])
def test_onnx_matches_torch_with_trained_like_statistics(runs, tmp_path, which):
    run = load_run(runs[which])
    path = tmp_path / "decoder.onnx"
    export_decoder(run.decoder, path, run.code_dim)
    parity = check_parity(run.decoder, path, run.code_dim)
    assert sorted(parity) == sorted(PARITY_FRAMES) and max(parity.values()) <= PARITY_TOLERANCE
    # independently of check_parity: other codes, a batch of 1 and of 5, the longest frame count
    session, rng = onnx_session(path), np.random.default_rng(11)
    for batch, frames in ((1, 60), (5, 200)):
        code = rng.normal(0, 2, (batch, run.code_dim)).astype(np.float32)
        t = np.arange(frames, dtype=np.float32)
        with torch.no_grad():
            ref = run.decoder(torch.from_numpy(code), torch.from_numpy(t)).numpy()
        got = session.run(["motion"], {"code": code, "t": t})[0]
        assert np.abs(got - ref).max() <= PARITY_TOLERANCE
        with torch.no_grad():  # the root's time term is in what was compared: metres at the last frame
            without = drop_root_time_term(run.decoder)(torch.from_numpy(code), torch.from_numpy(t)).numpy()
        assert np.abs(ref - without)[:, -1, :3].max() > 1.0


@pytest.mark.parametrize("which", [0, 1], ids=["mlp", "transformer"])
def test_parity_guard_rejects_a_graph_without_the_root_time_term(runs, tmp_path, which):
    run = load_run(runs[which])
    path = tmp_path / "decoder.onnx"
    export_decoder(drop_root_time_term(run.decoder), path, run.code_dim)
    # T = 1 has t = 0 only, where the term vanishes; the next frame count (17) must already fail
    with pytest.raises(UserError, match=rf"^{re.escape(str(path))}: ONNX differs from torch by \d\.\d\de\+?-?\d+ > 0.0001 at T = 17$"):
        check_parity(run.decoder, path, run.code_dim)


def test_parity_failure_inside_staging_leaves_the_folder_untouched(runs, shipped, monkeypatch, capsys):
    before = _snapshot(shipped)
    seen = {}

    def export_transformer_without_root_time_term(decoder, path, code_dim):
        if decoder.architecture == "transformer":  # the MLP's files are already staged by then
            seen["staged"] = _staged_files(path)
            decoder = drop_root_time_term(decoder)
        return export_decoder(decoder, path, code_dim)

    monkeypatch.setattr(bundle, "export_decoder", export_transformer_without_root_time_term)
    args = ["export", "--force", "--out", str(shipped), "--run", str(runs[0]), "--run", str(runs[1])]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "transformer/decoder.onnx: ONNX differs from torch by" in err and "at T = 17" in err, err
    assert {"skeleton.json", "real_samples.json", "mlp/decoder.onnx", "mlp/gmm/walk.json"} <= set(seen["staged"])
    _assert_untouched(shipped, before)


def test_size_budget_inside_staging_leaves_the_folder_untouched(runs, shipped, monkeypatch):
    before = _snapshot(shipped)
    seen = {}
    real_check = bundle.check_budget

    def check_budget_and_record(folder, cfg):
        seen["staged"] = sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file())
        return real_check(folder, cfg)

    monkeypatch.setattr(bundle, "check_budget", check_budget_and_record)
    with pytest.raises(UserError, match=r"^export: the folder would be \d+\.\d\d MB, over the 0\.1 MB budget"):
        export_model(runs, shipped, ExportConfig(budget_bytes=100_000), **QUIET)
    assert "manifest.json" in seen["staged"] and "transformer/decoder.onnx" in seen["staged"]  # everything staged
    _assert_untouched(shipped, before)


def test_a_write_failing_half_way_leaves_the_folder_untouched(runs, shipped, monkeypatch):
    """The 20th GMM copy hits a full disk (ENOSPC) after 19 files were copied and half of one written."""
    before = _snapshot(shipped)
    copied, real_copyfile = [], shutil.copyfile

    def copy_until_the_disk_is_full(src, dst):
        if len(copied) == 19:
            Path(dst).write_bytes(Path(src).read_bytes()[:100])
            raise OSError(errno.ENOSPC, "No space left on device", str(dst))
        copied.append(dst)
        return real_copyfile(src, dst)

    monkeypatch.setattr(bundle.shutil, "copyfile", copy_until_the_disk_is_full)
    with pytest.raises(OSError, match="No space left on device"):
        export_model(runs, shipped, **QUIET)
    assert len(copied) == 19 and all(".default.export-" in str(p) for p in copied)
    _assert_untouched(shipped, before)


def test_a_successful_export_after_failures_replaces_the_folder(runs, shipped):
    """The control: the same export without an injected failure does change the folder (a fresh `created`
    time can repeat within a second, so the folder is compared by inode and file set)."""
    (shipped / "stale.txt").write_text("left by an older export")
    inode = shipped.stat().st_ino
    export_model(runs, shipped, **QUIET)
    assert not (shipped / "stale.txt").exists() and shipped.stat().st_ino != inode
    assert sorted(p.name for p in shipped.parent.iterdir()) == ["default"]
