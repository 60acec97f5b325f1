"""The per-action GMM file (docs/artifacts.md, gmm/<action>.json): writing, reading and validation.

Full covariances are stored as their lower-triangular Cholesky factors, row by row (`cholesky`); diagonal
ones as their standard deviations (`scale`, the diagonal of the same factor). Every factor is validated
positive definite before writing and again after rounding to the stored dtype (a triangular factor with a
positive diagonal always gives a positive-definite covariance L·Lᵀ), so the browser never sees a bad one.
Format 3 adds `conditioning`: "intervals" (Algorithm 1) or "length" (one GMM over (β, length), sampled
conditionally on the requested length: docs/sampling.md §4b); formats 1 and 2 are interval files and are
still read (format 1: full covariances, no `covariance` field).
"""

from __future__ import annotations

import base64
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from inrmotion.errors import UserError
from inrmotion.generative.gmm import COVARIANCES, GMMFit, cholesky_factors

FORMAT_VERSION = 3
READABLE_VERSIONS = (1, 2, 3)  # 1: before the `covariance` field; always full. 3: `conditioning`
CONDITIONINGS = ("intervals", "length")
DTYPES = {"float32": np.dtype("<f4"), "float16": np.dtype("<f2"), "float64": np.dtype("<f8")}
COMPOSITIONS = ("concat", "add")
FACTOR_KEY = {"full": "cholesky", "diag": "scale"}  # the component field that holds the factor, per covariance


def encode_array(values: np.ndarray, dtype: str) -> str:
    return base64.b64encode(np.ascontiguousarray(values, dtype=DTYPES[dtype]).tobytes()).decode("ascii")


def decode_array(text: str, dtype: str, count: int, where: str) -> np.ndarray:
    try:
        raw = base64.b64decode(text.encode("ascii"), validate=True)
    except (ValueError, AttributeError) as err:
        raise UserError(f"{where}: not valid base64 ({err}); re-run `inrmotion fit`") from None
    itemsize = DTYPES[dtype].itemsize
    if len(raw) != count * itemsize:
        raise UserError(f"{where}: holds {len(raw) // itemsize} {dtype} values, expected {count}; "
                        "the file is truncated or from another model — re-run `inrmotion fit`")
    return np.frombuffer(raw, dtype=DTYPES[dtype]).astype(np.float64)


def tril_pack(chol: np.ndarray) -> np.ndarray:
    """Lower triangle row by row: L00, L10, L11, L20, L21, L22, …"""
    return chol[np.tril_indices(chol.shape[0])]


def tril_unpack(packed: np.ndarray, dim: int) -> np.ndarray:
    out = np.zeros((dim, dim), dtype=np.float64)
    out[np.tril_indices(dim)] = packed
    return out


@dataclass
class GMMFile:
    """A parsed GMM file with decoded arrays (binary64 values of the stored dtype)."""

    action: str
    decoder: str
    composition: str
    beta_dim: int
    alpha_dim: int
    alpha_mean: np.ndarray  # [alpha_dim]
    dtype: str
    # start, end, weights [M], means [M, D], cholesky [M, D, D] (diagonal matrices for covariance "diag"), fit
    intervals: list[dict]
    covariance: str = "full"
    source: str = "<memory>"
    conditioning: str = "intervals"
    # "length" files: ℓ = (L − mean) / scale; each interval dict then also holds length_means [M],
    # length_scales [M] and slopes [M, D]
    length_standardisation: dict | None = None

    @property
    def spans(self) -> list[tuple[int, int]]:
        return [(iv["start"], iv["end"]) for iv in self.intervals]


