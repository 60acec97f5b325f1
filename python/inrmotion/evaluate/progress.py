"""Completeness per length: does a motion of length L perform the whole action, or a truncated part of it?

The feature metrics judge one 60-frame window, so a 46-frame get-up that never gets up (the first half of a
long motion, decoded at t = 0…45) passes them. These measures look at the **whole** motion instead:

- ``root_height_change``: final minus initial root (joint 0) height, m (a get-up rises ~0.77 m);
- ``root_rotation_travelled``: the angle the root orientation turns, summed frame to frame, degrees
  (a backflip ~320°);
- ``heading_change``: net signed change of the root's heading about +Y (the twist of its rotation about the
  world up axis), wrapped to (−180, 180]; positive = counter-clockwise seen from above (+Z towards +X, a
  left turn for a character facing +Z);
- ``root_displacement``: horizontal (XZ) distance between the first and last root position, m.

Per action, the real lengths are split into buckets (``length_buckets``); in each action × bucket the
real median and interquartile range of every measure are compared with another row's median (generated
motions are sampled at the real sequences' lengths, so the buckets line up). A learned measure beside
them: FID between the row and the real motions of the bucket on recognizer features of the
**time-normalised** whole motion (each motion resampled to the recognizer's window length).
Definitions and thresholds: docs/evaluation.md, "Completeness per length".
"""

from __future__ import annotations

import numpy as np

from inrmotion.evaluate import metrics as M
from inrmotion.evaluate.recognizer import recognizer_window

MEASURES = ("root_height_change_m", "root_rotation_travelled_deg", "heading_change_deg", "root_displacement_m")
# |real median| below this (or below the real IQR) counts as "near zero": the measure then passes when the
# row's median lies inside the real IQR or within this absolute distance of the real median.
NEAR_ZERO_FLOOR = {"root_height_change_m": 0.05, "root_rotation_travelled_deg": 15.0,
                   "heading_change_deg": 15.0, "root_displacement_m": 0.10}
RELATIVE_TOLERANCE = 0.20  # otherwise: the row's median within 20 % of the real median
BUCKET_WIDTH = 0.15  # a bucket spans lengths [lo, lo·(1 + 0.15)] …
BUCKET_MIN_SEQUENCES = 3  # … widened until it holds at least 3 real sequences
SHORTEST_BUCKET_CHECKS = (("getup", "root_height_change_m"), ("backflip", "root_rotation_travelled_deg"))


# ---- per-motion measures ------------------------------------------------------------------------------

def wrap_degrees(x):
    """Wrap to (−180, 180]."""
    y = np.mod(np.asarray(x, np.float64) + 180.0, 360.0) - 180.0
    return np.where(y == -180.0, 180.0, y) if np.ndim(y) else (180.0 if y == -180.0 else float(y))


def root_height_change(joints: np.ndarray) -> float:
    j = np.asarray(joints, np.float64)
    return float(j[-1, 0, 1] - j[0, 0, 1])


def root_displacement(joints: np.ndarray) -> float:
    j = np.asarray(joints, np.float64)
    return float(np.linalg.norm(j[-1, 0, [0, 2]] - j[0, 0, [0, 2]]))


