"""The committed model folder and the committed test vectors stay in step (so the TS tests never use stale
numbers), and the vectors are right by independent computation."""

import base64
import math
import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

from inrmotion.export.bundle import MB
from inrmotion.export.vectors import EDGE_SPANS, edge_vectors, gmm_format_vectors, is_tie, read_spans
from inrmotion.export.model_vectors import decoder_vectors, fk_vectors, load_manifest, sampling_vectors
from inrmotion.generative.prng import Xoshiro128

ROOT = Path(__file__).resolve().parents[2]
MODEL = ROOT / "public" / "models" / "default"
VECTORS = ROOT / "tests" / "vectors"
REGENERATE = "regenerate with: python -m inrmotion.export.vectors --model public/models/default --out tests/vectors"


@pytest.fixture(scope="module")
def manifest():
    return load_manifest(MODEL)


def _committed(name):
    return json.loads((VECTORS / name).read_text())


def test_committed_model_is_intact_and_within_budget(manifest):
    files = [manifest["skeleton"], manifest["real_samples"]] + [d["onnx"] for d in manifest["decoders"]] + \
        [g for d in manifest["decoders"] for g in d["gmm"].values()]
    for f in files:
        data = (MODEL / f["file"]).read_bytes()
        assert len(data) == f["bytes"] and hashlib.sha256(data).hexdigest() == f["sha256"], f["file"]
    total = sum(p.stat().st_size for p in MODEL.rglob("*") if p.is_file())
    assert total <= 15 * MB
    assert max(g["bytes"] for d in manifest["decoders"] for g in d["gmm"].values()) <= 2 * MB


def test_vectors_were_written_from_the_committed_model(manifest):
    for name in ("sampling.json", "fk.json", "decoder.json"):
        assert _committed(name)["model"] == manifest["name"], f"{name}: {REGENERATE}"


def test_sampling_vectors_are_current(manifest):
    fresh, old = sampling_vectors(MODEL, manifest)["cases"], _committed("sampling.json")["cases"]
    assert len(fresh) == len(old), REGENERATE
    for f, o in zip(fresh, old):
        for key in ("decoder", "action", "length", "seed", "clamped_length", "interval", "component", "u"):
            assert f[key] == o[key], (key, REGENERATE)
        for key, tol in (("beta", 1e-12), ("code", 1e-12), ("motion_first_frames", 1e-5), ("joints_first_frames", 1e-5)):
            np.testing.assert_allclose(f[key], o[key], rtol=0, atol=tol, err_msg=f"{key}: {REGENERATE}")


def test_gmm_format_vectors_are_current_and_cover_every_form():
    fresh, old = gmm_format_vectors(), _committed("gmm_formats.json")
    assert fresh["files"] == old["files"], REGENERATE
    assert [{k: c[k] for k in ("file", "interval", "component", "u")} for c in fresh["cases"]] == \
        [{k: c[k] for k in ("file", "interval", "component", "u")} for c in old["cases"]], REGENERATE
    for f, o in zip(fresh["cases"], old["cases"]):
        np.testing.assert_allclose(f["beta"], o["beta"], rtol=0, atol=1e-12, err_msg=REGENERATE)
    forms = {(d["format_version"], d.get("covariance", "full"), d.get("conditioning", "intervals"))
             for d in old["files"].values()}
    assert forms == {(3, "full", "intervals"), (3, "diag", "intervals"), (3, "full", "length"),
                     (3, "diag", "length"), (2, "diag", "intervals"), (1, "full", "intervals")}
    # the format-1/2 files are the format-3 interval files without the newer fields: the same samples
    by_file = {}
    for c in old["cases"]:
        by_file.setdefault(c["file"], []).append(c["beta"])
    assert by_file["format_1_full"] == by_file["full"] and by_file["format_2_diag"] == by_file["diag"]
    # length-conditional cases: the component weights depend on the length
    weights = {c["length"]: tuple(c["weights"]) for c in old["cases"] if c["file"] == "length_full"}
    assert weights[30] != weights[120]


