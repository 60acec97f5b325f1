"""One GMM per (action, interval) with the paper's collapse detection (appendix A.2).

A fit is *collapsed* when some component mean lies within `collapse_ratio` (10%) of the average
representation magnitude of some training representation: such a component memorises a single training
code instead of modelling a population. A collapsed fit is refitted with another seed, up to `max_attempts`
times; if every attempt collapses, the number of components is reduced by one and the search repeats.

Covariances are full (the paper's) or diagonal. A diagonal component costs 2·D stored values instead of
D + D(D+1)/2, so the same file size holds ~60× more components (docs/artifacts.md, "Size budget").
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from sklearn.exceptions import ConvergenceWarning
from sklearn.mixture import GaussianMixture
from threadpoolctl import threadpool_limits


COVARIANCES = ("full", "diag")


@dataclass(frozen=True)
class GMMConfig:
    max_components: int = 15  # the paper's starting number of components
    # "full" (the paper's) or "diag" (sklearn covariance_type); `inrmotion fit` defaults to
    # fit.SHIPPED_COVARIANCE
    covariance: str = "full"
    max_attempts: int = 100  # seeds tried per number of components before reducing it
    collapse_ratio: float = 0.1  # of the average representation magnitude
    reg_covar: float = 1e-6  # sklearn's default diagonal regulariser
    max_iter: int = 100
    # BLAS threads for sklearn. 1 beats 2 on the shared 2-core machines: OpenBLAS threads spin-wait for a
    # busy core (a 128x128 Cholesky measured 0.3 ms on 1 thread vs 1.6–13 ms on 2 under load).
    threads: int = 1


@dataclass
class GMMFit:
    weights: np.ndarray  # [M] float64, sums to 1
    means: np.ndarray  # [M, D] float64
    covariances: np.ndarray  # [M, D, D] float64 (a diagonal fit is stored as diagonal matrices)
    components: int  # M, the number kept
    attempts: int  # fits tried in all (over every number of components)
    collapsed: bool  # True only if even the 1-component fit collapsed (kept anyway: nothing smaller exists)
    population: int  # representations fitted
    covariance: str = "full"  # the covariance type fitted; "diag" means every matrix above is diagonal

    def cholesky(self) -> np.ndarray:
        """Lower-triangular factors [M, D, D] of the covariances; raises ValueError if one is not PD."""
        return cholesky_factors(self.covariances)

    def as_sklearn(self) -> GaussianMixture:
        """A fitted sklearn GaussianMixture with these parameters (for score_samples / sample)."""
        gm = GaussianMixture(n_components=self.components, covariance_type="full")
        gm.weights_ = self.weights
        gm.means_ = self.means
        gm.covariances_ = self.covariances
        chol = self.cholesky()
        # precisions_cholesky_ = inverse of L transposed: U with U U^T = Σ^-1.
        eye = np.eye(self.means.shape[1])
        gm.precisions_cholesky_ = np.stack([np.linalg.solve(c, eye).T for c in chol])
        gm.precisions_ = np.einsum("kij,klj->kil", gm.precisions_cholesky_, gm.precisions_cholesky_)
        gm.converged_, gm.n_iter_, gm.lower_bound_ = True, 0, 0.0
        gm.n_features_in_ = self.means.shape[1]
        return gm


def cholesky_factors(covariances: np.ndarray) -> np.ndarray:
    chol = np.empty_like(covariances)
    for k, cov in enumerate(covariances):
        if not np.all(np.isfinite(cov)):
            raise ValueError(f"component {k}: covariance has non-finite entries")
        if not np.allclose(cov, cov.T, rtol=1e-8, atol=1e-12):
            raise ValueError(f"component {k}: covariance is not symmetric")
        try:
            chol[k] = np.linalg.cholesky(cov)
        except np.linalg.LinAlgError:
            raise ValueError(f"component {k}: covariance is not positive definite") from None
        if not np.all(np.diag(chol[k]) > 0):
            raise ValueError(f"component {k}: covariance is not positive definite (zero pivot)")
    return chol


def collapse_threshold(x: np.ndarray, ratio: float) -> float:
    return ratio * float(np.linalg.norm(x, axis=1).mean())


def is_collapsed(means: np.ndarray, x: np.ndarray, threshold: float, x_sqnorm: np.ndarray | None = None) -> bool:
    """True if any component mean is within `threshold` of any representation (vectorised: [M, N] distances)."""
    if x_sqnorm is None:
        x_sqnorm = np.einsum("nd,nd->n", x, x)
    d2 = np.einsum("md,md->m", means, means)[:, None] + x_sqnorm[None, :] - 2.0 * means @ x.T
    return bool(d2.min() < threshold * threshold)


def fit_gmm(x: np.ndarray, config: GMMConfig = GMMConfig(), seed: int = 0) -> GMMFit:
    """Fit a GMM (config.covariance: full or diagonal) to representations x [N, D] with collapse detection.

    Seeds are seed, seed + 1, … in order, so the whole search is deterministic.
    """
    x = np.asarray(x, dtype=np.float64)
    n = x.shape[0]
    if config.covariance not in COVARIANCES:
        raise ValueError(f"fit_gmm: covariance {config.covariance!r}; use one of {COVARIANCES}")
    if n < 2:
        raise ValueError(f"fit_gmm: need at least 2 representations, got {n}")
    threshold = collapse_threshold(x, config.collapse_ratio)
    x_sqnorm = np.einsum("nd,nd->n", x, x)
    attempts = 0
    next_seed = seed
    last = None
    with threadpool_limits(limits=config.threads), warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        for m in range(min(config.max_components, n), 0, -1):
            for _ in range(config.max_attempts):
                gm = GaussianMixture(n_components=m, covariance_type=config.covariance, reg_covar=config.reg_covar,
                                     max_iter=config.max_iter, random_state=next_seed)
                next_seed += 1
                attempts += 1
                gm.fit(x)
                last = gm
                if not is_collapsed(gm.means_, x, threshold, x_sqnorm):
                    return _to_fit(gm, attempts, False, n, config.covariance)
                if m == 1:
                    break  # a single component is deterministic: more seeds give the same fit
    return _to_fit(last, attempts, True, n, config.covariance)


def _to_fit(gm: GaussianMixture, attempts: int, collapsed: bool, n: int, covariance: str) -> GMMFit:
    w = np.asarray(gm.weights_, dtype=np.float64)
    cov = np.array(gm.covariances_, dtype=np.float64)
    if covariance == "diag":
        cov = np.stack([np.diag(v) for v in cov])  # [M, D] variances → [M, D, D]
    return GMMFit(weights=w / w.sum(), means=np.array(gm.means_, dtype=np.float64), covariances=cov,
                  components=len(w), attempts=attempts, collapsed=collapsed, population=n, covariance=covariance)
