"""tests/vectors/actor_prior.json: ACTOR's prior draws (docs/sampling.md §6) for the TypeScript sampler.

    inrmotion actor-vectors --out tests/vectors

Needs no model: fixed float32 biases (odd and even sizes), four seeds, and Python's codes.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from inrmotion.generative.actor_prior import actor_code
from inrmotion.generative.prng import Xoshiro128

SEEDS = (0, 1, 12345, 4294967295)  # the ends of the seed range and two ordinary seeds


def actor_prior_vectors() -> dict:
    rng = np.random.default_rng(15)
    cases = []
    for dim in (7, 128):
        bias = (rng.normal(size=dim) * 2).astype(np.float32)
        for seed in SEEDS:
            cases.append({"seed": seed, "bias": [float(v) for v in bias],
                          "epsilon": [float(v) for v in Xoshiro128(seed).normals(dim)],
                          "code": [float(v) for v in actor_code(bias, seed)]})
    return {"format_version": 1,
            "description": "docs/sampling.md section 6: epsilon = normals(dim) of a generator seeded with seed "
                           "(binary64, compare to ~1e-12); code = float32(epsilon + bias), float32 values",
            "cases": cases}


def write_actor_vectors(out_dir: Path) -> Path:
    path = Path(out_dir) / "actor_prior.json"
    from inrmotion.train.checkpoint import atomic_write_json

    atomic_write_json(path, actor_prior_vectors())
    return path


def main(argv=None) -> int:
    """`python -m inrmotion.export.actor_vectors` is `inrmotion actor-vectors` (one parser: inrmotion/cli.py)."""
    from inrmotion.cli import run_module

    return run_module("inrmotion.export.actor_vectors", argv)

if __name__ == "__main__":
    sys.exit(main())
