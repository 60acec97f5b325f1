"""Training: typed configs and the eight presets (INR and ACTOR), losses, the alternating trainer with
checkpoints and resume, sharded training under torchrun, ACTOR's objective and trainer, run folders and their
packed form (`inrmotion pack`), run loading for the later stages, and the training benchmarks
(docs/training.md)."""

from inrmotion.train.config import LossConfig, ModelConfig, OptimConfig, TrainConfig
from inrmotion.train.presets import PRESETS, get_preset

from inrmotion.lazy import lazy_getattr  # stdlib only

_LAZY = {"TrainedRun": "inrmotion.train.run", "load_run": "inrmotion.train.run"}


__getattr__ = lazy_getattr(__name__, _LAZY, globals())

__all__ = ["LossConfig", "ModelConfig", "OptimConfig", "TrainConfig", "PRESETS", "get_preset", "TrainedRun",
           "load_run"]
