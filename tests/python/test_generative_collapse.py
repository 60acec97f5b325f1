"""The collapse tests against training representations (posterior means) and responsibility concentration,
and the length-conditional (β, length) GMM's exact conditioning."""

import numpy as np
import pytest
from sklearn.mixture import GaussianMixture

from inrmotion.generative.gmm import (GMMConfig, collapse_test, fit_gmm, fit_length_gmm,
                                      responsibility_shares)
from inrmotion.generative.sampler import conditional_weights


def _draws(means, sigma, k, rng):
    """K posterior draws around each posterior mean: [S·K, D] and the sequence of each row."""
    x = np.concatenate([m + sigma * rng.standard_normal((k, len(m))) for m in means])
    return x, np.repeat(np.arange(len(means)), k)


def _mixture(means, covariance=0.05):
    gm = GaussianMixture(n_components=len(means), covariance_type="diag")
    gm.weights_ = np.full(len(means), 1 / len(means))
    gm.means_ = np.asarray(means, float)
    gm.covariances_ = np.full(gm.means_.shape, covariance)
    gm.precisions_cholesky_ = 1 / np.sqrt(gm.covariances_)
    return gm


def test_a_component_on_one_sequence_is_caught_by_both_tests():
    rng = np.random.default_rng(0)
    posterior = rng.normal(0, 3, (6, 8))
    posterior[0] += 12.0  # sequence 0 apart from the others
    x, seq = _draws(posterior, 0.6, 50, rng)  # wide posteriors: no single draw sits near a mean
    cfg = GMMConfig()
    # component 0 on sequence 0's posterior mean, component 1 between sequences 1..5
    gm = _mixture([posterior[0], posterior[1:].mean(0)], covariance=1.0)
    test = collapse_test(gm, x, cfg, seq)
    assert test.mean_collapsed.tolist() == [True, False]
    assert test.shares[0] > 0.9 and test.dominated[0]
    assert test.collapsed
    # the earlier rule compares means with single draws: at 5× wider posteriors it misses the component
    wide, _ = _draws(posterior, 3.0, 50, np.random.default_rng(5))
    assert not collapse_test(gm, wide, cfg, None).mean_collapsed[0]
    assert collapse_test(gm, wide, cfg, seq).collapsed


def test_a_genuine_multi_sequence_cluster_passes():
    rng = np.random.default_rng(1)
    centres = np.array([np.full(8, -4.0), np.full(8, 4.0)])
    posterior = np.concatenate([c + rng.normal(0, 1.0, (5, 8)) for c in centres])  # 2 clusters of 5 sequences
    x, seq = _draws(posterior, 0.3, 40, rng)
    test = collapse_test(_mixture(centres, covariance=1.1), x, GMMConfig(), seq)
    assert not test.mean_collapsed.any() and test.shares.max() < 0.5 and not test.collapsed


def test_responsibility_shares_by_hand():
    resp = np.array([[1.0, 0.0], [1.0, 0.5], [0.0, 0.5], [0.0, 1.0]])
    seq = np.array([7, 7, 3, 3])
    np.testing.assert_allclose(responsibility_shares(resp, seq), [1.0, 0.75])


def test_fit_search_lowers_components_until_none_replays_a_sequence():
    rng = np.random.default_rng(2)
    posterior = rng.normal(0, 6, (6, 5))  # 6 well-separated sequences with wide posteriors
    x, seq = _draws(posterior, 1.0, 30, rng)
    cfg = GMMConfig(max_components=6, max_attempts=3, covariance="diag")
    fit = fit_gmm(x, cfg, seed=0, sequences=seq)
    assert fit.components <= 3  # capped at half the sequences, then lowered until no component is dominated
    assert fit.dominated == 0 and fit.mean_collapsed == 0 and fit.top_share <= 0.5 and not fit.collapsed
    assert fit.sequences == 6


@pytest.mark.parametrize("covariance", ["full", "diag"])
def test_length_gmm_recovers_the_slope_and_conditions_exactly(covariance):
    """Full fits condition the joint Gaussian; diagonal ones regress β on ℓ with the responsibilities: either
    way β moves with the length inside a component (no prefix-of-a-longer-motion codes)."""
    rng = np.random.default_rng(3)
    ell = rng.uniform(-1.5, 1.5, 4000)
    beta = np.stack([2.0 * ell, -ell], axis=1) + 0.1 * rng.standard_normal((4000, 2))
    fit = fit_length_gmm(beta, ell, GMMConfig(max_components=1, covariance=covariance), seed=0)
    np.testing.assert_allclose(fit.slopes[0], [2.0, -1.0], atol=0.02)
    # conditional covariance = the residual noise, not the spread along the length
    np.testing.assert_allclose(np.diag(fit.covariances[0]), [0.01, 0.01], rtol=0.15)
    if covariance == "full":
        assert fit.length_scales[0] == pytest.approx(np.std(ell), rel=0.02)


def test_conditional_weights_follow_the_length():
    iv = {"weights": np.array([0.5, 0.5, 0.0]), "length_means": np.array([-1.0, 1.0, 0.0]),
          "length_scales": np.array([0.3, 0.3, 1.0])}
    short, long_ = conditional_weights(iv, -1.0), conditional_weights(iv, 1.0)
    assert short[0] > 0.99 and long_[1] > 0.99 and short[2] == long_[2] == 0.0
    np.testing.assert_allclose(conditional_weights(iv, 0.0)[:2], [0.5, 0.5])

