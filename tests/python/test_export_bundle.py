"""`inrmotion export`: the model folder (docs/artifacts.md), ONNX parity, atomicity and bad input."""

import base64
import hashlib
import json
import shutil
from pathlib import Path

import numpy as np
import onnx
import pytest
import torch

from fitted_run import FAST_FIT, make_run
from inrmotion.cli import main
from inrmotion.data.skeleton import Skeleton
from inrmotion.errors import UserError
from inrmotion.export.bundle import ExportConfig, check_budget, export_model
from inrmotion.export.files import staged_folder
from inrmotion.export.onnx_export import PARITY_FRAMES, onnx_session
from inrmotion.generative.fit import FitConfig, fit_run
from inrmotion.generative.gmm import GMMConfig
from inrmotion.generative.gmm_json import read_gmm_file
from inrmotion.train.run import load_run

QUIET = dict(log=lambda *a: None)


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    root = tmp_path_factory.mktemp("export")
    cfg = FitConfig(**FAST_FIT, gmm=GMMConfig(max_components=3, max_attempts=2))
    runs = [make_run(root / "mlp", "mlp", seed=1), make_run(root / "transformer", "transformer", seed=2)]
    for r in runs:
        fit_run(r, cfg, **QUIET)
    out = root / "models" / "default"
    manifest = export_model(runs, out, **QUIET)
    return runs, out, manifest


def _snapshot(folder: Path) -> dict:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def test_manifest_lists_every_file_with_size_and_checksum(exported):
    runs, out, manifest = exported
    on_disk = _snapshot(out)
    listed = ["skeleton.json", "real_samples.json"] + [d["onnx"]["file"] for d in manifest["decoders"]] + \
        [g["file"] for d in manifest["decoders"] for g in d["gmm"].values()] + \
        [d["latent_map"]["file"] for d in manifest["decoders"]]
    assert sorted(listed + ["manifest.json"]) == sorted(on_disk)
    entries = [manifest["skeleton"], manifest["real_samples"]] + [d["onnx"] for d in manifest["decoders"]] + \
        [g for d in manifest["decoders"] for g in d["gmm"].values()] + [d["latent_map"] for d in manifest["decoders"]]
    for e in entries:
        assert e["bytes"] == (out / e["file"]).stat().st_size and e["sha256"] == on_disk[e["file"]]
    # strict JSON (the browser's JSON.parse rejects NaN): the run's NaN reconstruction became null
    text = (out / "manifest.json").read_text()
    json.loads(text, parse_constant=lambda c: pytest.fail(f"non-strict JSON constant {c}"))
    assert manifest["decoders"][0]["training"]["reconstruction"]["mpjpe_global_m"] is None
    assert [d["id"] for d in manifest["decoders"]] == ["mlp", "transformer"]
    assert [d["composition"] for d in manifest["decoders"]] == ["concat", "add"]
    names = [a["name"] for a in manifest["actions"]]
    assert len(names) == 15 and all(set(d["gmm"]) == set(names) for d in manifest["decoders"])


def test_decoder_entries_and_gmm_ranges_match_the_runs(exported):
    runs, out, manifest = exported
    for run_path, d in zip(runs, manifest["decoders"]):
        run = load_run(run_path)
        assert (d["code_dim"], d["beta_dim"], d["alpha_dim"]) == (run.code_dim, run.beta_dim, run.alpha_dim)
        assert d["output_dim"] == 3 + 6 * d["num_joints"] == 93
        for a, act in enumerate(manifest["actions"]):
            g = read_gmm_file(out / d["gmm"][act["name"]]["file"])
            lengths = run.dataset.lengths()[run.dataset.labels() == a]
            assert (act["min_length"], act["max_length"]) == (lengths.min(), lengths.max())
            assert g.spans[0][0] == act["min_length"] and max(e for _, e in g.spans) == act["max_length"]
            # copied byte for byte from the run's fit
            assert (out / d["gmm"][act["name"]]["file"]).read_bytes() == \
                (run_path / "gmm" / Path(d["gmm"][act["name"]]["file"]).name).read_bytes()


def test_skeleton_and_real_samples(exported):
    runs, out, manifest = exported
    run = load_run(runs[0])
    sk = Skeleton.load(out / "skeleton.json")
    assert sk.joint_names == run.dataset.skeleton.joint_names and sk.parents == run.dataset.skeleton.parents
    sk_json = json.loads((out / "skeleton.json").read_text())
    assert (sk_json["fps"], sk_json["up"], sk_json["forward"], sk_json["units"]) == (30.0, "+y", "+z", "m")
    real = json.loads((out / "real_samples.json").read_text())
    per_action, real_kept = {}, {}
    for s in real["samples"]:
        per_action[s["action"]] = per_action.get(s["action"], 0) + 1
        real_kept[s["action"]] = real_kept.get(s["action"], 0) + ("real" in s["source"])
        joints = np.frombuffer(base64.b64decode(s["joints"]), "<f4").reshape(s["length"], 15, 3)
        idx = next(i for i, q in enumerate(run.dataset.sequences) if q.source == s["source"])
        np.testing.assert_allclose(joints, run.dataset.joints(idx), atol=1e-6)
    assert per_action == {a["name"]: 2 for a in manifest["actions"]}
    names = run.dataset.action_names
    for a, name in enumerate(names):  # un-augmented clips first
        available = sum("real" in q.source for q in run.dataset.sequences if q.action == a)
        assert real_kept[name] == min(2, available)


