"""The evaluation protocol: Action2Motion-style recognizer, FID / accuracy / diversity / multimodality / MMS,
motion metrics, the replicated protocol with its real-data row, reports and the paper's ablations
(docs/evaluation.md)."""

from inrmotion.lazy import lazy_getattr  # stdlib only

_LAZY = {**{n: "inrmotion.evaluate.metrics" for n in ("accuracy", "confidence_interval", "diversity", "fid", "mms",
                                                        "multimodality")},
         "EvalConfig": "inrmotion.evaluate.protocol", "evaluate": "inrmotion.evaluate.protocol",
         **{n: "inrmotion.evaluate.recognizer" for n in ("Recognizer", "load_recognizer", "save_recognizer")}}


__getattr__ = lazy_getattr(__name__, _LAZY, globals())

__all__ = ["EvalConfig", "Recognizer", "accuracy", "confidence_interval", "diversity", "evaluate", "fid",
           "load_recognizer", "mms", "multimodality", "save_recognizer"]
