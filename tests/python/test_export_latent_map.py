"""The latent map each INR decoder ships (`<decoder>/latent_map.json`, docs/sampling.md §7): listed in the
manifest, a PCA of the action's training codes, the codes and their sequences, the plausibility reference."""

import base64
import json

import numpy as np
import pytest

from fitted_run import FAST_FIT, make_run
from inrmotion.evaluate.plausibility import plausibility_sweep
from inrmotion.export.bundle import export_model
from inrmotion.export.files import sha256_file
from inrmotion.export.latent_map import pca_axes
from inrmotion.generative.fit import FitConfig, fit_run
from inrmotion.generative.gmm import GMMConfig
from inrmotion.generative.gmm_json import read_gmm_file
from inrmotion.train.run import load_run

QUIET = dict(log=lambda *a: None)


def decode(text, dtype, shape):
    return np.frombuffer(base64.b64decode(text), dtype=np.dtype(dtype).newbyteorder("<")).reshape(shape)


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    root = tmp_path_factory.mktemp("latent")
    run = make_run(root / "mlp", "mlp", seed=3)
    fit_run(run, FitConfig(**FAST_FIT, gmm=GMMConfig(max_components=3, max_attempts=2)), **QUIET)
    out = root / "models" / "m"
    manifest = export_model([run], out, **QUIET)
    return load_run(run), run, out, manifest


def test_listed_in_the_manifest_with_size_and_checksum(exported):
    _, _, out, manifest = exported
    ref = manifest["decoders"][0]["latent_map"]
    assert ref["file"] == "mlp/latent_map.json"
    assert (out / ref["file"]).stat().st_size == ref["bytes"] and sha256_file(out / ref["file"]) == ref["sha256"]


def test_codes_projection_and_reference_are_the_runs(exported):
    run, run_path, out, _ = exported
    data = json.loads((out / "mlp" / "latent_map.json").read_text())
    assert data["projection"] == "pca" and data["beta_dim"] == run.beta_dim
    ds = run.dataset
    mu = run.sequence_mu.detach().float().numpy()
    assert set(data["actions"]) == {n for a, n in enumerate(ds.action_names) if (ds.labels() == a).any()}
    for a, name in enumerate(ds.action_names):
        entry = data["actions"][name]
        idx = np.flatnonzero(ds.labels() == a)
        D = run.beta_dim
        codes = decode(entry["codes"], "float32", (len(idx), D))
        np.testing.assert_array_equal(codes, mu[idx, :D])  # the posterior means, exactly
        assert entry["lengths"] == [int(ds.sequences[i].length) for i in idx]
        assert entry["sources"] == [ds.sequences[i].source for i in idx]
        mean, axes = decode(entry["mean"], "float64", (D,)), decode(entry["axes"], "float64", (2, D))
        np.testing.assert_allclose(axes @ axes.T, np.eye(2), atol=1e-12)
        np.testing.assert_allclose(mean, codes.astype(np.float64).mean(0), atol=1e-12)
        # The axes are the top two principal directions: no unit direction orthogonal to them spreads the codes more.
        centred = codes.astype(np.float64) - mean
        var = (centred @ axes.T).var(axis=0)
        assert var[0] >= var[1] - 1e-12
        cov = centred.T @ centred / len(idx)
        top = np.linalg.eigvalsh(cov)[::-1][:2]
        np.testing.assert_allclose(var, top, rtol=1e-9, atol=1e-12)
        gmm = read_gmm_file(run_path / "gmm" / f"{name}.json")
        ref = plausibility_sweep(gmm, codes.astype(np.float64), np.array(entry["lengths"]), seeds=12).reference
        assert entry["plausibility_reference"] == ref


def test_pca_axes_deterministic_signs_and_degenerate_sets():
    rng = np.random.default_rng(0)
    x = rng.normal(size=(30, 8)) * np.array([5, 3, 1, 1, 1, 1, 1, 1])
    mean, axes, explained = pca_axes(x)
    for k in range(2):
        assert axes[k, np.argmax(np.abs(axes[k]))] > 0
    _, flipped, _ = pca_axes(-x)
    np.testing.assert_allclose(np.abs(flipped @ axes.T), np.eye(2), atol=1e-9)
    assert explained[0] > explained[1] > 0
    # One code (an action with a single sequence): the axes still form an orthonormal pair.
    _, one, ex1 = pca_axes(x[:1])
    np.testing.assert_allclose(one @ one.T, np.eye(2), atol=1e-12)
    assert ex1 == [0.0, 0.0]
    _, two, ex2 = pca_axes(x[:2])
    np.testing.assert_allclose(two @ two.T, np.eye(2), atol=1e-12)
    assert ex2[0] == pytest.approx(1.0) and ex2[1] == 0.0
