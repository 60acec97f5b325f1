"""The generative model: Algorithm 1 intervals, GMMs with collapse detection, the docs/sampling.md PRNG and
the reference sampler."""

_LAZY = {**{n: "inrmotion.generative.gmm" for n in ("GMMConfig", "GMMFit", "fit_gmm", "is_collapsed")},
         **{n: "inrmotion.generative.gmm_json" for n in ("GMMFile", "gmm_file_dict", "parse_gmm_dict", "read_gmm_file")},
         **{n: "inrmotion.generative.intervals" for n in ("Interval", "clamp_length", "fit_intervals", "select_interval")},
         "Xoshiro128": "inrmotion.generative.prng",
         "LengthClampedWarning": "inrmotion.generative.sampler", "sample_code": "inrmotion.generative.sampler"}


def __getattr__(name: str):
    """Lazy re-exports (PEP 562): `import inrmotion.generative.cli` must not import torch (a fast `inrmotion --help`)."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from importlib import import_module

    value = getattr(import_module(module), name)
    globals()[name] = value
    return value


__all__ = [
    "GMMConfig", "GMMFit", "fit_gmm", "is_collapsed", "GMMFile", "gmm_file_dict", "parse_gmm_dict", "read_gmm_file",
    "Interval", "clamp_length", "fit_intervals", "select_interval", "Xoshiro128", "LengthClampedWarning", "sample_code",
]
