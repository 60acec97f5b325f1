"""Feature-space metrics of the Action2Motion / ACTOR protocol, plus the paper's MMS (Cervantes et al., A.7).

All functions take recognizer features as numpy arrays [N, D] (float64 inside). Randomness (which pairs)
comes from an explicit ``numpy.random.Generator`` so every number is reproducible.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from inrmotion.errors import UserError

# Protocol constants of Action2Motion / ACTOR (and the paper, A.7).
DIVERSITY_PAIRS = 200  # S_d
MULTIMODALITY_PAIRS = 20  # S_l, per class


def _as_features(x, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=np.float64)
    if a.ndim != 2:
        raise UserError(f"{name}: expected features of shape [N, D], got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise UserError(f"{name}: features contain NaN or Inf (the motions fed to the recognizer are broken)")
    return a


def feature_statistics(features) -> tuple[np.ndarray, np.ndarray]:
    """Mean and (unbiased, N−1) covariance, as the reference FID code uses ``np.cov``."""
    f = _as_features(features, "feature_statistics")
    if f.shape[0] < 2:
        raise UserError(f"FID needs at least 2 samples per set, got {f.shape[0]}")
    return f.mean(axis=0), np.atleast_2d(np.cov(f, rowvar=False))


def frechet_distance(mu1, sigma1, mu2, sigma2) -> float:
    """‖μ1−μ2‖² + Tr(Σ1 + Σ2 − 2 (Σ1 Σ2)^½).

    Tr((Σ1Σ2)^½) is computed as Σ √λ of the symmetric PSD matrix Σ1^½ Σ2 Σ1^½ (same eigenvalues as Σ1Σ2),
    which avoids the complex round-off of a general matrix square root.
    """
    mu1, mu2 = np.asarray(mu1, np.float64), np.asarray(mu2, np.float64)
    s1, s2 = np.atleast_2d(sigma1).astype(np.float64), np.atleast_2d(sigma2).astype(np.float64)
    if mu1.shape != mu2.shape or s1.shape != s2.shape or s1.shape != (mu1.size, mu1.size):
        raise UserError(f"FID: mismatched statistics: means {mu1.shape} vs {mu2.shape}, "
                        f"covariances {s1.shape} vs {s2.shape}")
    w, v = np.linalg.eigh((s1 + s1.T) / 2)
    root1 = (v * np.sqrt(np.clip(w, 0.0, None))) @ v.T
    inner = root1 @ s2 @ root1
    lam = np.linalg.eigvalsh((inner + inner.T) / 2)
    tr_covmean = float(np.sqrt(np.clip(lam, 0.0, None)).sum())
    diff = mu1 - mu2
    return float(diff @ diff + np.trace(s1) + np.trace(s2) - 2.0 * tr_covmean)


def fid(features_a, features_b) -> float:
    """Fréchet distance between Gaussians fitted to two feature sets."""
    return frechet_distance(*feature_statistics(features_a), *feature_statistics(features_b))


def accuracy(logits, labels) -> float:
    logits = np.asarray(logits)
    labels = np.asarray(labels)
    if logits.shape[0] != labels.shape[0] or logits.shape[0] == 0:
        raise UserError(f"accuracy: {logits.shape[0]} predictions for {labels.shape[0]} labels")
    return float((logits.argmax(axis=1) == labels).mean())


def mean_pair_distance(features, pairs) -> float:
    """Mean Euclidean distance over explicit index pairs [P, 2] (the core of diversity / multimodality)."""
    f = _as_features(features, "features")
    p = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    if p.shape[0] == 0:
        raise UserError("mean_pair_distance: no pairs given")
    return float(np.linalg.norm(f[p[:, 0]] - f[p[:, 1]], axis=1).mean())


def _distinct_pairs(rng: np.random.Generator, indices: np.ndarray, count: int) -> np.ndarray:
    """``count`` pairs of distinct members of ``indices`` (pairs drawn independently, with replacement)."""
    n = indices.size
    first = rng.integers(0, n, size=count)
    # second ≠ first: draw from the other n−1 members (a shift keeps it uniform).
    second = (first + 1 + rng.integers(0, n - 1, size=count)) % n
    return np.stack([indices[first], indices[second]], axis=1)


def _all_pairs(indices: np.ndarray) -> np.ndarray:
    i, j = np.triu_indices(indices.size, k=1)
    return np.stack([indices[i], indices[j]], axis=1)


@dataclass
class PairMetric:
    value: float
    pairs: int  # how many pairs were averaged
    fallback: bool  # True when the set was too small for random pairs and all distinct pairs were used
    per_class: dict | None = None  # multimodality: class -> that class's mean pair distance


def diversity(features, rng: np.random.Generator, num_pairs: int = DIVERSITY_PAIRS) -> PairMetric:
    """Mean distance over S_d random pairs of distinct samples (any classes).

    Fallback (documented in docs/evaluation.md): with N ≤ S_d samples, random pairs would mostly repeat,
    so the exact mean over all N(N−1)/2 distinct pairs is returned and ``fallback`` is set.
    """
    f = _as_features(features, "diversity")
    n = f.shape[0]
    if n < 2:
        raise UserError(f"diversity needs at least 2 samples, got {n}")
    idx = np.arange(n)
    if n <= num_pairs:
        pairs = _all_pairs(idx)
        return PairMetric(mean_pair_distance(f, pairs), len(pairs), True)
    return PairMetric(mean_pair_distance(f, _distinct_pairs(rng, idx, num_pairs)), num_pairs, False)


def multimodality(features, labels, rng: np.random.Generator,
                  num_pairs: int = MULTIMODALITY_PAIRS) -> tuple[PairMetric, list[int]]:
    """Per class the mean distance over S_l random same-class pairs, averaged over classes.

    A class with fewer than 2 samples has no pair: it is skipped and returned in the second value; with
    N_c ≤ S_l samples a class uses all its distinct pairs (``fallback``). No usable class → UserError.
    """
    f = _as_features(features, "multimodality")
    labels = np.asarray(labels, dtype=np.int64)
    if labels.shape != (f.shape[0],):
        raise UserError(f"multimodality: {f.shape[0]} features but {labels.shape} labels")
    per_class, skipped, used, fallback = {}, [], 0, False
    for c in np.unique(labels):
        idx = np.flatnonzero(labels == c)
        if idx.size < 2:
            skipped.append(int(c))
            continue
        if idx.size <= num_pairs:
            pairs, fallback = _all_pairs(idx), True
        else:
            pairs = _distinct_pairs(rng, idx, num_pairs)
        per_class[int(c)] = mean_pair_distance(f, pairs)
        used += len(pairs)
    if not per_class:
        raise UserError("multimodality needs at least one class with 2 or more samples; every class has at most 1")
    return PairMetric(float(np.mean(list(per_class.values()))), used, fallback, per_class), skipped


def mms(generated, real, exclude=None, chunk: int = 2048) -> float:
    """MMS: mean over generated samples of the Euclidean distance to the nearest real feature.

    Low values mean generated motions sit on top of training motions (memorisation). ``exclude[i]``
    (optional) is a real index that sample i may not match — the real row uses it so that a second
    window of the same sequence does not count as its nearest neighbour (leave-one-out).
    """
    g = _as_features(generated, "MMS generated")
    r = _as_features(real, "MMS real")
    if g.shape[1] != r.shape[1] or r.shape[0] == 0 or g.shape[0] == 0:
        raise UserError(f"MMS: feature sets {g.shape} and {r.shape} are incompatible or empty")
    r2 = (r * r).sum(axis=1)
    nearest = []
    for s in range(0, g.shape[0], chunk):
        gc = g[s:s + chunk]
        d2 = (gc * gc).sum(axis=1)[:, None] + r2[None, :] - 2.0 * gc @ r.T
        if exclude is not None:
            d2[np.arange(gc.shape[0]), np.asarray(exclude)[s:s + chunk]] = np.inf
        nearest.append(np.sqrt(np.clip(d2.min(axis=1), 0.0, None)))
    return float(np.concatenate(nearest).mean())


def confidence_interval(values) -> tuple[float, float]:
    """(mean, 1.96·std/√n) over replications; std is the population std (ddof=0) as in the reference code."""
    v = np.asarray(values, dtype=np.float64)
    if v.size == 0:
        raise UserError("confidence_interval: no replications")
    return float(v.mean()), float(1.96 * v.std() / np.sqrt(v.size))