@pytest.mark.parametrize("which", [0, 1])
def test_onnx_matches_torch_at_every_frame_count(exported, which):
    runs, out, manifest = exported
    d = manifest["decoders"][which]
    path = out / d["onnx"]["file"]
    model = onnx.load(str(path), load_external_data=False)
    assert max(o.version for o in model.opset_import if o.domain in ("", "ai.onnx")) >= 18
    assert [i.name for i in model.graph.input] == ["code", "t"] and [o.name for o in model.graph.output] == ["motion"]
    assert not any(t.data_location == onnx.TensorProto.EXTERNAL for t in model.graph.initializer)  # one file
    assert not list(path.parent.glob("*.data"))
    assert not any(n.metadata_props for n in model.graph.node)  # exporter stack traces stripped (size budget)
    decoder = load_run(runs[which]).decoder
    session = onnx_session(path)
    rng = np.random.default_rng(9)
    for frames in PARITY_FRAMES:
        for batch in (1, 4):
            code = rng.normal(size=(batch, d["code_dim"])).astype(np.float32) * 2
            t = np.arange(frames, dtype=np.float32)
            got = session.run(["motion"], {"code": code, "t": t})[0]
            with torch.no_grad():
                ref = decoder(torch.from_numpy(code), torch.from_numpy(t)).numpy()
            assert got.shape == (batch, frames, 93)
            assert np.abs(got - ref).max() <= 1e-4, (frames, batch)
    assert all(v <= 1e-4 for v in d["onnx"]["parity_max_abs"].values())


def test_reexport_replaces_the_folder_atomically(exported, tmp_path):
    runs, out, _ = exported
    target = tmp_path / "m"
    shutil.copytree(out, target)
    (target / "stale.txt").write_text("from an older export")
    with pytest.raises(RuntimeError, match=r"^export failed half-way$"):  # the export's own error, not staging's
        with staged_folder(target) as tmp:
            (tmp / "half.json").write_text("{")
            raise RuntimeError("export failed half-way")
    assert (target / "stale.txt").exists() and not (target / "half.json").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["m"]  # no temporary sibling left behind
    with staged_folder(target) as tmp:
        (tmp / "new.json").write_text("{}")
    assert [p.name for p in target.iterdir()] == ["new.json"] and [p.name for p in tmp_path.iterdir()] == ["m"]


def test_budget_is_enforced(exported):
    _, out, _ = exported
    sizes = check_budget(out, ExportConfig())
    assert sizes["total"] == sum(p.stat().st_size for p in out.rglob("*") if p.is_file())
    with pytest.raises(UserError, match="over the 0.1 MB budget"):
        check_budget(out, ExportConfig(budget_bytes=100_000))
    with pytest.raises(UserError, match="per-action budget"):
        check_budget(out, ExportConfig(gmm_budget_bytes=1000))


def _corrupt_copy(src: Path, dst: Path, mutate) -> Path:
    shutil.copytree(src, dst)
    mutate(dst)
    return dst


def _negate_first_diagonal(run: Path):
    p = run / "gmm" / "walk.json"
    d = json.loads(p.read_text())
    c = d["intervals"][0]["components"][0]
    packed = np.frombuffer(base64.b64decode(c["cholesky"]), "<f2").copy()
    packed[0] = -abs(packed[0])
    c["cholesky"] = base64.b64encode(packed.tobytes()).decode()
    p.write_text(json.dumps(d))


def _stale_alpha(run: Path):
    p = run / "gmm" / "jump.json"
    d = json.loads(p.read_text())
    d["alpha_mean"][0] += 0.5
    p.write_text(json.dumps(d))


@pytest.mark.parametrize("case,message", [
    ("no_gmm", "has no fitted GMM for action 'walk'.*inrmotion fit"),
    ("corrupt_checkpoint", "cannot read the checkpoint"),
    ("non_pd", r"walk.json: field 'intervals\[0\].components\[0\].cholesky' is not a positive-definite"),
    ("stale_alpha", "jump.json: alpha_mean differs"),
    ("same_architecture", "decoder ids .* repeat"),
    ("no_config", "not a run folder"),
])
def test_bad_input_leaves_the_output_folder_unchanged(exported, tmp_path, capsys, case, message):
    runs, out, _ = exported
    target = tmp_path / "public" / "models" / "default"
    shutil.copytree(out, target)
    before = _snapshot(target)
    mlp = runs[0]
    if case == "no_gmm":
        bad = _corrupt_copy(mlp, tmp_path / "r", lambda r: (r / "gmm" / "walk.json").unlink())
        argv = [bad]
    elif case == "corrupt_checkpoint":
        bad = _corrupt_copy(mlp, tmp_path / "r", lambda r: (r / "checkpoint.pt").write_bytes(b"\x80\x02garbage"))
        argv = [runs[1], bad]
    elif case == "non_pd":
        argv = [_corrupt_copy(mlp, tmp_path / "r", _negate_first_diagonal)]
    elif case == "stale_alpha":
        argv = [_corrupt_copy(mlp, tmp_path / "r", _stale_alpha)]
    elif case == "same_architecture":
        argv = [mlp, mlp]
    else:
        argv = [tmp_path / "missing"]
    args = ["export", "--out", str(target), "--force"]
    for r in argv:
        args += ["--run", str(r)]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert pytest.importorskip("re").search(message, err), err
    assert _snapshot(target) == before
    assert sorted(p.name for p in target.parent.iterdir()) == ["default"]  # no temporary folder left
