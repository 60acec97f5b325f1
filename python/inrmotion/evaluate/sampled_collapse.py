"""The collapse tests on the distribution that is actually sampled, with dominance counted by performance.

`inrmotion fit` runs its collapse tests on the fitted (β, ℓ) mixture and counts dominance by training
*sequence* with a strict ``share > 0.5``: a component built from two sequences passes at exactly 0.5, and two
sequences are often one clip twice (a mirror, a speed warp). The sampler draws from something else: at
length L, the components' conditional weights π_k(L) and bounded conditional means m_k(L)
(docs/sampling.md §4b). This module tests that, for a length-conditional GMM file:

- **mean collapse at every length**: a component with π_k(L) ≥ ``MIN_WEIGHT`` whose conditional mean lies
  within the fit's collapse threshold (``collapse_ratio`` × the mean norm of the training codes) of a
  training sequence's code — the sampler would then draw that sequence's code, plus noise, at L;
- **dominance by performance**: each training sequence i, at its own length, is assigned to the components
  by its responsibility under the sampled model (π_k(L_i) · N(μ_i; m_k(L_i), diag(scale_k²))); a component
  whose responsibility comes for half or more (≥, not >) from one source performance (a clip and all its
  augmentations) is dominated. An action with one performance cannot be judged.

A diagnostic of the shipped files (read in the report's GMM section); the fit's own selection still uses
its sequence-level test (docs/evaluation.md, "GMM components").
"""

from __future__ import annotations

import math

import numpy as np

MIN_WEIGHT = 0.01  # components the sampler picks less than 1 % of the time at a length are not tested there
MAX_SHARE = 0.5


def conditional_means(gmm, length: int) -> tuple[np.ndarray, np.ndarray]:
    """(π [M], means [M, D]) of the sampled distribution at ``length``: §4b steps 2 and 4."""
    from inrmotion.generative.sampler import conditional_mean, conditional_weights, standardised_length

    iv = gmm.intervals[0]
    ell = standardised_length(gmm, length)
    weights = conditional_weights(iv, ell)
    return weights, np.stack([conditional_mean(iv, k, ell) for k in range(len(weights))])


def _scales(gmm) -> np.ndarray:
    """[M, D] per-coordinate standard deviations of β given ℓ (the diagonal of the Cholesky factor's
    covariance; for a diagonal file the scales themselves)."""
    chol = np.asarray(gmm.intervals[0]["cholesky"])
    if chol.ndim == 2:
        return chol
    return np.sqrt(np.einsum("mij,mij->mi", chol, chol))


def responsibilities(gmm, codes: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """[N, M] each training code's responsibility under the sampled model at its own length."""
    scales = _scales(gmm)
    out = np.zeros((len(codes), scales.shape[0]))
    for i, (x, L) in enumerate(zip(codes, lengths)):
        w, means = conditional_means(gmm, int(L))
        with np.errstate(divide="ignore"):
            log = np.log(w) - np.log(scales).sum(1) - 0.5 * (((x - means) / scales) ** 2).sum(1)
        log -= log.max()
        r = np.exp(log)
        out[i] = r / r.sum()
    return out


def sampled_collapse(gmm, codes: np.ndarray, lengths: np.ndarray, performances, collapse_ratio: float = 0.1) -> dict:
    """The two tests for one action's length-conditional file; codes [N, D] the action's training code
    means, lengths [N], performances [N] their source clips."""
    if gmm.conditioning != "length":
        return {"conditioning": gmm.conditioning, "tested": False}
    threshold = collapse_ratio * float(np.linalg.norm(codes, axis=1).mean())
    lo, hi = gmm.spans[0][0], gmm.spans[-1][1]
    collapsed_at = {}
    for L in range(lo, hi + 1):
        w, means = conditional_means(gmm, L)
        d = np.sqrt(((means[:, None] - codes[None]) ** 2).sum(-1)).min(axis=1)
        for k in np.flatnonzero((w >= MIN_WEIGHT) & (d < threshold)):
            collapsed_at.setdefault(int(k), []).append(L)
    perf = np.asarray(performances)
    judgeable = len(set(perf.tolist())) >= 2
    resp = responsibilities(gmm, codes, lengths)
    shares = []
    for k in range(resp.shape[1]):
        total = resp[:, k].sum()
        by = {p: resp[perf == p, k].sum() for p in set(perf.tolist())}
        top = max(by, key=by.get)
        shares.append((by[top] / total if total > 0 else math.nan, top))
    dominated = [k for k, (s, _) in enumerate(shares) if judgeable and s >= MAX_SHARE]
    return {"tested": True, "components": resp.shape[1], "collapse_threshold": threshold,
            "mean_collapsed_components": sorted(collapsed_at), "mean_collapsed_lengths":
                {str(k): [min(v), max(v), len(v)] for k, v in collapsed_at.items()},
            "performances": len(set(perf.tolist())), "judgeable": judgeable,
            "dominated_components": dominated if judgeable else None,
            "top_performance_share": [round(float(s), 4) for s, _ in shares],
            "top_performance": [p for _, p in shares]}


def run_sampled_collapse(run, gmms: dict) -> dict:
    """Every action of a run: ``gmms`` maps action index → GMMFile. Summed over actions as well."""
    from inrmotion.evaluate.novelty import performance

    ds = run.dataset
    mu = run.sequence_mu.double().numpy()
    lengths, labels = ds.lengths(), ds.labels()
    perf = np.array([performance(s.source) for s in ds.sequences])
    actions = {}
    for a, g in sorted(gmms.items()):
        m = labels == a
        actions[ds.action_names[a]] = sampled_collapse(g, mu[m, :g.beta_dim], lengths[m], perf[m])
    tested = [v for v in actions.values() if v.get("tested")]
    judged = [v for v in tested if v["judgeable"]]
    return {"actions": actions,
            "components": sum(v["components"] for v in tested),
            "mean_collapsed_components": sum(len(v["mean_collapsed_components"]) for v in tested),
            "judgeable_actions": len(judged),
            "components_in_judgeable_actions": sum(v["components"] for v in judged),
            "dominated_components": sum(len(v["dominated_components"]) for v in judged)}
