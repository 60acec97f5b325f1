"""The generative model: the length-conditional (β, length) GMM per action that `inrmotion fit` writes by default,
Algorithm 1's intervals, collapse detection, the GMM files the browser reads, the PRNG shared with the browser,
the reference sampler, ACTOR's prior, generation to files, completion from a clip and foot locking
(docs/sampling.md)."""

from inrmotion.lazy import lazy_getattr  # stdlib only

_LAZY = {**{n: "inrmotion.generative.gmm" for n in ("GMMConfig", "GMMFit", "fit_gmm", "is_collapsed")},
         **{n: "inrmotion.generative.gmm_json" for n in ("GMMFile", "gmm_file_dict", "parse_gmm_dict", "read_gmm_file")},
         **{n: "inrmotion.generative.intervals" for n in ("Interval", "clamp_length", "fit_intervals", "select_interval")},
         "Xoshiro128": "inrmotion.generative.prng",
         "LengthClampedWarning": "inrmotion.generative.sampler", "sample_code": "inrmotion.generative.sampler"}


__getattr__ = lazy_getattr(__name__, _LAZY, globals())

__all__ = [
    "GMMConfig", "GMMFit", "fit_gmm", "is_collapsed", "GMMFile", "gmm_file_dict", "parse_gmm_dict", "read_gmm_file",
    "Interval", "clamp_length", "fit_intervals", "select_interval", "Xoshiro128", "LengthClampedWarning", "sample_code",
]
