"""The evaluation protocol: Action2Motion-style recognizer, FID / accuracy / diversity / multimodality / MMS,
motion metrics, the replicated protocol with its real-data row, reports and the paper's ablations
(docs/evaluation.md)."""

_LAZY = {**{n: "inrmotion.evaluate.metrics" for n in ("accuracy", "confidence_interval", "diversity", "fid", "mms",
                                                        "multimodality")},
         "EvalConfig": "inrmotion.evaluate.protocol", "evaluate": "inrmotion.evaluate.protocol",
         **{n: "inrmotion.evaluate.recognizer" for n in ("Recognizer", "load_recognizer", "save_recognizer")}}


def __getattr__(name: str):
    """Lazy re-exports (PEP 562): `import inrmotion.evaluate.cli` must not import torch (a fast `inrmotion --help`)."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from importlib import import_module

    value = getattr(import_module(module), name)
    globals()[name] = value
    return value


__all__ = ["EvalConfig", "Recognizer", "accuracy", "confidence_interval", "diversity", "evaluate", "fid",
           "load_recognizer", "mms", "multimodality", "save_recognizer"]
