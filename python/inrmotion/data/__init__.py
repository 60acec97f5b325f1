"""The motion data layer: skeletons and batched FK, rotations (6D), the dataset container, and every dataset the
project reads — the embedded set (DeepMimic clips and real CMU performances, augmented), HumanAct12, folders of
BVH files — with retargeting onto the humanoid, the CMU vendoring tool, and BVH / glTF writers for one motion
(docs/dataset.md)."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import TYPE_CHECKING

from inrmotion.errors import UserError
from inrmotion.lazy import lazy_getattr  # stdlib only

if TYPE_CHECKING:  # the annotation only; the module loads lazily (_LAZY)
    from inrmotion.data.dataset import MotionDataset

_LAZY = {"MotionDataset": "inrmotion.data.dataset", "MotionSequence": "inrmotion.data.dataset",
         "Skeleton": "inrmotion.data.skeleton", "deepmimic_skeleton": "inrmotion.data.skeleton"}

DATASET_NAMES = ("deepmimic", "humanact12", "bvh")
_BUILT: dict = {}


def load_dataset(name: str = "deepmimic", path=None, seed: int = 0, options: dict | None = None) -> MotionDataset:
    """Load a dataset by name.

    ``deepmimic``: the embedded, augmented DeepMimic set built from the vendored clips (``path`` may point
    to another folder of clips in the same layout); deterministic for ``seed``.
    ``humanact12``: ACTOR's ``humanact12poses.pkl`` at ``path`` (required).
    ``bvh``: a folder ``path/<action>/*.bvh``; ``options``: data.bvh_dataset.BvhOptions fields (scale,
    retarget, window).
    """
    if options and name != "bvh":
        raise UserError(f"dataset '{name}': options {sorted(options)} apply to --dataset bvh only")
    if name == "deepmimic":
        from inrmotion.data.embedded import build_deepmimic_dataset

        # Memoised per process (the build is deterministic); callers get their own copy to modify.
        key = (int(seed), None if path is None else str(Path(path).resolve()))
        if key not in _BUILT:
            _BUILT[key] = build_deepmimic_dataset(seed=seed, clip_dir=path)
        return copy.deepcopy(_BUILT[key])
    if name == "humanact12":
        from inrmotion.data.humanact12 import load_humanact12

        if path is None:
            raise UserError("dataset 'humanact12': no --path given; point it at ACTOR's humanact12poses.pkl")
        return load_humanact12(path)
    if name == "bvh":
        from inrmotion.data.bvh_dataset import load_bvh_dataset

        if path is None:
            raise UserError("dataset 'bvh': no --path given; point it at a folder DIR/<action>/*.bvh")
        return load_bvh_dataset(path, options)
    raise UserError(f"dataset '{name}' is unknown; choose one of {', '.join(DATASET_NAMES)}")


__getattr__ = lazy_getattr(__name__, _LAZY, globals())

__all__ = ["MotionDataset", "MotionSequence", "Skeleton", "deepmimic_skeleton", "load_dataset", "DATASET_NAMES"]
