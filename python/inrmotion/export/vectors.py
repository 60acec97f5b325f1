"""Python → TypeScript test vectors (tests/vectors/), written from an exported model folder.

    inrmotion vectors --model public/models/default --out tests/vectors

prng.json (docs/sampling.md §1–3), gmm_formats.json (§4 on small files of each GMM form) and
sampling_edges.json (§4's edges: ties, boundaries, zero weights) need no model; sampling.json, fk.json,
decoder.json, sixd_repair.json and foot_lock.json are computed from
the exported folder only (its GMM JSON, skeleton.json and decoder.onnx), exactly as the browser would see it.
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
from pathlib import Path

from inrmotion.generative.prng import Xoshiro128

# 1640531527 = 2^32 - 0x9e3779b9: SplitMix32's first word is 0 (a zero word is kept; only an all-zero state is not)
PRNG_SEEDS = (0, 1, 12345, 4294967295, 1640531527)


def prng_vectors() -> dict:
    cases = []
    for seed in PRNG_SEEDS:
        g = Xoshiro128(seed)
        u32 = [g.next_u32() for _ in range(16)]
        g = Xoshiro128(seed)
        uniforms = [g.uniform() for _ in range(4)]
        g = Xoshiro128(seed)
        normals = [float(v) for v in g.normals(9)]
        cases.append({"seed": seed, "state": Xoshiro128(seed).s, "u32": u32, "uniform": uniforms,
                      "normals": normals})
    return {
        "format_version": 1,
        "description": "docs/sampling.md §1-3. Each list comes from a freshly seeded generator: "
                       "state = the SplitMix32 seeding s[0..3]; u32 = the first 16 next_u32(); "
                       "uniform = the first 4 uniform(); normals = normals(9) (5 Box-Muller pairs, the "
                       "last second value dropped). Normals are binary64; compare to ~1e-12.",
        "cases": cases,
    }


def gmm_format_vectors() -> dict:
    """Small GMM files of every stored form (full and diagonal covariance, interval and length-conditional
    format 3, a format-2 diagonal and a format-1 full file)
    with Python's samples of them, so the browser's decoding of each form is pinned whatever the shipped
    model uses."""
    import numpy as np

    from inrmotion.generative.gmm import GMMFit
    from inrmotion.generative.gmm_json import gmm_file_dict
    from inrmotion.generative.sampler import sample_code

    rng = np.random.default_rng(2026)
    dim = 6

    def fit(covariance: str) -> GMMFit:
        a = rng.normal(size=(2, dim, dim)) * 0.5
        cov = np.einsum("kij,klj->kil", a, a) + 0.1 * np.eye(dim)
        if covariance == "diag":
            cov = np.stack([np.diag(np.diag(c)) for c in cov])
        return GMMFit(weights=np.array([0.3, 0.7]), means=rng.normal(size=(2, dim)) * 2, covariances=cov,
                      components=2, attempts=1, collapsed=False, population=100, covariance=covariance)

    files = {}
    for name, covariance, dtype, composition in (("full", "full", "float32", "concat"),
                                                 ("diag", "diag", "float16", "add")):
        files[name] = gmm_file_dict("walk", "mlp", composition, rng.normal(size=dim),
                                    [(30, 70, fit(covariance)), (60, 120, fit(covariance))], dtype=dtype)
    files["format_1_full"] = {k: v for k, v in files["full"].items() if k not in ("covariance", "conditioning")} \
        | {"format_version": 1}
    files["format_2_diag"] = {k: v for k, v in files["diag"].items() if k != "conditioning"} | {"format_version": 2}
    # Length-conditional files (§4b): three components spread over the standardised length, one with weight 0;
    # both carry slopes (a diagonal file may), and lengths 30 and 120 lie past √3 σ_ℓk of the component they
    # draw, so §4b step 4's bound on d is pinned for both factor kinds
    for name, covariance, dtype in (("length_full", "full", "float32"), ("length_diag", "diag", "float16")):
        base = fit(covariance)
        cov = np.concatenate([base.covariances, base.covariances[:1]])
        conditional = GMMFit(weights=np.array([0.25, 0.75, 0.0]), means=rng.normal(size=(3, dim)) * 2,
                             covariances=cov, components=3, attempts=1, collapsed=False, population=100,
                             covariance=covariance, length_means=np.array([-1.2, 0.4, 0.0]),
                             length_scales=np.array([0.5, 0.8, 1.0]),
                             slopes=rng.normal(size=(3, dim)))
        files[name] = gmm_file_dict("getup", "transformer", "concat", rng.normal(size=dim),
                                    [(30, 120, conditional)], dtype=dtype,
                                    length_standardisation={"mean": 70.0, "scale": 25.0})
    cases = []
    for name, data in files.items():
        # 59.5 and 60.49: §4.1's one rounding rule for non-integer lengths (⌊L + 0.5⌋ → 60, 60)
        for length, seed in ((30, 0), (65, 7), (120, 4294967295), (90, 12345), (20, 3), (44, 99), (59.5, 5),
                             (60.49, 5), (110, 21)):
            s = sample_code(data, length, seed, warn=False)
            cases.append({"file": name, "length": length, "clamped_length": s.length, "seed": seed,
                          "interval": s.interval,
                          "component": s.component, "u": s.u, "weights": [float(v) for v in s.weights],
                          "beta": [float(v) for v in s.beta], "code": [float(v) for v in s.code]})
    return {"format_version": 2,
            "description": "docs/sampling.md §4 (interval files) and §4b (length-conditional files) on small GMM "
                           "files of each stored form (docs/artifacts.md): interval/component/u exactly, "
                           "the component weights used (conditional on the length for §4b), beta and code "
                           "to ~1e-12. Lengths outside a file's range are clamped first (§4.1).",
            "files": files, "cases": cases}


# Weight lists for the component-choice edges: a boundary, binary64 rounding of the running sum (0.1 + 0.2),
# zero weights first / in the middle / last, and a running sum that ends below the largest uniform (the last
# component is taken).
EDGE_WEIGHTS = ([0.25, 0.75], [0.1, 0.2, 0.7], [0.0, 1.0], [0.5, 0.0, 0.5], [0.0, 0.0, 1.0],
                [0.5, 0.5 - 1e-12], [0.5, 0.4999999995], [0.4, 0.6, 0.0], [0.3, 0.0, 0.0, 0.7])
# Interval layouts with integer lengths exactly between two (or three) containing intervals' midpoints.
EDGE_SPANS = ([(30, 60), (50, 80), (70, 150)], [(30, 70), (60, 120)], [(20, 40), (30, 50), (40, 60)],
              [(10, 50), (20, 40), (0, 60)])
MAX_UNIFORM = 1 - 2.0 ** -32  # the largest uniform() (docs/sampling.md §2)


def is_tie(spans, length: int) -> bool:
    """length is inside two or more intervals whose midpoints are equally near and nearest."""
    d = sorted(abs((a + b) / 2 - length) for a, b in spans if a <= length <= b)
    return len(d) > 1 and d[0] == d[1]


def read_spans(data: dict) -> list[tuple[int, int]]:
    return [(iv["start"], iv["end"]) for iv in data["intervals"]]


def edge_vectors() -> dict:
    """sampling_edges.json: component choice at cumulative-weight boundaries and with zero weights, interval
    choice at every length of layouts with ties, and whole draws at a tie length. (The shipped length-
    conditional files have one span each, so the shipped model has no tie lengths today.)"""
    import math

    from inrmotion.generative.intervals import select_interval
    from inrmotion.generative.sampler import choose_component, sample_code

    components = []
    for weights in EDGE_WEIGHTS:
        sums, c = [], 0.0
        for w in weights:  # the running sum exactly as choose_component accumulates it
            c += w
            sums.append(c)
        us = {0.0, MAX_UNIFORM} | {v for s in sums for v in (s, math.nextafter(s, 0.0), math.nextafter(s, 1.0))}
        # u in [0, 1) and 0 or ≥ 2^-32 (uniform()'s step): no subnormals, which flush-to-zero modes would alter
        for u in sorted(v for v in us if v == 0.0 or 2.0 ** -32 <= v < 1.0):
            components.append({"weights": weights, "u": u, "component": choose_component(weights, u)})
    intervals = []
    for spans in EDGE_SPANS:
        lo, hi = min(a for a, _ in spans), max(b for _, b in spans)
        intervals.append({"spans": [list(s) for s in spans], "intervals": [select_interval(spans, n)
                                                                           for n in range(lo, hi + 1)],
                          "ties": [n for n in range(lo, hi + 1) if is_tie(spans, n)]})
    sampled = []
    files = gmm_format_vectors()["files"]
    for name in ("full", "diag"):  # spans (30, 70) and (60, 120): L = 70 is 20 frames from both midpoints
        for seed in (0, 7, 4294967295):
            s = sample_code(files[name], 70, seed)
            sampled.append({"file": name, "length": 70, "seed": seed, "interval": s.interval,
                            "component": s.component, "u": s.u, "beta": [float(v) for v in s.beta]})
    return {"format_version": 1,
            "description": "docs/sampling.md §4.1 and §4 step 3 at their edges, from Python's sampler: "
                           "component_choice = choose_component(weights, u) for u on, just below and just above "
                           "every running sum of the weights (binary64, file order), 0 and the largest uniform; "
                           "interval_choice = select_interval at every length of each layout (ties = lengths "
                           "equally near two or more midpoints: the lower index wins); sampled_ties = whole draws "
                           "from gmm_formats.json's 'full' and 'diag' files at their tie length 70 "
                           "(interval/component/u exactly, beta to ~1e-12).",
            "component_choice": components, "interval_choice": intervals, "sampled_ties": sampled}


def write_json(path: Path, data: dict, indent: int | None = 1) -> None:
    """Atomic write (temp file in the same folder + rename)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(data, f, indent=indent, separators=None if indent else (",", ":"), allow_nan=False)
            f.write("\n")
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_vectors(out: Path, model: Path | None = None) -> list[str]:
    """Every vector file into ``out``: the model-free ones always, the model's own with ``model``."""
    write_json(out / "prng.json", prng_vectors())
    write_json(out / "gmm_formats.json", gmm_format_vectors())
    write_json(out / "sampling_edges.json", edge_vectors())
    written = ["prng.json", "gmm_formats.json", "sampling_edges.json"]
    if model is not None:
        from inrmotion.export.cleanup_vectors import write_cleanup_vectors
        from inrmotion.export.model_vectors import write_model_vectors

        written += write_model_vectors(model, out)
        written += write_cleanup_vectors(model, out)
    return written


def main(argv=None) -> int:
    """`python -m inrmotion.export.vectors` is `inrmotion vectors` (one parser: inrmotion/cli.py)."""
    from inrmotion.cli import run_module

    return run_module("inrmotion.export.vectors", argv)

if __name__ == "__main__":
    sys.exit(main())
