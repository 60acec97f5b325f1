"""Training: typed configs + presets, losses, the alternating trainer, checkpoints/resume, run loading, bench."""

from inrmotion.train.config import LossConfig, ModelConfig, OptimConfig, TrainConfig
from inrmotion.train.presets import PRESETS, get_preset

_LAZY = {"TrainedRun": "inrmotion.train.run", "load_run": "inrmotion.train.run"}


def __getattr__(name: str):
    """Lazy re-exports (PEP 562): `import inrmotion.train.cli` must not import torch (a fast `inrmotion --help`)."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from importlib import import_module

    value = getattr(import_module(module), name)
    globals()[name] = value
    return value


__all__ = ["LossConfig", "ModelConfig", "OptimConfig", "TrainConfig", "PRESETS", "get_preset", "TrainedRun",
           "load_run"]
