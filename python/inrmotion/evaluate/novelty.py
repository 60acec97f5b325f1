"""Novelty: does the generator make new motions, or replay training sequences? (the data-copying test of
Meehan, Chaudhuri & Dasgupta, "A non-parametric test to detect data-copying in generative models", 2020).

Distance between two motions of the same action: both root-relative (the root position subtracted per
frame), the training sequence time-resampled to the other motion's length L with linear interpolation,
then the mean over frames and joints of the per-joint Euclidean distance, in metres (``motion_distance``).

- a row's nearest-neighbour (NN) distance: from each of its motions to the nearest training sequence of
  the same action;
- the reference: the leave-one-out NN distance of the real sequences (each to its nearest *other* real
  sequence of its action);
- ratio = median(row NN) / median(real LOO NN), overall and per action; < 1 means the row sits closer to
  the training data than the training data sits to itself (copying). Bar: ≥ 0.9 overall, ≥ 0.8 per action;
- copied fraction: motions nearer to some training sequence j than j's own reconstruction error (the
  distance between j and its reconstruction from its code means): closer than the decoder can reproduce j;
- normalised ratio = (ratio − ratio_reconstructed) / (1 − ratio_reconstructed): a worse decoder looks more
  "novel", so the reconstructed row (pure replay through this decoder) is the floor: 0 = as close to the
  training data as the reconstructions, 1 = as far as real sequences are from each other.
Definitions: docs/evaluation.md, "Novelty".
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from inrmotion.evaluate import metrics as M
from inrmotion.evaluate.progress import resample

RATIO_BAR = 0.9
RATIO_BAR_PER_ACTION = 0.8


def root_relative(joints: np.ndarray) -> np.ndarray:
    j = np.asarray(joints, np.float64)
    return j - j[:, :1]


def motion_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Mean per-joint-per-frame distance (m) of two root-relative motions; b is resampled to a's length."""
    a, b = root_relative(a), root_relative(b)
    return float(np.linalg.norm(a - resample(b, a.shape[0]), axis=-1).mean())


class TrainingReference:
    """The training sequences (root-relative) per action, their reconstruction errors and the real
    leave-one-out NN distances: everything a row is compared with."""

    def __init__(self, real_joints: list[np.ndarray], labels, recon_joints: list[np.ndarray] | None = None,
                 sources: list[str] | None = None):
        self.labels = np.asarray(labels)
        self.rel = [root_relative(j).astype(np.float32) for j in real_joints]
        self.by_action = {int(a): np.flatnonzero(self.labels == a) for a in np.unique(self.labels)}
        # per action the sequences zero-padded to a common length, for one-gather resampling
        self._padded = {}
        for a, idx in self.by_action.items():
            T = np.array([self.rel[t].shape[0] for t in idx])
            pad = np.zeros((idx.size, T.max(), *self.rel[idx[0]].shape[1:]), np.float32)
            for k, t in enumerate(idx):
                pad[k, :T[k]] = self.rel[t]
            self._padded[a] = (pad, T)
        self.sources = sources
        if recon_joints is not None:
            self.recon_error = np.array([np.linalg.norm(root_relative(r) - x, axis=-1).mean()
                                         for r, x in zip(recon_joints, self.rel)])
        else:
            self.recon_error = None
        loo = self.nearest(real_joints, self.labels, exclude=np.arange(len(real_joints)))
        self.loo = loo

    def resampled(self, action: int, frames: int) -> np.ndarray:
        """The action's training sequences resampled to ``frames`` frames (progress.resample, batched):
        [Na, frames, J, 3] float32."""
        pad, T = self._padded[action]
        if frames == 1:
            return pad[:, :1].copy()
        s = np.linspace(0.0, 1.0, frames)[None] * (T[:, None] - 1.0)  # [Na, frames]
        i0 = np.clip(np.floor(s).astype(np.int64), 0, (T - 1)[:, None])
        i1 = np.minimum(i0 + 1, (T - 1)[:, None])
        w = (s - i0)[..., None, None].astype(np.float32)
        rows = np.arange(T.size)[:, None]
        return (1.0 - w) * pad[rows, i0] + w * pad[rows, i1]

    def nearest(self, joint_list: list[np.ndarray], labels, exclude: np.ndarray | None = None) -> dict:
        """Per motion: NN distance to the training sequences of its action, the NN's index, and whether
        it is nearer to some training sequence j than j's reconstruction error (``copied``)."""
        labels = np.asarray(labels)
        n = len(joint_list)
        dist, index, copied = np.full(n, np.nan), np.full(n, -1, dtype=np.int64), np.zeros(n, dtype=bool)
        lengths = np.array([j.shape[0] for j in joint_list])
        for a in np.unique(labels):
            train = self.by_action[int(a)]
            for L in np.unique(lengths[labels == a]):
                group = np.flatnonzero((labels == a) & (lengths == L))
                stack = self.resampled(int(a), int(L))  # [Na, L, J, 3]
                q = np.stack([root_relative(joint_list[k]) for k in group]).astype(np.float32)  # [g, L, J, 3]
                d = np.linalg.norm(q[:, None] - stack[None], axis=-1).mean(axis=(2, 3))  # [g, Na]
                if exclude is not None:
                    d[np.asarray(exclude)[group][:, None] == train[None]] = np.inf
                best = d.argmin(axis=1)
                found = np.isfinite(d[np.arange(group.size), best])  # False: no other sequence to compare
                dist[group] = np.where(found, d[np.arange(group.size), best], np.nan)
                index[group] = np.where(found, train[best], -1)
                if self.recon_error is not None:
                    copied[group] = (d < self.recon_error[train][None]).any(axis=1)
        return {"distance": dist, "index": index, "copied": copied}


