"""The latent map of one decoder (`<decoder>/latent_map.json`, docs/artifacts.md and docs/sampling.md §7).

Per action: a 2-D principal-component projection of the action's training sequence codes (the β part of the
posterior means μ_i), the codes themselves (float32, what the decoder was trained on) with each sequence's
length and source, and the code-plausibility reference of ``inrmotion.evaluate.plausibility`` (the median
nearest-training-code distance of 12 draws per trained length), so the browser can place any code on the map,
lift a map point back to a code, play a sequence's reconstruction and score a code the way the evaluation does.
"""

from __future__ import annotations

import base64

import numpy as np

LATENT_MAP_FORMAT = 1
PLAUSIBILITY_SEEDS = 12  # the evaluation's default (plausibility_sweep)


def b64(values: np.ndarray, dtype) -> str:
    return base64.b64encode(np.ascontiguousarray(values, dtype=np.dtype(dtype).newbyteorder("<")).tobytes()).decode()


def pca_axes(codes: np.ndarray) -> tuple[np.ndarray, np.ndarray, list[float]]:
    """Mean [D], two orthonormal axes [2, D] (binary64) and the fraction of variance each explains.

    Deterministic: SVD of the centred codes, each axis' sign chosen so that its largest-magnitude entry is
    positive. With fewer than three distinct codes the missing axes are completed with the first standard
    basis vectors orthogonal to the found ones (Gram–Schmidt), and explain 0."""
    x = codes.astype(np.float64)
    mean = x.mean(axis=0)
    centred = x - mean
    total = float((centred ** 2).sum())
    _, s, vt = np.linalg.svd(centred, full_matrices=False)
    axes, explained = [], []
    for k in range(min(2, len(s))):
        if s[k] <= 1e-12 * max(1.0, s[0]):
            break
        axes.append(vt[k])
        explained.append(float(s[k] ** 2 / total))
    e = 0
    while len(axes) < 2:
        v = np.zeros(x.shape[1])
        v[e] = 1.0
        e += 1
        for a in axes:
            v -= (v @ a) * a
        n = np.linalg.norm(v)
        if n > 1e-6:
            axes.append(v / n)
            explained.append(0.0)
    out = np.stack(axes)
    for k in range(2):
        if out[k, np.argmax(np.abs(out[k]))] < 0:
            out[k] = -out[k]
    return mean, out, explained


def action_map(gmm, betas: np.ndarray, lengths: np.ndarray, sources: list[str]) -> dict:
    """One action's entry. ``betas`` [N, beta_dim] float32 posterior means, ``lengths`` [N], ``sources`` [N]."""
    from inrmotion.evaluate.plausibility import plausibility_sweep

    codes = betas.astype(np.float32)
    mean, axes, explained = pca_axes(codes)
    sweep = plausibility_sweep(gmm, codes.astype(np.float64), lengths, seeds=PLAUSIBILITY_SEEDS)
    return {
        "count": int(len(codes)),
        "mean": b64(mean, np.float64),
        "axes": b64(axes, np.float64),
        "explained": explained,
        "plausibility_reference": sweep.reference,
        "plausibility_seeds": PLAUSIBILITY_SEEDS,
        "codes": b64(codes, np.float32),
        "lengths": [int(n) for n in lengths],
        "sources": list(sources),
    }


def latent_map_dict(run, gmms: dict) -> dict:
    """The whole file for one INR run; ``gmms`` maps action name → GMMFile (the ones being exported)."""
    ds = run.dataset
    mu = run.sequence_mu.detach().float().numpy()
    lengths, labels = ds.lengths(), ds.labels()
    actions = {}
    for a, name in enumerate(ds.action_names):
        mask = labels == a
        if not mask.any() or name not in gmms:
            continue
        idx = np.flatnonzero(mask)
        actions[name] = action_map(gmms[name], mu[idx, :run.beta_dim], lengths[idx], [ds.sequences[i].source for i in idx])
    return {"format_version": LATENT_MAP_FORMAT, "projection": "pca", "beta_dim": int(run.beta_dim), "actions": actions}