def rotation_steps(rotations: np.ndarray) -> np.ndarray:
    """[T − 1] angle(R_{t−1}ᵀ R_t) in degrees for rotations [T, 3, 3]."""
    R = np.asarray(rotations, np.float64)
    if R.shape[0] < 2:
        return np.zeros(0)
    rel = np.einsum("tji,tjk->tik", R[:-1], R[1:])  # R_{t-1}^T R_t
    cos = np.clip((np.trace(rel, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
    return np.degrees(np.arccos(cos))


def rotation_travelled(rotations: np.ndarray) -> float:
    """Σ_t angle(R_{t−1}ᵀ R_t) in degrees for rotations [T, 3, 3]."""
    steps = rotation_steps(rotations)
    return float(steps.sum()) if steps.size else 0.0


def largest_rotation_step(rotations: np.ndarray) -> float:
    """The largest one-frame rotation angle (degrees) of rotations [T, 3, 3]: a "pop" where the body flips
    between two frames (real root turns reach ~34° per frame on the embedded set)."""
    steps = rotation_steps(rotations)
    return float(steps.max()) if steps.size else 0.0


def heading(rotations: np.ndarray) -> np.ndarray:
    """Per frame the heading (degrees) of rotations [T, 3, 3]: the angle of their twist about world +Y
    (swing-twist decomposition), 0 for the identity. Pitch (a flip) and roll (a cartwheel) leave it alone."""
    R = np.asarray(rotations, np.float64)
    # The quaternion's w ≥ 0 and y components: 4w² = 1 + tr R, 4y² = 1 − R00 + R11 − R22, and
    # 4wy = R02 − R20 gives y's sign; the twist about Y is then 2·atan2(y, w) ∈ [−180°, 180°].
    w2 = 1.0 + np.trace(R, axis1=-2, axis2=-1)  # 4 w²
    y2 = 1.0 - R[..., 0, 0] + R[..., 1, 1] - R[..., 2, 2]  # 4 y²
    wy = R[..., 0, 2] - R[..., 2, 0]  # 4 w y
    w = np.sqrt(np.clip(w2, 0.0, None))
    y = np.sqrt(np.clip(y2, 0.0, None)) * np.where(wy < 0, -1.0, 1.0)
    return np.degrees(2.0 * np.arctan2(y, w))


def heading_change(rotations: np.ndarray) -> float:
    h = heading(rotations)
    return float(wrap_degrees(h[-1] - h[0]))


def motion_measures(joints: np.ndarray, root_rotation: np.ndarray | None) -> dict:
    out = {"root_height_change_m": root_height_change(joints), "root_displacement_m": root_displacement(joints),
           "root_rotation_travelled_deg": None, "heading_change_deg": None}
    if root_rotation is not None:
        out["root_rotation_travelled_deg"] = rotation_travelled(root_rotation)
        out["heading_change_deg"] = heading_change(root_rotation)
    return out


def set_measures(ms) -> dict[str, np.ndarray]:
    """Every measure for every motion of a MotionSet: name → [N] float64 (NaN where not available)."""
    rots = getattr(ms, "root_rotations", None) or [None] * len(ms.joints)
    rows = [motion_measures(j, r) for j, r in zip(ms.joints, rots)]
    return {m: np.array([np.nan if r[m] is None else r[m] for r in rows]) for m in MEASURES}


# ---- length buckets -----------------------------------------------------------------------------------

def length_buckets(lengths, width: float = BUCKET_WIDTH, min_count: int = BUCKET_MIN_SEQUENCES) -> list[tuple[int, int]]:
    """Closed length intervals [lo, hi] covering one action's real lengths, shortest first.

    Greedy from the shortest length: a bucket starts at the next uncovered length lo and spans the real
    lengths ≤ lo·(1 + width); while it holds fewer than ``min_count`` sequences it takes the next real
    length too. A last bucket left with fewer than ``min_count`` joins the one before. An action with fewer
    than 2·min_count sequences is one bucket.
    """
    L = np.sort(np.asarray(lengths, dtype=np.int64))
    if L.size == 0:
        return []
    if L.size < 2 * min_count:
        return [(int(L[0]), int(L[-1]))]
    buckets, i = [], 0
    while i < L.size:
        lo = L[i]
        j = int(np.searchsorted(L, lo * (1.0 + width), side="right"))  # first index past the width
        j = max(j, min(i + min_count, L.size))
        while j < L.size and L[j] == L[j - 1]:  # never split equal lengths
            j += 1
        buckets.append([int(lo), int(L[j - 1]), j - i])
        i = j
    if len(buckets) > 1 and buckets[-1][2] < min_count:
        last = buckets.pop()
        buckets[-1][1], buckets[-1][2] = last[1], buckets[-1][2] + last[2]
    return [(lo, hi) for lo, hi, _ in buckets]


def action_buckets(lengths, labels) -> dict[int, list[tuple[int, int]]]:
    lengths, labels = np.asarray(lengths), np.asarray(labels)
    return {int(a): length_buckets(lengths[labels == a]) for a in np.unique(labels)}


def bucket_index(lengths, labels, buckets: dict[int, list[tuple[int, int]]]) -> np.ndarray:
    """Per motion the index of its action's bucket holding its length (nearest bucket if outside all)."""
    out = np.empty(len(lengths), dtype=np.int64)
    for k, (L, a) in enumerate(zip(np.asarray(lengths), np.asarray(labels))):
        bs = buckets[int(a)]
        dist = [0 if lo <= L <= hi else min(abs(L - lo), abs(L - hi)) for lo, hi in bs]
        out[k] = int(np.argmin(dist))
    return out


# ---- statistics and verdicts --------------------------------------------------------------------------

def _circular_centre(deg: np.ndarray) -> float:
    r = np.radians(deg)
    return float(np.degrees(np.arctan2(np.sin(r).mean(), np.cos(r).mean())))


def recentre_heading(values: np.ndarray, centre: float) -> np.ndarray:
    """Headings expressed within ±180° of ``centre`` so that a cluster at ±180° does not split."""
    return centre + wrap_degrees(np.asarray(values, np.float64) - centre)


def measure_verdict(measure: str, real: np.ndarray, other: np.ndarray) -> dict:
    """Real median / IQR vs the other row's median, and whether it passes (docs/evaluation.md)."""
    real, other = np.asarray(real, np.float64), np.asarray(other, np.float64)
    real, other = real[np.isfinite(real)], other[np.isfinite(other)]
    if real.size == 0 or other.size == 0:
        return {"real_median": None, "real_q25": None, "real_q75": None, "median": None, "pass": None,
                "near_zero": None}
    if measure == "heading_change_deg":
        c = _circular_centre(real)
        real, other = recentre_heading(real, c), recentre_heading(other, c)
    q25, med, q75 = (float(v) for v in np.percentile(real, [25, 50, 75]))
    gmed = float(np.median(other))
    iqr = q75 - q25
    near_zero = abs(med) < max(iqr, NEAR_ZERO_FLOOR[measure])
    if near_zero:
        ok = (q25 <= gmed <= q75) or abs(gmed - med) <= NEAR_ZERO_FLOOR[measure]
    else:
        ok = abs(gmed - med) <= RELATIVE_TOLERANCE * abs(med)
    return {"real_median": med, "real_q25": q25, "real_q75": q75, "median": gmed, "pass": bool(ok),
            "near_zero": bool(near_zero)}


# ---- time-normalised recognizer features --------------------------------------------------------------

def resample(x: np.ndarray, frames: int) -> np.ndarray:
    """Linear interpolation over time (axis 0) to ``frames`` frames; first and last frames are kept."""
    x = np.asarray(x, np.float64)
    T = x.shape[0]
    if T == frames:
        return x.copy()
    s = np.linspace(0.0, T - 1.0, frames)
    i0 = np.clip(np.floor(s).astype(np.int64), 0, T - 1)
    i1 = np.minimum(i0 + 1, T - 1)
    w = (s - i0).reshape(-1, *([1] * (x.ndim - 1)))
    return (1.0 - w) * x[i0] + w * x[i1]


def normalised_windows(joint_list: list[np.ndarray], frames: int) -> np.ndarray:
    """Recognizer inputs of the whole motions, each resampled to ``frames`` frames."""
    return np.stack([recognizer_window(resample(j, frames), None, frames) for j in joint_list])


def whole_motion_features(recognizer, joint_list: list[np.ndarray]) -> np.ndarray:
    return recognizer.features(normalised_windows(joint_list, recognizer.num_frames))[0]


def bucket_fids(feats: np.ndarray, real_feats: np.ndarray, bidx: np.ndarray, labels: np.ndarray,
                real_bidx: np.ndarray, real_labels: np.ndarray) -> dict:
    """FID per (action, bucket) where both sides have ≥ 2 motions (else None), and pooled over all motions."""
    per = {}
    for a in np.unique(real_labels):
        for b in np.unique(real_bidx[real_labels == a]):
            m, rm = (labels == a) & (bidx == b), (real_labels == a) & (real_bidx == b)
            per[(int(a), int(b))] = M.fid(feats[m], real_feats[rm]) if m.sum() >= 2 and rm.sum() >= 2 else None
    return {"per_bucket": per, "pooled": M.fid(feats, real_feats)}


# ---- the report section -------------------------------------------------------------------------------

def completeness(real_measures: dict, row_measures: list[dict], labels, lengths, action_names,
                 fids: list[dict] | None = None) -> dict:
    """The completeness table of one row against the real data.

    ``row_measures``: per replication the row's measures (set_measures), index-aligned with the real
    sequences (motion i has sequence i's action and length); the row's medians pool all replications.
    ``fids``: per replication bucket_fids(...) (None: no learned measure).
    """
    labels, lengths = np.asarray(labels), np.asarray(lengths)
    buckets = action_buckets(lengths, labels)
    bidx = bucket_index(lengths, labels, buckets)
    R = len(row_measures)
    cells, passed, total = [], 0, 0
    for a in sorted(buckets):
        for b, (lo, hi) in enumerate(buckets[a]):
            m = (labels == a) & (bidx == b)
            cell = {"action": action_names[a], "bucket": b, "lengths": [lo, hi], "count": int(m.sum()),
                    "measures": {}}
            for name in MEASURES:
                other = np.concatenate([rm[name][m] for rm in row_measures])
                v = measure_verdict(name, real_measures[name][m], other)
                cell["measures"][name] = v
                if v["pass"] is not None:
                    total += 1
                    passed += int(v["pass"])
            if fids:
                vals = [f["per_bucket"][(a, b)] for f in fids if f["per_bucket"].get((a, b)) is not None]
                cell["fid"] = _mean_ci(vals)
            cells.append(cell)
    out = {"cells": cells, "cells_passing": passed, "cells_total": total,
           "fraction_passing": passed / total if total else None,
           "pass_fraction_per_measure": {}, "buckets": {action_names[a]: [list(x) for x in bs]
                                                        for a, bs in buckets.items()},
           "replications_pooled": R}
    for name in MEASURES:
        vs = [c["measures"][name]["pass"] for c in cells if c["measures"][name]["pass"] is not None]
        out["pass_fraction_per_measure"][name] = float(np.mean(vs)) if vs else None
    if fids:
        out["fid_pooled"] = _mean_ci([f["pooled"] for f in fids])
        per_rep = [np.mean([v for v in f["per_bucket"].values() if v is not None])
                   for f in fids if any(v is not None for v in f["per_bucket"].values())]
        out["fid_bucket_mean"] = _mean_ci(per_rep)
    out["shortest_bucket"] = {}
    for action, measure in SHORTEST_BUCKET_CHECKS:
        c = next((c for c in cells if c["action"] == action and c["bucket"] == 0), None)
        if c is not None:
            out["shortest_bucket"][action] = {"measure": measure, "lengths": c["lengths"], **c["measures"][measure]}
    return out


SPLITS = 20  # random halvings per cell for the split-half floor


def split_half_floor(real_measures: dict, labels, lengths, action_names, splits: int = SPLITS,
                     seed: int = 0) -> dict:
    """The noise floor of completeness: in each cell, half of the real sequences (drawn at random, ``splits``
    times) judged by measure_verdict against the other half, as a row is judged against all of them. A cell
    with 3–5 real sequences has a median too noisy for the rule to pass even real data reliably; the floor
    says how often real data passes each cell, so a row's fraction is read against it (cells with fewer than
    4 real sequences cannot be halved: None)."""
    labels, lengths = np.asarray(labels), np.asarray(lengths)
    buckets = action_buckets(lengths, labels)
    bidx = bucket_index(lengths, labels, buckets)
    rng = np.random.default_rng(seed)
    cells, rates = [], []
    for a in sorted(buckets):
        for b, (lo, hi) in enumerate(buckets[a]):
            idx = np.flatnonzero((labels == a) & (bidx == b))
            cell = {"action": action_names[a], "bucket": b, "lengths": [lo, hi], "count": int(idx.size),
                    "pass_rate": {}}
            for name in MEASURES:
                rate = None
                if idx.size >= 4:
                    votes = []
                    for _ in range(splits):
                        perm = rng.permutation(idx)
                        half = idx.size // 2
                        v = measure_verdict(name, real_measures[name][perm[:half]], real_measures[name][perm[half:]])
                        if v["pass"] is not None:
                            votes.append(v["pass"])
                    rate = float(np.mean(votes)) if votes else None
                cell["pass_rate"][name] = rate
                if rate is not None:
                    rates.append(rate)
            cells.append(cell)
    return {"cells": cells, "splits": splits, "fraction_passing": float(np.mean(rates)) if rates else None,
            "pass_fraction_per_measure": {
                n: (float(np.mean(v)) if (v := [c["pass_rate"][n] for c in cells if c["pass_rate"][n] is not None])
                    else None) for n in MEASURES}}


def _mean_ci(vals) -> dict | None:
    vals = [float(v) for v in vals if v is not None]
    if not vals:
        return None
    mean, ci = M.confidence_interval(vals)
    return {"mean": mean, "ci95": ci}