def _ratio(d: np.ndarray, real: np.ndarray) -> float | None:
    """median(d) / median(real), NaNs (no other sequence to compare with) left out; None if undefined."""
    d, real = d[np.isfinite(d)], real[np.isfinite(real)]
    if d.size == 0 or real.size == 0 or np.median(real) <= 0:
        return None
    return float(np.median(d) / np.median(real))


def row_novelty(nn: dict, labels, ref: TrainingReference, action_names, floor_ratio: float | None = None) -> dict:
    """Scalars of one row (one replication) from ``TrainingReference.nearest``."""
    labels = np.asarray(labels)
    d, real = nn["distance"], ref.loo["distance"]
    ratio = _ratio(d, real)
    per_action = {action_names[a]: _ratio(d[labels == a], real[ref.labels == a]) for a in np.unique(labels)}
    per_action = {k: v for k, v in per_action.items() if v is not None}
    finite = d[np.isfinite(d)]
    out = {"median_nn_m": float(np.median(finite)) if finite.size else None, "ratio": ratio,
           "min_ratio_per_action": min(per_action.values()) if per_action else None,
           "copied_fraction": float(nn["copied"].mean()) if ref.recon_error is not None else None,
           "normalised_ratio": None}
    if ratio is not None and floor_ratio is not None and floor_ratio < 1.0:
        out["normalised_ratio"] = (ratio - floor_ratio) / (1.0 - floor_ratio)
    return out, per_action


def real_novelty(ref: TrainingReference, action_names) -> dict:
    """The reference row: ratio 1 by definition; how often a real sequence's nearest other sequence comes
    from the same source clip (augmented copies of one clip are near each other, and that is expected)."""
    row, per_action = row_novelty(ref.loo, ref.labels, ref, action_names)
    out = {k: {"mean": v, "ci95": 0.0} for k, v in row.items() if v is not None}
    if ref.sources is not None:
        clip = [s.split(" | ")[0] for s in ref.sources]
        same = [clip[i] == clip[j] for i, j in enumerate(ref.loo["index"]) if j >= 0]
        out["nn_same_clip_fraction"] = {"mean": float(np.mean(same)), "ci95": 0.0}
    return {"summary": out, "ratio_per_action": {k: {"mean": v, "ci95": 0.0} for k, v in per_action.items()}}


def summarise_rows(rows: list[tuple[dict, dict]]) -> dict:
    """mean ± 1.96·std/√R of each scalar over replications; per-action ratios likewise; the bar."""
    summary, per_action = {}, {}
    for key in rows[0][0]:
        vals = [r[key] for r, _ in rows if r[key] is not None]
        if vals:
            mean, ci = M.confidence_interval(vals)
            summary[key] = {"mean": mean, "ci95": ci}
    for name in rows[0][1]:
        if not all(name in p for _, p in rows):
            continue
        mean, ci = M.confidence_interval([p[name] for _, p in rows])
        per_action[name] = {"mean": mean, "ci95": ci}
    below = sorted(n for n, v in per_action.items() if v["mean"] < RATIO_BAR_PER_ACTION)
    bar = {"ratio_ok": summary["ratio"]["mean"] >= RATIO_BAR if "ratio" in summary else None,
           "per_action_ok": not below,
           "actions_below": below, "ratio_bar": RATIO_BAR, "per_action_bar": RATIO_BAR_PER_ACTION}
    return {"summary": summary, "ratio_per_action": per_action, "bar": bar}


# ---- GMM components dominated by one training sequence (read from `inrmotion fit`'s log) ---------------

def gmm_domination(fit_log: dict | None) -> dict | None:
    """Per action: components, and how many are dominated by one training sequence (the interval info's
    ``dominated_components``; None where the log does not carry it). None without a fit log."""
    if not fit_log or not isinstance(fit_log.get("actions"), dict):
        return None
    actions, total_c, total_d, all_known = {}, 0, 0, True
    for name, entry in fit_log["actions"].items():
        ivs = entry.get("intervals") or []
        comps = sum(int(iv.get("components", 0)) for iv in ivs)
        dom = [iv.get("dominated_components") for iv in ivs]
        known = bool(ivs) and all(isinstance(d, (int, float)) for d in dom)
        actions[name] = {"intervals": len(ivs), "components": comps,
                         "dominated_components": int(sum(dom)) if known else None,
                         "collapse_test": [iv.get("collapse_test") for iv in ivs if "collapse_test" in iv] or None}
        total_c += comps
        total_d += int(sum(dom)) if known else 0
        all_known &= known
    return {"actions": actions, "components": total_c, "dominated_components": total_d if all_known else None}


def read_fit_log(run_path) -> dict | None:
    if run_path is None:
        return None
    path = Path(run_path) / "gmm" / "fit_log.json"
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None
