"""One GMM per (action, interval) with the paper's collapse detection (appendix A.2).

A component is *collapsed* when it models one training representation instead of a population. Given the
training sequence of every representation (`fit_gmm(..., sequences=...)`, what `inrmotion fit` passes), two
tests, either of which marks it:
- **mean test** (the appendix's 10 % rule, against the representations): its mean lies within
  `collapse_ratio` (10 %) of the average representation magnitude of some training sequence's posterior
  mean μ_i. (Testing against single posterior *samples*, the earlier reading, can never fire once the
  posteriors are wide: the nearest sample is ≈ ‖σ‖ away.)
- **responsibility concentration**: more than `max_share` of the component's responsibility comes from the
  draws of one training sequence (it replays that sequence's posterior).
Without `sequences` only the mean test runs, against the individual representations (the earlier rule).
A collapsed fit is refitted with another seed, up to `max_attempts` times; if every attempt collapses, the
number of components is reduced by one and the search repeats.

Covariances are full (the paper's) or diagonal. A diagonal component costs 2·D stored values instead of
D + D(D+1)/2, so the same file size holds ~60× more components (docs/artifacts.md, "Size budget").
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # annotations only; sklearn itself loads on first use (below)
    from sklearn.mixture import GaussianMixture

# sklearn is imported on first use, not here: `inrmotion fit --help` reads this module's GMMConfig defaults
# and must stay fast. GaussianMixture stays a module attribute (tests substitute a recording subclass).


def _gaussian_mixture():
    if "GaussianMixture" not in globals():
        from sklearn.mixture import GaussianMixture

        globals()["GaussianMixture"] = GaussianMixture
    return globals()["GaussianMixture"]


def __getattr__(name: str):
    if name == "GaussianMixture":
        return _gaussian_mixture()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


COVARIANCES = ("full", "diag")


@dataclass(frozen=True)
class GMMConfig:
    max_components: int = 15  # the paper's starting number of components
    # "full" (the paper's) or "diag" (sklearn covariance_type); `inrmotion fit` defaults to
    # fit.SHIPPED_COVARIANCE
    covariance: str = "full"
    max_attempts: int = 100  # seeds tried per number of components before reducing it
    collapse_ratio: float = 0.1  # of the average representation magnitude
    # A component with more than this share of its responsibility from one training sequence is collapsed
    # (only when fit_gmm gets the sequences): at 0.5 every component must draw on at least two sequences.
    max_share: float = 0.5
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
    # Collapse diagnostics of the kept fit (None where fit_gmm got no sequences): components whose mean sits
    # on a training posterior mean, components dominated by one sequence (share > max_share), the largest
    # share, and the number of distinct sequences fitted.
    mean_collapsed: int | None = None
    dominated: int | None = None
    top_share: float | None = None
    sequences: int | None = None
    # Length conditioning (fit_length_gmm): per component the standardised length's mean and std and the
    # slope of β's conditional mean on it; `means` / `covariances` then hold β's conditional distribution
    # at the component's mean length. None for interval GMMs.
    length_means: np.ndarray | None = None  # [M]
    length_scales: np.ndarray | None = None  # [M]
    slopes: np.ndarray | None = None  # [M, D] (zeros for diagonal fits)

    def cholesky(self) -> np.ndarray:
        """Lower-triangular factors [M, D, D] of the covariances; raises ValueError if one is not PD."""
        return cholesky_factors(self.covariances)

    def as_sklearn(self) -> GaussianMixture:
        """A fitted sklearn GaussianMixture with these parameters (for score_samples / sample)."""
        gm = _gaussian_mixture()(n_components=self.components, covariance_type="full")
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
    """True if any component mean is within `threshold` of any row of x (vectorised: [M, N] distances)."""
    return bool(mean_collapsed(means, x, threshold, x_sqnorm).any())


def mean_collapsed(means: np.ndarray, x: np.ndarray, threshold: float, x_sqnorm: np.ndarray | None = None):
    """[M] bool: component mean within `threshold` of some row of x (representations or posterior means)."""
    if x_sqnorm is None:
        x_sqnorm = np.einsum("nd,nd->n", x, x)
    d2 = np.einsum("md,md->m", means, means)[:, None] + x_sqnorm[None, :] - 2.0 * means @ x.T
    return d2.min(axis=1) < threshold * threshold


def responsibility_shares(resp: np.ndarray, sequences: np.ndarray) -> np.ndarray:
    """[M] the largest share of each component's responsibility (resp [N, M]) that one sequence's
    representations carry (sequences [N]: the training sequence of each representation)."""
    _, group = np.unique(sequences, return_inverse=True)
    per_sequence = np.zeros((group.max() + 1, resp.shape[1]))
    np.add.at(per_sequence, group, resp)
    return per_sequence.max(axis=0) / np.maximum(per_sequence.sum(axis=0), 1e-300)


@dataclass
class CollapseTest:
    """The collapse tests of one fit (see the module docstring)."""
    mean_collapsed: np.ndarray  # [M] bool
    shares: np.ndarray | None  # [M] top sequence share, or None without sequences
    max_share: float

    @property
    def dominated(self) -> np.ndarray:
        return np.zeros_like(self.mean_collapsed) if self.shares is None else self.shares > self.max_share

    @property
    def collapsed(self) -> bool:
        return bool(self.mean_collapsed.any() or self.dominated.any())


def collapse_test(gm: GaussianMixture, x: np.ndarray, config: GMMConfig, sequences=None, threshold=None,
                  beta_dim: int | None = None) -> CollapseTest:
    """Both tests for a fitted sklearn mixture on x [N, D']. The mean test looks at the first ``beta_dim``
    coordinates (the β part of a (β, length) fit; all by default)."""
    d = x.shape[1] if beta_dim is None else beta_dim
    xb = x[:, :d]
    threshold = collapse_threshold(xb, config.collapse_ratio) if threshold is None else threshold
    means = gm.means_[:, :d]
    if sequences is None:
        return CollapseTest(mean_collapsed(means, xb, threshold), None, config.max_share)
    sequences = np.asarray(sequences)
    ids, group = np.unique(sequences, return_inverse=True)
    anchors = np.zeros((len(ids), d))
    np.add.at(anchors, group, xb)
    anchors /= np.bincount(group)[:, None]  # the mean of a sequence's K draws: its posterior mean
    shares = responsibility_shares(gm.predict_proba(x), sequences)
    return CollapseTest(mean_collapsed(means, anchors, threshold), shares, config.max_share)


def _search(x: np.ndarray, config: GMMConfig, seed: int, sequences=None, beta_dim: int | None = None):
    """The paper's search: up to max_attempts seeds (seed, seed + 1, … in order: deterministic) per number of
    components, from max_components down, until a fit passes the collapse tests. Returns (sklearn mixture,
    CollapseTest, attempts, collapsed). With sequences the start is capped at half the distinct sequences:
    under max_share 0.5 every component needs two."""
    n = x.shape[0]
    if config.covariance not in COVARIANCES:
        raise ValueError(f"fit_gmm: covariance {config.covariance!r}; use one of {COVARIANCES}")
    if n < 2:
        raise ValueError(f"fit_gmm: need at least 2 representations, got {n}")
    d = x.shape[1] if beta_dim is None else beta_dim
    threshold = collapse_threshold(x[:, :d], config.collapse_ratio)
    top = min(config.max_components, n)
    if sequences is not None and config.max_share < 1:
        top = max(1, min(top, int(len(np.unique(sequences)) * config.max_share)))
    from sklearn.exceptions import ConvergenceWarning
    from threadpoolctl import threadpool_limits

    mixture = _gaussian_mixture()

    attempts, next_seed, last = 0, seed, None
    with threadpool_limits(limits=config.threads), warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        for m in range(top, 0, -1):
            for _ in range(config.max_attempts):
                gm = mixture(n_components=m, covariance_type=config.covariance, reg_covar=config.reg_covar,
                                     max_iter=config.max_iter, random_state=next_seed)
                next_seed += 1
                attempts += 1
                gm.fit(x)
                test = collapse_test(gm, x, config, sequences, threshold, d)
                last = (gm, test)
                if not test.collapsed:
                    return gm, test, attempts, False
                if m == 1:
                    break  # a single component is deterministic: more seeds give the same fit
    return (*last, attempts, True)


def _diagnostics(test: CollapseTest, sequences) -> dict:
    if sequences is None:
        return {}
    return {"mean_collapsed": int(test.mean_collapsed.sum()), "dominated": int(test.dominated.sum()),
            "top_share": float(test.shares.max()), "sequences": int(len(np.unique(sequences)))}


def fit_gmm(x: np.ndarray, config: GMMConfig = GMMConfig(), seed: int = 0, sequences=None) -> GMMFit:
    """Fit a GMM (config.covariance: full or diagonal) to representations x [N, D] with collapse detection.
    ``sequences`` [N]: the training sequence of each representation (enables the tests against posterior
    means and responsibility concentration)."""
    x = np.asarray(x, dtype=np.float64)
    gm, test, attempts, collapsed = _search(x, config, seed, sequences)
    w = np.asarray(gm.weights_, dtype=np.float64)
    cov = np.array(gm.covariances_, dtype=np.float64)
    if config.covariance == "diag":
        cov = np.stack([np.diag(v) for v in cov])  # [M, D] variances → [M, D, D]
    return GMMFit(weights=w / w.sum(), means=np.array(gm.means_, dtype=np.float64), covariances=cov,
                  components=len(w), attempts=attempts, collapsed=collapsed, population=x.shape[0],
                  covariance=config.covariance, **_diagnostics(test, sequences))


def fit_length_gmm(x: np.ndarray, lengths: np.ndarray, config: GMMConfig = GMMConfig(), seed: int = 0,
                   sequences=None) -> GMMFit:
    """The continuous alternative to intervals: one GMM over (β, ℓ) with ℓ the standardised length of each
    representation's sequence (x [N, D], lengths [N] standardised). Returned as β's distribution given ℓ
    per component (exact Gaussian conditioning, docs/sampling.md §4b): weight w_k, the length's N(μ_ℓk, σ_ℓk²),
    β | ℓ, k ~ N(μ_βk + b_k (ℓ − μ_ℓk), Σ_ββ − Σ_βℓ Σ_ℓβ / σ_ℓk²) with b_k = Σ_βℓ / σ_ℓk² (full); a diagonal
    fit gets b_k and diagonal residual variances from a responsibility-weighted regression of β on ℓ."""
    x = np.asarray(x, dtype=np.float64)
    d = x.shape[1]
    xl = np.concatenate([x, np.asarray(lengths, np.float64).reshape(-1, 1)], axis=1)
    gm, test, attempts, collapsed = _search(xl, config, seed, sequences, beta_dim=d)
    m = len(gm.weights_)
    if config.covariance == "diag":
        # A diagonal (β, ℓ) mixture would make β independent of the length within a component: requests of
        # two lengths that pick the same component (and seed) would decode the same code, one the prefix of
        # the other. So each component also regresses β on ℓ with its responsibilities (a mixture of linear
        # regressions): β | ℓ, k ~ N(μ_βk + b_k (ℓ − μ_ℓk), diag(residual variances)).
        var = np.asarray(gm.covariances_, np.float64)  # [M, D + 1]
        length_var = var[:, d]
        resp = gm.predict_proba(xl)  # [N, M]
        slopes, residual = np.zeros((m, d)), np.zeros((m, d))
        for k in range(m):
            r, dl = resp[:, k], xl[:, d] - gm.means_[k, d]
            rl = r * dl
            slopes[k] = rl @ (x - gm.means_[k, :d]) / max(float(rl @ dl), 1e-300)
            res = x - gm.means_[k, :d] - dl[:, None] * slopes[k]
            residual[k] = (r @ res ** 2) / max(float(r.sum()), 1e-300) + config.reg_covar
        cond = np.stack([np.diag(v) for v in residual])
    else:
        cov = np.asarray(gm.covariances_, np.float64)  # [M, D + 1, D + 1]
        length_var = cov[:, d, d]
        cross = cov[:, :d, d]
        slopes = cross / length_var[:, None]
        cond = cov[:, :d, :d] - np.einsum("mi,mj->mij", cross, cross) / length_var[:, None, None]
        cond = 0.5 * (cond + np.transpose(cond, (0, 2, 1)))  # exact symmetry for the Cholesky check
    w = np.asarray(gm.weights_, dtype=np.float64)
    return GMMFit(weights=w / w.sum(), means=np.array(gm.means_[:, :d], dtype=np.float64), covariances=cond,
                  components=m, attempts=attempts, collapsed=collapsed, population=x.shape[0],
                  covariance=config.covariance, length_means=np.array(gm.means_[:, d], dtype=np.float64),
                  length_scales=np.sqrt(length_var), slopes=slopes, **_diagnostics(test, sequences))
