"""Physical plausibility metrics on joint positions (metres, Y up, ground y = 0), beside the feature metrics.

Sequences have different lengths, so every function takes a list of arrays and pools frames over all
sequences (each frame counts once, whatever sequence it belongs to).
"""

from __future__ import annotations

import numpy as np

from inrmotion.data.skeleton import CONTACT_HEIGHT_M
from inrmotion.errors import UserError

PENETRATION_TOLERANCE_M = 0.01
BUCKETS = ("short", "medium", "long")


def mean_jerk(joint_list: list[np.ndarray], fps: float) -> float:
    """Mean magnitude of the third time derivative of joint positions, m/s³ (finite differences)."""
    total, count = 0.0, 0
    for j in joint_list:
        if j.shape[0] < 4:
            continue
        jerk = np.linalg.norm(np.diff(np.asarray(j, np.float64), n=3, axis=0), axis=-1) * fps ** 3
        total += float(jerk.sum())
        count += jerk.size
    if count == 0:
        raise UserError("mean jerk needs sequences of at least 4 frames")
    return total / count


def foot_skating(foot_list: list[np.ndarray], fps: float,
                 contact_height: float = CONTACT_HEIGHT_M) -> dict:
    """Horizontal (XZ) foot-point speed while in ground contact.

    ``foot_list``: per sequence [T, F, 3] foot points. A step t−1→t is in contact when the point's height
    is ≤ ``contact_height`` at both frames. Returns the mean speed over contact steps (m/s) and the
    fraction of steps in contact.
    """
    speed_sum, contact, steps = 0.0, 0, 0
    for f in foot_list:
        f = np.asarray(f, np.float64)
        if f.shape[0] < 2:
            continue
        low = f[..., 1] <= contact_height
        in_contact = low[1:] & low[:-1]
        speed = np.linalg.norm(np.diff(f[..., [0, 2]], axis=0), axis=-1) * fps
        speed_sum += float(speed[in_contact].sum())
        contact += int(in_contact.sum())
        steps += in_contact.size
    if steps == 0:
        raise UserError("foot skating needs sequences of at least 2 frames")
    return {"foot_skating_m_s": speed_sum / contact if contact else 0.0,
            "contact_fraction": contact / steps}


def ground_penetration(point_list: list[np.ndarray], tolerance: float = PENETRATION_TOLERANCE_M) -> dict:
    """Per frame the depth of the lowest point below y = 0 (0 if above). Mean depth (m) and the fraction
    of frames deeper than ``tolerance``."""
    depths = [np.clip(-np.asarray(p, np.float64)[..., 1].min(axis=-1), 0.0, None) for p in point_list]
    d = np.concatenate(depths)
    if d.size == 0:
        raise UserError("ground penetration: no frames")
    return {"penetration_m": float(d.mean()), "penetrating_frames": float((d > tolerance).mean())}


def bone_length_error(joint_list: list[np.ndarray], parents: list[int], offsets: np.ndarray) -> dict:
    """| ‖P_j − P_parent‖ − ‖offset_j‖ | over non-root joints and frames: mean and max, metres.

    Motions made by forward kinematics keep bone lengths by construction, so this should be ~1e-7
    (float32 round-off); anything larger means the joints did not come from FK of the skeleton.
    """
    parents = np.asarray(parents)
    child = np.flatnonzero(parents >= 0)
    rest = np.linalg.norm(np.asarray(offsets, np.float64)[child], axis=-1)
    errs = [np.abs(np.linalg.norm(np.asarray(j, np.float64)[:, child] - np.asarray(j, np.float64)[:, parents[child]],
                                  axis=-1) - rest) for j in joint_list]
    e = np.concatenate([x.ravel() for x in errs])
    return {"bone_length_error_mean_m": float(e.mean()), "bone_length_error_max_m": float(e.max())}


def action_length_ranges(lengths, labels) -> dict[int, tuple[int, int]]:
    """Per action the (shortest, longest) real length, the range the length buckets split into thirds."""
    lengths, labels = np.asarray(lengths), np.asarray(labels)
    return {int(a): (int(lengths[labels == a].min()), int(lengths[labels == a].max())) for a in np.unique(labels)}


def length_bucket(length: int, lo: int, hi: int) -> int:
    """0 short / 1 medium / 2 long: which third of [lo, hi] the length falls in (a one-length range → medium)."""
    if hi <= lo:
        return 1
    x = (length - lo) / (hi - lo)
    return 0 if x < 1 / 3 else (1 if x < 2 / 3 else 2)


def bucket_accuracy(correct, lengths, labels, ranges: dict[int, tuple[int, int]]) -> dict:
    """Accuracy per length bucket, pooled over actions; each bucket is reported with its sample count."""
    correct, lengths, labels = np.asarray(correct, bool), np.asarray(lengths), np.asarray(labels)
    buckets = np.array([length_bucket(int(L), *ranges[int(a)]) for L, a in zip(lengths, labels)])
    out = {}
    for b, name in enumerate(BUCKETS):
        m = buckets == b
        out[name] = {"accuracy": float(correct[m].mean()) if m.any() else None, "count": int(m.sum())}
    return out
