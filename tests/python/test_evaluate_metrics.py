"""Known-answer tests of the feature-space metrics (FID, diversity, multimodality, MMS, CI)."""

import numpy as np
import pytest

from inrmotion.errors import UserError
from inrmotion.evaluate import metrics as M


def test_fid_of_identical_sets_is_zero():
    f = np.random.default_rng(0).normal(size=(500, 30))
    assert abs(M.fid(f, f)) < 1e-8


def test_frechet_distance_closed_form_for_known_gaussians():
    # Diagonal covariances: FID = |mu1 - mu2|^2 + sum (sqrt(s1) - sqrt(s2))^2.
    mu1, mu2 = np.array([0.0, 1.0, 2.0]), np.array([1.0, 1.0, -1.0])
    s1, s2 = np.array([1.0, 4.0, 9.0]), np.array([4.0, 1.0, 1.0])
    expected = ((mu1 - mu2) ** 2).sum() + ((np.sqrt(s1) - np.sqrt(s2)) ** 2).sum()  # 10 + (1 + 1 + 4)
    assert M.frechet_distance(mu1, np.diag(s1), mu2, np.diag(s2)) == pytest.approx(expected, abs=1e-10)
    assert expected == pytest.approx(16.0)


def test_frechet_distance_full_covariance_matches_rotated_diagonal():
    # Rotating both Gaussians by the same orthogonal Q leaves the distance unchanged.
    rng = np.random.default_rng(1)
    Q, _ = np.linalg.qr(rng.normal(size=(4, 4)))
    mu1, mu2 = rng.normal(size=4), rng.normal(size=4)
    d1, d2 = np.array([0.5, 1.0, 2.0, 3.0]), np.array([1.5, 0.2, 2.0, 0.7])
    base = M.frechet_distance(mu1, np.diag(d1), mu2, np.diag(d2))
    rotated = M.frechet_distance(Q @ mu1, Q @ np.diag(d1) @ Q.T, Q @ mu2, Q @ np.diag(d2) @ Q.T)
    assert rotated == pytest.approx(base, rel=1e-9)


def test_fid_of_samples_approaches_closed_form():
    rng = np.random.default_rng(2)
    a = rng.normal(0.0, 1.0, size=(20000, 2))
    b = rng.normal([3.0, 0.0], [2.0, 1.0], size=(20000, 2))
    # |mu|^2 = 9, (1-2)^2 = 1 → 10
    assert M.fid(a, b) == pytest.approx(10.0, rel=0.03)


def test_diversity_of_fixed_set_by_hand():
    # Square of side 1: 4 sides of length 1 and 2 diagonals of length sqrt(2) → all-pairs mean.
    f = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    res = M.diversity(f, np.random.default_rng(0), num_pairs=200)
    assert res.fallback and res.pairs == 6
    assert res.value == pytest.approx((4 + 2 * np.sqrt(2)) / 6)
    # Explicit pairs computed by hand.
    assert M.mean_pair_distance(f, [[0, 1], [0, 2]]) == pytest.approx((1 + np.sqrt(2)) / 2)


def test_diversity_random_pairs_are_distinct_and_unbiased():
    # Points on a line 0..N-1: the mean |i-j| over distinct pairs is (N+1)/3.
    N = 1000
    f = np.arange(N, dtype=float)[:, None]
    res = M.diversity(f, np.random.default_rng(3), num_pairs=200)
    assert not res.fallback and res.pairs == 200
    assert res.value == pytest.approx((N + 1) / 3, rel=0.1)
    pairs = M._distinct_pairs(np.random.default_rng(4), np.arange(5), 10000)
    assert np.all(pairs[:, 0] != pairs[:, 1])
    assert set(np.unique(pairs)) == set(range(5))


def test_diversity_rejects_a_single_sample():
    with pytest.raises(UserError, match="at least 2"):
        M.diversity(np.zeros((1, 3)), np.random.default_rng(0))


def test_multimodality_averages_classes():
    # Class 0: two points 2 apart; class 1: three collinear points 0,1,3 → pairs 1,3,2 → mean 2;
    # class 2 has a single sample and is skipped.
    f = np.array([[0.0], [2.0], [10.0], [11.0], [13.0], [50.0]])
    labels = np.array([0, 0, 1, 1, 1, 2])
    res, skipped = M.multimodality(f, labels, np.random.default_rng(0), num_pairs=20)
    assert skipped == [2]
    assert res.value == pytest.approx((2.0 + 2.0) / 2)
    assert res.per_class == pytest.approx({0: 2.0, 1: 2.0})  # the report's per-action multimodality
    res, _ = M.multimodality(np.array([[0.0], [4.0], [10.0], [11.0]]), np.array([0, 0, 1, 1]),
                             np.random.default_rng(0))
    assert res.per_class == pytest.approx({0: 4.0, 1: 1.0}) and res.value == pytest.approx(2.5)
    with pytest.raises(UserError, match="2 or more"):
        M.multimodality(f[[0, 2]], np.array([0, 1]), np.random.default_rng(0))


def test_multimodality_uses_only_same_class_pairs():
    rng = np.random.default_rng(5)
    # Two far-apart classes: any cross-class pair would add ~100.
    f = np.concatenate([rng.normal(0, 1, (100, 3)), rng.normal(100, 1, (100, 3))])
    labels = np.repeat([0, 1], 100)
    res, _ = M.multimodality(f, labels, np.random.default_rng(6))
    assert 1.0 < res.value < 3.0 and not res.fallback


def test_mms_nearest_real_feature():
    real = np.array([[0.0, 0.0], [10.0, 0.0]])
    gen = np.array([[1.0, 0.0], [10.0, 3.0], [4.0, 0.0]])
    assert M.mms(gen, real) == pytest.approx((1 + 3 + 4) / 3)
    assert M.mms(real, real) == 0.0
    # Leave-one-out: each point may not match itself → its distance to the other one.
    assert M.mms(real, real, exclude=[0, 1]) == pytest.approx(10.0)
    # Chunking gives the same answer.
    rng = np.random.default_rng(7)
    g, r = rng.normal(size=(301, 5)), rng.normal(size=(77, 5))
    assert M.mms(g, r, chunk=16) == pytest.approx(M.mms(g, r))


def test_accuracy_and_confidence_interval():
    logits = np.array([[2.0, 1.0], [0.0, 1.0], [3.0, 0.0]])
    assert M.accuracy(logits, [0, 1, 1]) == pytest.approx(2 / 3)
    mean, ci = M.confidence_interval([1.0, 3.0])
    assert mean == 2.0 and ci == pytest.approx(1.96 * 1.0 / np.sqrt(2))


def test_non_finite_features_are_a_user_error():
    f = np.zeros((4, 2))
    f[1, 0] = np.nan
    with pytest.raises(UserError, match="NaN"):
        M.fid(f, np.zeros((4, 2)))
