"""The reference sampler (docs/sampling.md §4) against sklearn's own GaussianMixture."""

import warnings

import numpy as np
import pytest

from inrmotion.generative.gmm import GMMConfig, fit_gmm
from inrmotion.generative.gmm_json import gmm_file_dict, parse_gmm_dict
from inrmotion.generative.prng import Xoshiro128
from inrmotion.generative.sampler import (LengthClampedWarning, choose_component, sample_betas, sample_code,
                                          triangular_transform)


@pytest.fixture(scope="module")
def fitted():
    rng = np.random.default_rng(0)
    dim = 16
    a = rng.normal(size=(dim, dim)) * 0.4
    x = np.concatenate([rng.normal(size=(500, dim)) @ a + 3, rng.normal(size=(700, dim)) * 0.7 - 2])
    fit = fit_gmm(x, GMMConfig(max_components=4, max_attempts=2), seed=0)
    d = gmm_file_dict("walk", "mlp", "concat", np.arange(5) / 10, [(30, 80, fit), (70, 150, fit)])
    return fit, parse_gmm_dict(d), d


def test_samples_match_sklearn_log_likelihood(fitted):
    fit, gmm, _ = fitted
    sk = fit.as_sklearn()
    n = 3000
    ours = sk.score_samples(sample_betas(gmm, 0, n, seed=100))
    theirs = sk.score_samples(sk.sample(n)[0])
    se = np.sqrt(ours.var() / n + theirs.var() / n)
    assert abs(ours.mean() - theirs.mean()) < 4 * se
    # The test has power: transposing the Cholesky factor (a classic bug) is detected.
    iv = gmm.intervals[0]
    wrong = []
    for s in range(n):
        g = Xoshiro128(100 + s)
        k = choose_component(iv["weights"], g.uniform())
        wrong.append(iv["means"][k] + iv["cholesky"][k].T @ g.normals(gmm.beta_dim))
    assert theirs.mean() - sk.score_samples(np.array(wrong)).mean() > 10 * se
    # and component frequencies follow the weights
    ks = [choose_component(iv["weights"], Xoshiro128(s).uniform()) for s in range(n)]
    np.testing.assert_allclose(np.bincount(ks, minlength=fit.components) / n, fit.weights, atol=0.03)


def test_triangular_transform_is_mu_plus_L_eps():
    rng = np.random.default_rng(1)
    L = np.tril(rng.normal(size=(9, 9)))
    mu, eps = rng.normal(size=9), rng.normal(size=9)
    np.testing.assert_allclose(triangular_transform(mu, L, eps), mu + L @ eps, rtol=1e-13, atol=1e-13)
    # the exact order of additions: s = 0; s += L_ij eps_j for j ascending; beta_i = mu_i + s
    for i in range(9):
        s = 0.0
        for j in range(i + 1):
            s += L[i, j] * eps[j]
        assert triangular_transform(mu, L, eps)[i] == mu[i] + s


def test_sample_code_is_deterministic_and_composes(fitted):
    _, gmm, raw = fitted
    a, b = sample_code(gmm, 60, seed=3), sample_code(raw, 60, seed=3)
    assert a.interval == 0 and a.component == b.component and np.array_equal(a.beta, b.beta)
    assert a.code.shape == (21,) and np.array_equal(a.code[16:], np.arange(5) / 10)
    assert np.array_equal(a.code[:16], a.beta)
    assert not np.array_equal(sample_code(gmm, 60, seed=4).beta, a.beta)
    assert sample_code(gmm, 140, seed=3).interval == 1


def test_length_outside_every_interval_is_clamped_with_a_warning(fitted):
    _, gmm, _ = fitted
    with pytest.warns(LengthClampedWarning, match="length 200 is outside the trained range 30..150"):
        s = sample_code(gmm, 200, seed=1)
    assert (s.requested_length, s.length, s.interval) == (200, 150, 1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert sample_code(gmm, 30, seed=1).length == 30  # the shortest trained length: no warning
    with pytest.warns(LengthClampedWarning):
        assert sample_code(gmm, 1, seed=1).length == 30


def test_choose_component_edges():
    assert choose_component([0.25, 0.75], 0.0) == 0
    assert choose_component([0.25, 0.75], 0.25) == 1  # u < c is strict
    assert choose_component([0.5, 0.5 - 1e-12], 1 - 2**-32) == 1  # rounding short of 1 → last component
    assert choose_component([0.0, 1.0], 0.0) == 1  # a zero weight is never chosen


def test_float16_storage_keeps_the_distribution():
    # docs/artifacts.md "Size budget": samples drawn from the float16 file score like the float64 GMM's own.
    rng = np.random.default_rng(5)
    dim = 32
    x = np.concatenate([rng.normal(size=(600, dim)) @ (rng.normal(size=(dim, dim)) * 0.3) + 1,
                        rng.normal(size=(600, dim)) * 0.5 - 1])
    fit = fit_gmm(x, GMMConfig(max_components=3, max_attempts=2), seed=0)
    sk = fit.as_sklearn()
    g16 = parse_gmm_dict(gmm_file_dict("a", "mlp", "add", np.zeros(dim), [(1, 9, fit)], dtype="float16"))
    n = 3000
    ours = sk.score_samples(sample_betas(g16, 0, n, seed=0))
    theirs = sk.score_samples(sk.sample(n)[0])
    se = np.sqrt(ours.var() / n + theirs.var() / n)
    assert abs(ours.mean() - theirs.mean()) < 4 * se


def test_diagonal_gmm_samples_match_sklearn_and_the_scale_rule():
    rng = np.random.default_rng(7)
    x = np.concatenate([rng.normal(size=(600, 10)) * np.linspace(0.2, 2, 10) + 2, rng.normal(size=(600, 10)) - 2])
    fit = fit_gmm(x, GMMConfig(max_components=2, max_attempts=2, covariance="diag"), seed=0)
    gmm = parse_gmm_dict(gmm_file_dict("walk", "mlp", "add", np.zeros(10), [(30, 80, fit)]))
    sk = fit.as_sklearn()
    n = 3000
    ours = sk.score_samples(sample_betas(gmm, 0, n, seed=5))
    theirs = sk.score_samples(sk.sample(n)[0])
    assert abs(ours.mean() - theirs.mean()) < 4 * np.sqrt(ours.var() / n + theirs.var() / n)
    # docs/sampling.md §4.4 on a diagonal factor: beta_i = mu_i + d_i eps_i exactly (the browser's shortcut)
    s = sample_code(gmm, 50, seed=11)
    iv = gmm.intervals[0]
    d = np.diag(iv["cholesky"][s.component])
    assert np.array_equal(s.beta, iv["means"][s.component] + d * s.epsilon)