def test_edge_vectors_are_current_and_right_by_hand():
    fresh, old = edge_vectors(), _committed("sampling_edges.json")
    assert fresh == old, REGENERATE
    for c in old["component_choice"]:  # the first running sum above u, else the last (a plain loop)
        sums = np.cumsum(c["weights"]).tolist()
        above = [k for k, s in enumerate(sums) if c["u"] < s]
        assert c["component"] == (above[0] if above else len(sums) - 1)
    for layout, spans in zip(old["interval_choice"], EDGE_SPANS):
        start = min(a for a, _ in spans)
        for i, chosen in enumerate(layout["intervals"]):
            n = start + i
            dist = {k: abs((a + b) / 2 - n) for k, (a, b) in enumerate(spans) if a <= n <= b}
            assert chosen == min(k for k, d in dist.items() if d == min(dist.values()))  # ties: lower index
    assert sum(len(layout["ties"]) for layout in old["interval_choice"]) >= 5
    files = gmm_format_vectors()["files"]
    assert all(is_tie(read_spans(files[c["file"]]), c["length"]) for c in old["sampled_ties"])


def test_sweep_vectors_are_current_and_cover_every_slider_length(manifest):
    from inrmotion.export.model_vectors import SWEEP_SEEDS, sweep_vectors

    fresh, old = sweep_vectors(MODEL, manifest)["rows"], _committed("sampling_sweep.json")["rows"]
    assert [r[:5] for r in fresh] == [r[:5] for r in old], REGENERATE
    np.testing.assert_allclose([r[5:] for r in fresh], [r[5:] for r in old], rtol=0, atol=1e-12, err_msg=REGENERATE)
    gmm_decoders = [d for d in manifest["decoders"] if "prior" not in d]
    expected = sum((a["max_length"] - a["min_length"] + 1) * len(SWEEP_SEEDS) for a in manifest["actions"])
    assert len(old) == expected * len(gmm_decoders)


def test_length_vectors_exercise_the_offset_bound():
    """gmm_formats.json's length files hold cases where |ℓ − μ_ℓk| > √3 σ_ℓk for the drawn component, so the
    browser's bound is pinned; the shipped sampling.json has a farthest-length case per action."""
    formats = _committed("gmm_formats.json")
    past = set()
    for c in formats["cases"]:
        g = formats["files"][c["file"]]
        if g.get("conditioning") != "length":
            continue
        comp = g["intervals"][0]["components"][c["component"]]
        ell = (c["clamped_length"] - g["length_standardisation"]["mean"]) / g["length_standardisation"]["scale"]
        if abs(ell - comp["length_mean"]) > math.sqrt(3) * comp["length_scale"]:
            past.add(c["file"])
    assert past == {"length_full", "length_diag"}
    lengths = {(c["decoder"], c["action"]) for c in _committed("sampling.json")["cases"]}
    assert len(lengths) >= 2 * 15


def test_decoder_and_fk_vectors_are_current(manifest):
    for build, name, key in ((decoder_vectors, "decoder.json", "motion"), (fk_vectors, "fk.json", "joints")):
        fresh, old = build(MODEL, manifest)["cases"], _committed(name)["cases"]
        assert len(fresh) == len(old), REGENERATE
        for f, o in zip(fresh, old):
            np.testing.assert_allclose(f[key], o[key], rtol=0, atol=1e-5, err_msg=f"{name}: {REGENERATE}")