def gmm_file_dict(action: str, decoder: str, composition: str, alpha_mean, fits: list[tuple[int, int, GMMFit]],
                  dtype: str = "float32", where: str = "gmm", length_standardisation: dict | None = None) -> dict:
    """The JSON-ready dict for one action. fits: (start, end, GMMFit) per interval; a length-conditional file
    (``length_standardisation`` {"mean", "scale"} given) has exactly one, spanning the trained lengths, fitted
    by fit_length_gmm. Raises UserError if a covariance is not positive definite (before or after rounding)."""
    if dtype not in DTYPES:
        raise UserError(f"{where}: dtype {dtype!r} is not supported; use one of {sorted(DTYPES)}")
    alpha_mean = np.asarray(alpha_mean, dtype=np.float64).reshape(-1)
    kinds = {fit.covariance for _, _, fit in fits}
    if len(kinds) != 1:
        raise UserError(f"{where}: action '{action}' mixes covariance types {sorted(kinds)}; fit all its intervals alike")
    covariance = kinds.pop()
    conditioning = "intervals" if length_standardisation is None else "length"
    if conditioning == "length" and (len(fits) != 1 or fits[0][2].length_means is None):
        raise UserError(f"{where}: a length-conditional file holds one (β, length) GMM; got {len(fits)} interval fits")
    intervals = []
    beta_dim = None
    for i, (start, end, fit) in enumerate(fits):
        try:
            chol = cholesky_factors(fit.covariances)
        except ValueError as err:
            raise UserError(f"{where}: action '{action}', interval {i} [{start}, {end}]: {err}; "
                            "nothing was written — refit (another seed or a larger reg_covar)") from None
        beta_dim = fit.means.shape[1]
        components = []
        for k in range(fit.components):
            values = _pack_factor(chol[k], covariance)
            stored = values.astype(DTYPES[dtype]).astype(np.float64)
            if not np.all(np.diag(_unpack_factor(stored, covariance, beta_dim)) > 0) or not np.all(np.isfinite(stored)):
                raise UserError(f"{where}: action '{action}', interval {i}, component {k}: the Cholesky factor "
                                f"is not positive definite once rounded to {dtype}; store float32")
            component = {"weight": float(fit.weights[k]), "mean": encode_array(fit.means[k], dtype),
                         FACTOR_KEY[covariance]: encode_array(values, dtype)}
            if conditioning == "length":
                component["length_mean"] = float(fit.length_means[k])
                component["length_scale"] = float(fit.length_scales[k])
                if covariance == "full" or np.any(fit.slopes[k] != 0):  # optional in diagonal files
                    component["slope"] = encode_array(fit.slopes[k], dtype)
            components.append(component)
        intervals.append({"start": int(start), "end": int(end), "components": components,
                          "fit": {"components": fit.components, "attempts": fit.attempts,
                                  "population": fit.population, "collapsed": fit.collapsed}})
    out = {"format_version": FORMAT_VERSION, "action": action, "decoder": decoder, "composition": composition,
           "beta_dim": int(beta_dim), "alpha_dim": int(alpha_mean.size),
           "alpha_mean": [float(v) for v in alpha_mean], "dtype": dtype, "covariance": covariance,
           "conditioning": conditioning, "intervals": intervals}
    if conditioning == "length":
        out["length_standardisation"] = {"mean": float(length_standardisation["mean"]),
                                         "scale": float(length_standardisation["scale"])}
    return out


def write_json_atomic(path: Path, data: dict) -> int:
    """Write compact JSON via a temp file + rename (inrmotion.atomic: the umask's mode); returns the byte size."""
    import io

    from inrmotion.atomic import atomic_write_bytes

    def dump(f):  # streamed, as json.dump writes it: a 2 MB file is never built in memory twice
        text = io.TextIOWrapper(f, encoding="utf-8")
        json.dump(data, text, separators=(",", ":"), allow_nan=False)
        text.flush()
        text.detach()  # leave the file to atomic_write_bytes (fsync, mode, rename)

    path = Path(path)
    atomic_write_bytes(path, dump)
    return path.stat().st_size


def read_gmm_file(path: Path) -> GMMFile:
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise UserError(f"{path}: GMM file not found; run `inrmotion fit` for this run first") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise UserError(f"{path}: not valid JSON ({err}); re-run `inrmotion fit`") from None
    return parse_gmm_dict(data, source=str(path))


