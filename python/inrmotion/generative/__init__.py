"""The generative model: Algorithm 1 intervals, GMMs with collapse detection, the docs/sampling.md PRNG and
the reference sampler."""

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
