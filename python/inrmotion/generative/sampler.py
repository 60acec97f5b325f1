"""The reference sampler of docs/sampling.md §4: (GMM file, length, seed) → interval, component, β, code.

The browser's sampler implements the same page; tests/vectors/sampling.json pins the two together.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from inrmotion.generative.gmm_json import GMMFile, parse_gmm_dict
from inrmotion.generative.intervals import clamp_length, select_interval
from inrmotion.generative.prng import Xoshiro128


# §4b step 4's bound on d = ℓ − μ_ℓk, in units of σ_ℓk: √3 (binary64), the half-width of a uniform spread of
# standard deviation σ_ℓk. A component's slope b_k is fitted on the lengths its own sequences have; past that
# range the line is an extrapolation (a two-sequence component's slope through two lengths), and unbounded it
# drew β 2–4× farther from every training code than at trained lengths (jump at 76–80 frames; docs/sampling.md).
EXTRAPOLATION_BOUND = 1.7320508075688772


def round_length(length) -> int:
    """The one rule for a requested length in both samplers: ⌊L + 0.5⌋ (a half rounds up), so 59.5 → 60 and
    60.49 → 60 in Python and in the browser alike (docs/sampling.md §4.1)."""
    value = float(length)
    if not math.isfinite(value):
        raise ValueError(f"length {length!r} is not a finite number of frames")
    return int(math.floor(value + 0.5))


class LengthClampedWarning(UserWarning):
    """The requested length lies outside every interval of the action; it was clamped to the trained range."""


@dataclass
class CodeSample:
    requested_length: int
    length: int  # after clamping into the trained range
    interval: int
    component: int
    u: float  # the uniform that chose the component
    weights: np.ndarray  # [M] the component weights u was compared with (conditional on L for "length" files)
    epsilon: np.ndarray  # [beta_dim] standard normals
    beta: np.ndarray  # [beta_dim] binary64
    code: np.ndarray  # [code_dim] binary64 (cast to float32 for the decoder)


def choose_component(weights, u: float) -> int:
    """First k with u < Σ_{i<=k} w_i, accumulated in binary64 in file order; the last if none (rounding)."""
    c = 0.0
    for k, w in enumerate(weights):
        c += float(w)
        if u < c:
            return k
    return len(weights) - 1


def triangular_transform(mean: np.ndarray, chol: np.ndarray, eps: np.ndarray) -> np.ndarray:
    """β_i = μ_i + s_i with s_i = ((0 + L_i0 ε_0) + L_i1 ε_1) + … + L_ii ε_i (j ascending, binary64).

    np.cumsum is a sequential accumulation, so row i's i-th partial sum is exactly that order of additions.
    """
    partial = np.cumsum(chol * eps[None, :], axis=1)
    return mean + np.diagonal(partial)


def compose(beta: np.ndarray, alpha: np.ndarray, composition: str) -> np.ndarray:
    if composition == "concat":
        return np.concatenate([beta, alpha])
    if composition == "add":
        return beta + alpha
    raise ValueError(f"unknown composition {composition!r}")


def standardised_length(gmm: GMMFile, length: int) -> float:
    """ℓ = (L − mean) / scale (docs/sampling.md §4b step 1), binary64."""
    st = gmm.length_standardisation
    return (float(length) - st["mean"]) / st["scale"]


def conditional_weights(iv: dict, ell: float) -> np.ndarray:
    """§4b step 2: w_k · N(ℓ; μ_ℓk, σ_ℓk²) normalised, in log space with the maximum subtracted, in file
    order. A zero weight stays zero."""
    logs = []
    for w, m, s in zip(iv["weights"], iv["length_means"], iv["length_scales"]):
        z = (ell - float(m)) / float(s)
        logs.append(math.log(w) - math.log(float(s)) - 0.5 * (z * z) if w > 0 else -math.inf)
    top = max(logs)
    r = [math.exp(g - top) if g > -math.inf else 0.0 for g in logs]
    total = 0.0
    for v in r:
        total += v
    return np.array([v / total for v in r])


def sample_code(gmm, length: int, seed: int, warn: bool = True) -> CodeSample:
    """Draw one motion code. gmm: a GMMFile or the GMM file's JSON dict. A length outside the trained range
    is clamped into it with a LengthClampedWarning (docs/sampling.md §4.1)."""
    if not isinstance(gmm, GMMFile):
        gmm = parse_gmm_dict(gmm)
    length = round_length(length)
    clamped = clamp_length(gmm.spans, length)
    if clamped != length and warn:
        lo, hi = clamp_length(gmm.spans, 0), clamp_length(gmm.spans, 1 << 30)
        warnings.warn(f"action '{gmm.action}': length {length} is outside the trained range {lo}..{hi} "
                      f"frames; using {clamped}", LengthClampedWarning, stacklevel=2)
    index = select_interval(gmm.spans, clamped)
    iv = gmm.intervals[index]
    rng = Xoshiro128(seed)
    u = rng.uniform()
    if gmm.conditioning == "length":
        ell = standardised_length(gmm, clamped)
        weights = conditional_weights(iv, ell)
        k = choose_component(weights, u)
        eps = rng.normals(gmm.beta_dim)
        beta = triangular_transform(conditional_mean(iv, k, ell), iv["cholesky"][k], eps)
    else:
        weights = iv["weights"]
        k = choose_component(weights, u)
        eps = rng.normals(gmm.beta_dim)
        beta = triangular_transform(iv["means"][k], iv["cholesky"][k], eps)
    code = compose(beta, gmm.alpha_mean, gmm.composition)
    return CodeSample(requested_length=length, length=clamped, interval=index, component=k, u=u,
                      weights=np.asarray(weights, np.float64), epsilon=eps, beta=beta, code=code)


def bounded_offset(iv: dict, k: int, ell: float) -> float:
    """§4b step 4: d = ℓ − μ_ℓk clamped to [−c σ_ℓk, c σ_ℓk], c = EXTRAPOLATION_BOUND (binary64: one
    subtraction, one multiply, then min/max)."""
    d = ell - float(iv["length_means"][k])
    bound = EXTRAPOLATION_BOUND * float(iv["length_scales"][k])
    return min(max(d, -bound), bound)


def conditional_mean(iv: dict, k: int, ell: float) -> np.ndarray:
    """§4b step 4: μ_βk + b_k · d with the bounded offset d, one multiply and one add per element (binary64)."""
    return iv["means"][k] + iv["slopes"][k] * bounded_offset(iv, k, ell)


def sample_betas(gmm: GMMFile, interval: int, count: int, seed: int) -> np.ndarray:
    """count draws of β from one interval file's GMM, seeds seed, seed + 1, … (the browser's "new sample")."""
    iv = gmm.intervals[interval]
    out = np.empty((count, gmm.beta_dim))
    for n in range(count):
        rng = Xoshiro128((seed + n) & 0xFFFFFFFF)
        k = choose_component(iv["weights"], rng.uniform())
        out[n] = triangular_transform(iv["means"][k], iv["cholesky"][k], rng.normals(gmm.beta_dim))
    return out
