"""Judging a run (docs/evaluation.md): the recognizer, FID / accuracy / diversity / multimodality / MMS, motion
metrics, the replicated protocol with its real, reconstructed and replay rows, completeness per length, novelty
(data copying), the slider sweep, collapse on the sampled distribution, the reports, the INR-vs-ACTOR comparison
and the paper's ablations beside the paper's published values."""

from inrmotion.lazy import lazy_getattr  # stdlib only

_LAZY = {**{n: "inrmotion.evaluate.metrics" for n in ("accuracy", "confidence_interval", "diversity", "fid", "mms",
                                                        "multimodality")},
         "EvalConfig": "inrmotion.evaluate.protocol", "evaluate": "inrmotion.evaluate.protocol",
         **{n: "inrmotion.evaluate.recognizer" for n in ("Recognizer", "load_recognizer", "save_recognizer")}}


__getattr__ = lazy_getattr(__name__, _LAZY, globals())

__all__ = ["EvalConfig", "Recognizer", "accuracy", "confidence_interval", "diversity", "evaluate", "fid",
           "load_recognizer", "mms", "multimodality", "save_recognizer"]
