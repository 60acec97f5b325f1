"""The real data's extremes the sequence stitching is measured against (docs/sampling.md §9): over every training
sequence of a dataset, the largest root step from one frame to the next and the largest frame-to-frame change of
any joint's velocity, ‖x(t+1) − 2x(t) + x(t−1)‖ (metres per frame).

Usage: python/.venv/bin/python scripts/real_motion_extremes.py [deepmimic]
"""

from __future__ import annotations

import sys

import numpy as np
import torch

from inrmotion.data import load_dataset


def main(name: str = "deepmimic") -> None:
    ds = load_dataset(name)
    steps, changes = [], []
    for s in ds.sequences:
        joints = ds.skeleton.fk(torch.as_tensor(s.rotations), torch.as_tensor(s.root)).numpy()
        steps.append(np.linalg.norm(np.diff(joints[:, 0], axis=0), axis=1).max())
        changes.append(np.linalg.norm(joints[2:] - 2 * joints[1:-1] + joints[:-2], axis=2).max())
    print(f"{name}: {len(ds.sequences)} sequences; largest root step {max(steps):.4f} m; largest frame-to-frame "
          f"velocity change {max(changes):.4f} m/frame (median of the per-sequence maxima {np.median(changes):.4f})")


if __name__ == "__main__":
    main(*sys.argv[1:])
