"""GMM fitting with collapse detection, and the GMM JSON format (docs/artifacts.md)."""

import json

import numpy as np
import pytest

from inrmotion.errors import UserError
from inrmotion.generative.gmm import GMMConfig, GMMFit, collapse_threshold, fit_gmm, is_collapsed
from inrmotion.generative.gmm_json import gmm_file_dict, parse_gmm_dict, read_gmm_file, write_json_atomic

FAST = GMMConfig(max_components=6, max_attempts=3)


def _clusters(rng, n_clusters, per, dim, sigma):
    centres = rng.normal(size=(n_clusters, dim)) * 3
    return (centres[:, None, :] + sigma * rng.normal(size=(n_clusters, per, dim))).reshape(-1, dim)


def test_is_collapsed_matches_brute_force():
    rng = np.random.default_rng(0)
    x, means = rng.normal(size=(300, 12)), rng.normal(size=(7, 12))
    dist = np.linalg.norm(means[:, None] - x[None], axis=2).min()
    assert is_collapsed(means, x, dist * 1.001) and not is_collapsed(means, x, dist * 0.999)
    assert collapse_threshold(x, 0.1) == pytest.approx(0.1 * np.linalg.norm(x, axis=1).mean())


def test_broad_data_keeps_all_components_first_try():
    x = np.random.default_rng(1).normal(size=(600, 8))
    fit = fit_gmm(x, FAST, seed=0)
    assert (fit.components, fit.attempts, fit.collapsed) == (6, 1, False)
    assert fit.weights.sum() == pytest.approx(1) and fit.population == 600


def test_tight_clusters_collapse_and_components_are_reduced():
    # 4 tight blobs: a component on one blob sits within 10 % of the average magnitude of its points.
    x = _clusters(np.random.default_rng(2), 4, 60, 10, sigma=0.02)
    threshold = collapse_threshold(x, 0.1)
    fit = fit_gmm(x, FAST, seed=0)
    assert not fit.collapsed and fit.components < 6 and fit.attempts > 3
    dist = np.linalg.norm(fit.means[:, None] - x[None], axis=2)
    assert dist.min() >= threshold  # the kept fit really is not collapsed
    # reproducible: the seeds are a deterministic sequence
    again = fit_gmm(x, FAST, seed=0)
    assert again.components == fit.components and np.array_equal(again.means, fit.means)


def test_json_round_trip_float32_and_float16(tmp_path):
    x = np.random.default_rng(3).normal(size=(400, 6)) @ np.diag([1, 2, 3, 0.5, 1, 4])
    fit = fit_gmm(x, GMMConfig(max_components=3, max_attempts=2), seed=0)
    alpha = np.linspace(-1, 1, 5)
    for dtype, tol in (("float32", 1e-6), ("float16", 2e-3)):
        d = gmm_file_dict("walk", "mlp", "concat", alpha, [(30, 90, fit), (80, 150, fit)], dtype=dtype)
        write_json_atomic(tmp_path / f"walk_{dtype}.json", d)
        g = read_gmm_file(tmp_path / f"walk_{dtype}.json")
        assert g.spans == [(30, 90), (80, 150)] and g.beta_dim == 6 and g.alpha_dim == 5
        iv = g.intervals[0]
        np.testing.assert_allclose(iv["means"], fit.means, rtol=tol, atol=tol)
        cov = np.einsum("kij,klj->kil", iv["cholesky"], iv["cholesky"])
        np.testing.assert_allclose(cov, fit.covariances, rtol=4 * tol, atol=4 * tol * np.abs(fit.covariances).max())
        assert np.allclose(np.triu(iv["cholesky"][0], 1), 0)
        assert iv["fit"] == {"components": fit.components, "attempts": fit.attempts, "population": 400,
                             "collapsed": False}


def test_non_pd_covariance_is_refused_before_writing(tmp_path):
    bad = GMMFit(weights=np.array([1.0]), means=np.zeros((1, 3)),
                 covariances=np.diag([1.0, -1e-3, 1.0])[None], components=1, attempts=1, collapsed=False,
                 population=10)
    with pytest.raises(UserError, match="interval 0 .*not positive definite"):
        gmm_file_dict("kick", "mlp", "concat", np.zeros(3), [(30, 60, bad)])
    tiny = GMMFit(weights=np.array([1.0]), means=np.zeros((1, 2)), covariances=np.diag([1.0, 1e-20])[None],
                  components=1, attempts=1, collapsed=False, population=10)
    with pytest.raises(UserError, match="rounded to float16"):  # L11 = 1e-10 underflows to 0 in float16
        gmm_file_dict("kick", "mlp", "concat", np.zeros(2), [(30, 60, tiny)], dtype="float16")