def _sample_by_hand(g: dict, case: dict) -> str:
    """β and the code of one vector case recomputed from the raw GMM file dict with plain loops (decoding
    base64 here, not via the library); returns the file's covariance type."""
    dt = {"float16": "<f2", "float32": "<f4", "float64": "<f8"}[g["dtype"]]
    iv = g["intervals"][case["interval"]]
    length = case.get("clamped_length", case["length"])
    assert iv["start"] <= length <= iv["end"]
    weights = [comp["weight"] for comp in iv["components"]]
    by_length = g.get("conditioning") == "length"
    if by_length:  # docs/sampling.md §4b: w_k N(ℓ; μ_ℓk, σ_ℓk²), normalised
        ell = (length - g["length_standardisation"]["mean"]) / g["length_standardisation"]["scale"]
        dens = [w * math.exp(-0.5 * ((ell - c["length_mean"]) / c["length_scale"]) ** 2) / c["length_scale"]
                for w, c in zip(weights, iv["components"])]
        weights = [v / sum(dens) for v in dens]
        np.testing.assert_allclose(weights, case["weights"], rtol=0, atol=1e-12)
    rng = Xoshiro128(case["seed"])
    u = rng.uniform()
    c, k = 0.0, len(iv["components"]) - 1
    for i, w in enumerate(weights):
        c += w
        if u < c:
            k = i
            break
    assert (u, k) == (case["u"], case["component"])
    D = g["beta_dim"]
    covariance = g.get("covariance", "full")  # format 1 had full factors only
    mean = np.frombuffer(base64.b64decode(iv["components"][k]["mean"]), dt).astype(float)
    if by_length and "slope" in iv["components"][k]:  # the conditional mean shifts along the slope
        slope = np.frombuffer(base64.b64decode(iv["components"][k]["slope"]), dt).astype(float)
        d = ell - iv["components"][k]["length_mean"]
        bound = math.sqrt(3) * iv["components"][k]["length_scale"]  # §4b step 4: |d| ≤ √3 σ_ℓk
        mean = mean + slope * min(max(d, -bound), bound)
    eps = rng.normals(D)
    beta = []
    if covariance == "diag":
        scale = np.frombuffer(base64.b64decode(iv["components"][k]["scale"]), dt).astype(float)
        beta = [mean[i] + scale[i] * eps[i] for i in range(D)]
    else:
        packed, p = np.frombuffer(base64.b64decode(iv["components"][k]["cholesky"]), dt).astype(float), 0
        for i in range(D):
            s = 0.0
            for j in range(i + 1):
                s += packed[p] * eps[j]
                p += 1
            beta.append(mean[i] + s)
    assert beta == case["beta"]
    alpha = g["alpha_mean"]
    assert case["code"] == (beta + alpha if g["composition"] == "concat" else [b + a for b, a in zip(beta, alpha)])
    return covariance


def test_sampling_vectors_by_hand(manifest):
    """The shipped model's sampling cases and gmm_formats.json's small files, sampled by hand."""
    shipped = set()
    for case in _committed("sampling.json")["cases"]:
        dec = next(d for d in manifest["decoders"] if d["id"] == case["decoder"])
        shipped.add(_sample_by_hand(json.loads((MODEL / dec["gmm"][case["action"]]["file"]).read_text()), case))
    assert shipped == {"diag"}  # both decoders ship diagonal GMMs (docs/artifacts.md, "Size budget")
    formats = _committed("gmm_formats.json")
    small = {_sample_by_hand(formats["files"][case["file"]], case) for case in formats["cases"]}
    assert small == {"full", "diag"}  # the full factor's loop is checked here


def test_fk_vectors_by_hand():
    sk = json.loads((MODEL / "skeleton.json").read_text())
    cases = {c["name"]: c for c in _committed("fk.json")["cases"]}
    ident = cases["identity"]
    root = np.array(ident["motion"])[0, :3]
    pos = [root]
    for j in range(1, len(sk["parents"])):
        pos.append(pos[sk["parents"][j]] + np.array(sk["offsets"][j]))  # identity rotations: offsets add up
    np.testing.assert_allclose(ident["joints"][0], np.array(pos), atol=1e-12)
    # Gram-Schmidt of docs/artifacts.md on the non-orthonormal 6D input
    x = np.array(cases["random_6d"]["motion"])[:, 3:].reshape(-1, 6)
    a1, a2 = x[:, [0, 2, 4]], x[:, [1, 3, 5]]
    b1 = a1 / np.linalg.norm(a1, axis=1, keepdims=True)
    b2 = a2 - (b1 * a2).sum(1, keepdims=True) * b1
    b2 /= np.linalg.norm(b2, axis=1, keepdims=True)
    R = np.stack([b1, b2, np.cross(b1, b2)], axis=2)
    np.testing.assert_allclose(np.array(cases["random_6d"]["rotations"]).reshape(-1, 3, 3), R, atol=1e-12)