def parse_gmm_dict(data: dict, source: str = "<memory>") -> GMMFile:
    """Validate a GMM dict (the JSON) field by field and decode its arrays."""
    def bad(field, problem):
        raise UserError(f"{source}: field '{field}' {problem}; re-run `inrmotion fit` to rewrite the file")

    if not isinstance(data, dict):
        bad("(top level)", "is not an object")
    for key in ("format_version", "action", "decoder", "composition", "beta_dim", "alpha_dim", "alpha_mean",
                "dtype", "intervals"):
        if key not in data:
            bad(key, "is missing")
    if data["format_version"] not in READABLE_VERSIONS:
        bad("format_version", f"is {data['format_version']!r}, this reader knows {list(READABLE_VERSIONS)}")
    if data["format_version"] >= 2 and "covariance" not in data:
        bad("covariance", "is missing")
    if data["format_version"] >= 3 and "conditioning" not in data:
        bad("conditioning", "is missing")
    conditioning = data.get("conditioning", "intervals")
    if conditioning not in CONDITIONINGS:
        bad("conditioning", f"is {conditioning!r}, expected one of {list(CONDITIONINGS)}")
    standardisation = None
    if conditioning == "length":
        standardisation = data.get("length_standardisation")
        if not (isinstance(standardisation, dict) and _finite_number(standardisation.get("mean"))
                and _finite_number(standardisation.get("scale")) and standardisation["scale"] > 0):
            bad("length_standardisation", "must be {mean, scale} with finite numbers and scale > 0")
        if not isinstance(data["intervals"], list) or len(data["intervals"]) != 1:
            bad("intervals", "must hold exactly one entry (the trained length range) in a length-conditional file")
    covariance = data.get("covariance", "full")
    if covariance not in COVARIANCES:
        bad("covariance", f"is {covariance!r}, expected one of {list(COVARIANCES)}")
    if data["dtype"] not in DTYPES:
        bad("dtype", f"is {data['dtype']!r}, expected one of {sorted(DTYPES)}")
    if data["composition"] not in COMPOSITIONS:
        bad("composition", f"is {data['composition']!r}, expected one of {list(COMPOSITIONS)}")
    d, da = data["beta_dim"], data["alpha_dim"]
    if not (isinstance(d, int) and d > 0 and isinstance(da, int) and da > 0):
        bad("beta_dim/alpha_dim", f"are {d!r}/{da!r}, expected positive integers")
    alpha = np.asarray(data["alpha_mean"], dtype=np.float64)
    if alpha.shape != (da,) or not np.all(np.isfinite(alpha)):
        bad("alpha_mean", f"must be {da} finite numbers")
    if data["composition"] == "add" and d != da:
        bad("composition", f"is 'add' but beta_dim {d} != alpha_dim {da}")
    if not isinstance(data["intervals"], list) or not data["intervals"]:
        bad("intervals", "must be a non-empty list")
    dtype = data["dtype"]
    intervals = []
    for i, iv in enumerate(data["intervals"]):
        where = f"intervals[{i}]"
        if not (isinstance(iv.get("start"), int) and isinstance(iv.get("end"), int) and 1 <= iv["start"] <= iv["end"]):
            bad(where, f"has start/end {iv.get('start')!r}/{iv.get('end')!r}, expected integers 1 <= start <= end")
        comps = iv.get("components")
        if not isinstance(comps, list) or not comps:
            bad(f"{where}.components", "must be a non-empty list")
        weights = np.array([c.get("weight", math.nan) for c in comps], dtype=np.float64)
        if not np.all(np.isfinite(weights)) or np.any(weights < 0) or abs(weights.sum() - 1) > 1e-6:
            bad(f"{where}.components[*].weight", f"must be non-negative and sum to 1 (sum {weights.sum()!r})")
        means = np.stack([decode_array(c.get("mean", ""), dtype, d, f"{source}: {where}.components[{k}].mean")
                          for k, c in enumerate(comps)])
        key = FACTOR_KEY[covariance]
        chol = np.stack([_unpack_factor(decode_array(c.get(key, ""), dtype, factor_size(covariance, d),
                                                     f"{source}: {where}.components[{k}].{key}"), covariance, d)
                         for k, c in enumerate(comps)])
        for k in range(len(comps)):
            if not np.all(np.isfinite(chol[k])) or not np.all(np.diag(chol[k]) > 0) or not np.all(np.isfinite(means[k])):
                bad(f"{where}.components[{k}].{key}", "is not a positive-definite Cholesky factor "
                    "(non-positive diagonal or non-finite values)")
        entry = {"start": iv["start"], "end": iv["end"], "weights": weights, "means": means,
                 "cholesky": chol, "fit": iv.get("fit", {})}
        if conditioning == "length":
            entry.update(_length_fields(comps, covariance, dtype, d, f"{source}: {where}", bad))
        intervals.append(entry)
    covered = None
    for start, end in sorted((iv["start"], iv["end"]) for iv in intervals):
        if covered is not None and start > covered + 1:
            bad("intervals", f"leave lengths {covered + 1}..{start - 1} uncovered; they must cover the whole range")
        covered = end if covered is None else max(covered, end)
    return GMMFile(action=data["action"], decoder=data["decoder"], composition=data["composition"], beta_dim=d,
                   alpha_dim=da, alpha_mean=alpha, dtype=dtype, intervals=intervals, covariance=covariance,
                   source=source, conditioning=conditioning, length_standardisation=standardisation)


def _finite_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _length_fields(comps: list, covariance: str, dtype: str, d: int, where: str, bad) -> dict:
    """length_means [M], length_scales [M], slopes [M, D] of a length-conditional interval's components."""
    means, scales, slopes = [], [], []
    for k, c in enumerate(comps):
        mean, scale = c.get("length_mean"), c.get("length_scale")
        if not (_finite_number(mean) and _finite_number(scale) and scale > 0):
            bad(f"intervals[0].components[{k}].length_mean/length_scale", "must be finite numbers with scale > 0")
        means.append(float(mean))
        scales.append(float(scale))
        if covariance == "full" or "slope" in c:  # required in full files, optional in diagonal ones
            slope = decode_array(c.get("slope", ""), dtype, d, f"{where}.components[{k}].slope")
            if not np.all(np.isfinite(slope)):
                bad(f"intervals[0].components[{k}].slope", "holds non-finite values")
            slopes.append(slope)
        else:
            slopes.append(np.zeros(d))
    return {"length_means": np.array(means), "length_scales": np.array(scales), "slopes": np.stack(slopes)}


def factor_size(covariance: str, d: int) -> int:
    """Stored values of one component's factor: the packed lower triangle (full) or the D scales (diag)."""
    return d if covariance == "diag" else d * (d + 1) // 2


def _pack_factor(chol: np.ndarray, covariance: str) -> np.ndarray:
    """The stored values of a [D, D] lower-triangular factor; the inverse of `_unpack_factor`."""
    return np.diag(chol) if covariance == "diag" else tril_pack(chol)


def _unpack_factor(values: np.ndarray, covariance: str, d: int) -> np.ndarray:
    """The [D, D] lower-triangular factor from its stored values: the packed lower triangle, or diag(scale)."""
    return np.diag(values) if covariance == "diag" else tril_unpack(values, d)