def _valid_dict():
    x = np.random.default_rng(4).normal(size=(200, 4))
    fit = fit_gmm(x, GMMConfig(max_components=2, max_attempts=1))
    return json.loads(json.dumps(gmm_file_dict("jump", "mlp", "concat", np.ones(4), [(30, 70, fit), (60, 99, fit)])))


@pytest.mark.parametrize("field,mutate,message", [
    ("dtype", lambda d: d.update(dtype="bfloat16"), "field 'dtype'"),
    ("mean", lambda d: d["intervals"][0]["components"][0].update(mean="AAAA"), r"intervals\[0\].components\[0\].mean"),
    ("cholesky", lambda d: d["intervals"][1]["components"][0].update(cholesky="%%%"), "not valid base64"),
    ("weight", lambda d: d["intervals"][0]["components"][0].update(weight=5.0), "sum to 1"),
    ("gap", lambda d: d["intervals"][1].update(start=75), "uncovered"),
    ("alpha", lambda d: d.update(alpha_mean=[1, 2]), "alpha_mean"),
    ("missing", lambda d: d.pop("intervals"), "'intervals' is missing"),
])
def test_corrupt_files_give_clear_errors(field, mutate, message):
    d = _valid_dict()
    parse_gmm_dict(d)
    mutate(d)
    with pytest.raises(UserError, match=message):
        parse_gmm_dict(d, source="gmm/jump.json")


def test_negative_diagonal_in_file_is_refused():
    import base64
    d = _valid_dict()
    packed = np.frombuffer(base64.b64decode(d["intervals"][0]["components"][0]["cholesky"]), "<f4").copy()
    packed[0] = -packed[0]
    d["intervals"][0]["components"][0]["cholesky"] = base64.b64encode(packed.tobytes()).decode()
    with pytest.raises(UserError, match="positive-definite"):
        parse_gmm_dict(d)


def test_diagonal_fit_is_sklearns_and_round_trips_as_scales(tmp_path):
    from sklearn.mixture import GaussianMixture

    x = np.random.default_rng(5).normal(size=(600, 6)) * np.linspace(0.5, 3, 6)
    cfg = GMMConfig(max_components=3, max_attempts=2, covariance="diag")
    fit = fit_gmm(x, cfg, seed=0)
    sk = GaussianMixture(3, covariance_type="diag", reg_covar=cfg.reg_covar, max_iter=cfg.max_iter,
                         random_state=0).fit(x)
    assert (fit.covariance, fit.components, fit.attempts) == ("diag", 3, 1)  # seed 0 is sklearn's fit
    np.testing.assert_allclose(fit.covariances, np.stack([np.diag(v) for v in sk.covariances_]))
    d = gmm_file_dict("walk", "mlp", "concat", np.zeros(4), [(30, 90, fit)], dtype="float32")
    assert d["covariance"] == "diag" and set(d["intervals"][0]["components"][0]) == {"weight", "mean", "scale"}
    write_json_atomic(tmp_path / "walk.json", d)
    g = read_gmm_file(tmp_path / "walk.json")
    assert g.covariance == "diag"
    chol = g.intervals[0]["cholesky"]
    assert np.count_nonzero(chol - np.stack([np.diag(np.diag(c)) for c in chol])) == 0  # diagonal factors
    np.testing.assert_allclose(chol ** 2, fit.covariances, rtol=1e-6, atol=1e-12)
    full = gmm_file_dict("walk", "mlp", "concat", np.zeros(4), [(30, 90, fit_gmm(x, GMMConfig(max_components=3)))])
    assert len(json.dumps(d)) < len(json.dumps(full))


def test_format_1_files_are_read_as_full_covariance():
    d = _valid_dict()
    assert d["format_version"] == 3 and d["covariance"] == "full" and d["conditioning"] == "intervals"
    d["format_version"] = 1
    del d["covariance"], d["conditioning"]
    g = parse_gmm_dict(d)
    assert g.covariance == "full" and g.intervals[0]["cholesky"].shape == (2, 4, 4)


def test_format_2_files_are_interval_files():
    d = _valid_dict()
    d["format_version"] = 2
    del d["conditioning"]
    assert parse_gmm_dict(d).conditioning == "intervals"


@pytest.mark.parametrize("mutate,message", [
    (lambda d: d.pop("covariance"), "field 'covariance' is missing"),
    (lambda d: d.update(covariance="tied"), "field 'covariance' is 'tied'"),
    # a diagonal file whose components carry full factors: the scales are missing
    (lambda d: d.update(covariance="diag"), r"intervals\[0\].components\[0\].scale: .*holds 0"),
])
def test_covariance_field_errors(mutate, message):
    d = _valid_dict()
    mutate(d)
    with pytest.raises(UserError, match=message):
        parse_gmm_dict(d, source="gmm/jump.json")
