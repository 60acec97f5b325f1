"""Novelty: does the generator make new motions, or replay training sequences? (the data-copying test of
Meehan, Chaudhuri & Dasgupta, "A non-parametric test to detect data-copying in generative models", 2020).

Distance from a motion q (L frames) to a training sequence j of the same action: both root-relative (the root
position subtracted per frame), the smaller of
- the **window distance**: the minimum, over every window of L consecutive frames of j at its native frame
  rate (every prefix included), of the mean over frames and joints of the per-joint Euclidean distance (only
  for j of at least L frames) — so a copy of any part of a training motion scores 0;
- the **resampled distance**: j time-resampled to L frames (linear interpolation), the same mean — so a
  speed-warped copy of the whole of j scores near 0,
in metres (``motion_distance`` is the resampled one, ``window_distance`` the other).

- a row's nearest-neighbour (NN) distance: from each of its motions to the nearest training sequence of
  the same action;
- the reference: **leave-one-performance-out** — each real sequence's NN among the real sequences of its
  action from *other source clips* (a clip and all its augmentations are one performance; 84 % of plain
  leave-one-out neighbours were augmentations of the same clip, which measured the spacing of one
  performance's mirrored or speed-warped versions). An action with one performance has no reference:
  it **cannot be judged**, and says so instead of giving a number;
- ratio = median(row NN) / median(real leave-one-performance-out NN), overall (judgeable actions only) and per
  judgeable action; < 1 means closer to the training data than a new performance is (copying). Bar: ≥ 0.9
  overall, ≥ 0.8 per judgeable action;
- Meehan et al.'s statistic per action: the Mann–Whitney U z-score of the row's NN distances against the real
  leave-one-performance-out ones (``mwu_z``; z < −3: significantly closer than new performances, copying),
  and their weighted sum C_T over judgeable actions (weights: the action's share of training sequences);
- copied fraction: motions nearer to some training sequence j than j's own reconstruction error (the
  distance between j and its reconstruction from its code means): closer than the decoder can reproduce j;
- normalised ratio = (ratio − ratio_reconstructed) / (1 − ratio_reconstructed).
Calibration rows (copies by construction: prefixes of the training motions, training codes decoded at a
shorter length, replay of the training posteriors) must be flagged in every judgeable action
(``calibration_verdict``). Definitions: docs/evaluation.md, "Novelty".
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from inrmotion.evaluate import metrics as M
from inrmotion.evaluate.progress import resample

RATIO_BAR = 0.9
RATIO_BAR_PER_ACTION = 0.8
COPY_Z = -3.0  # Meehan et al.'s threshold on the Mann–Whitney z-score
# The calibration rows (protocol.py): copies by construction, each must be flagged in every judgeable action
PREFIX_FRACTIONS = (0.8, 0.6)
SHORTER_CODE_FRACTION = 0.8


def root_relative(joints: np.ndarray) -> np.ndarray:
    j = np.asarray(joints, np.float64)
    return j - j[:, :1]


def motion_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Mean per-joint-per-frame distance (m) of two root-relative motions; b is resampled to a's length."""
    a, b = root_relative(a), root_relative(b)
    return float(np.linalg.norm(a - resample(b, a.shape[0]), axis=-1).mean())


def window_distances(q: np.ndarray, train: np.ndarray) -> np.ndarray:
    """q [g, L, J, 3] root-relative queries, train [T, J, 3] root-relative (T ≥ L): per query the mean
    per-joint distance to the window of train that fits it best. [g]

    The best of the T − L + 1 windows is found by the squared distance, whose cross term is one matrix
    product (‖q − w‖² = ‖q‖² + ‖w‖² − 2 q·w); the mean per-joint distance is then taken at that window. For a
    copy both are 0 at the same window."""
    g, L = q.shape[0], q.shape[1]
    flat_q = q.reshape(g, -1).astype(np.float64)
    win = np.moveaxis(np.lib.stride_tricks.sliding_window_view(train, L, axis=0), -1, 1)  # [O, L, J, 3]
    flat_w = win.reshape(win.shape[0], -1).astype(np.float64)
    sq = (flat_q ** 2).sum(1)[:, None] + (flat_w ** 2).sum(1)[None] - 2.0 * flat_q @ flat_w.T  # [g, O]
    best = sq.argmin(axis=1)
    return np.linalg.norm(q - win[best], axis=-1).mean(axis=(1, 2))


def window_distance(a: np.ndarray, b: np.ndarray) -> float:
    """The window distance of one motion a to one training motion b (inf if b is shorter than a)."""
    a, b = root_relative(a), root_relative(b)
    return float(window_distances(a[None], b)[0]) if b.shape[0] >= a.shape[0] else float("inf")


def performance(source: str) -> str:
    """A sequence's source performance: its clip, without the augmentations ("clip | speed x1.2 | mirror")."""
    return source.split(" | ")[0]


class TrainingReference:
    """The training sequences (root-relative) per action, their performances, reconstruction errors and the
    real leave-one-performance-out NN distances: everything a row is compared with."""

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
        # Without sources every sequence is its own performance (leave-one-out)
        self.performances = (np.array([performance(s) for s in sources]) if sources is not None
                             else np.array([f"#{i}" for i in range(len(real_joints))]))
        self.performance_count = {int(a): len(set(self.performances[idx])) for a, idx in self.by_action.items()}
        if recon_joints is not None:
            self.recon_error = np.array([np.linalg.norm(root_relative(r) - x, axis=-1).mean()
                                         for r, x in zip(recon_joints, self.rel)])
        else:
            self.recon_error = None
        self.loo = self.nearest(real_joints, self.labels, exclude=np.arange(len(real_joints)))
        self.lopo = self.nearest(real_joints, self.labels, exclude_performance=self.performances)

    def judgeable(self, action: int) -> bool:
        """An action can be judged when it has at least two source performances."""
        return self.performance_count.get(int(action), 0) >= 2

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

    def nearest(self, joint_list: list[np.ndarray], labels, exclude: np.ndarray | None = None,
                exclude_performance: np.ndarray | None = None) -> dict:
        """Per motion: NN distance to the training sequences of its action (window or resampled, the
        smaller), the NN's index, and whether it is nearer to some training sequence j than j's
        reconstruction error (``copied``). ``exclude``: per motion a training index left out (leave-one-out);
        ``exclude_performance``: per motion a performance whose sequences are all left out."""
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
                for k, t in enumerate(train):
                    if self.rel[t].shape[0] >= L:
                        d[:, k] = np.minimum(d[:, k], window_distances(q, self.rel[t]))
                if exclude is not None:
                    d[np.asarray(exclude)[group][:, None] == train[None]] = np.inf
                if exclude_performance is not None:
                    d[np.asarray(exclude_performance)[group][:, None] == self.performances[train][None]] = np.inf
                best = d.argmin(axis=1)
                found = np.isfinite(d[np.arange(group.size), best])  # False: no other sequence to compare
                dist[group] = np.where(found, d[np.arange(group.size), best], np.nan)
                index[group] = np.where(found, train[best], -1)
                if self.recon_error is not None:
                    copied[group] = (d < self.recon_error[train][None]).any(axis=1)
        return {"distance": dist, "index": index, "copied": copied}


def mwu_z(row: np.ndarray, reference: np.ndarray) -> float | None:
    """Mann–Whitney U z-score of ``row`` against ``reference`` (normal approximation, no tie correction:
    distances are continuous); negative = the row's distances are smaller. None below 2 values a side."""
    from scipy.stats import mannwhitneyu

    row, reference = row[np.isfinite(row)], reference[np.isfinite(reference)]
    if row.size < 2 or reference.size < 2:
        return None
    u = float(mannwhitneyu(row, reference, alternative="two-sided", method="asymptotic").statistic)
    n1, n2 = row.size, reference.size
    return (u - n1 * n2 / 2) / float(np.sqrt(n1 * n2 * (n1 + n2 + 1) / 12))


def _ratio(d: np.ndarray, real: np.ndarray) -> float | None:
    """median(d) / median(real), NaNs (no other sequence to compare with) left out; None if undefined."""
    d, real = d[np.isfinite(d)], real[np.isfinite(real)]
    if d.size == 0 or real.size == 0 or np.median(real) <= 0:
        return None
    return float(np.median(d) / np.median(real))


def row_novelty(nn: dict, labels, ref: TrainingReference, action_names, floor_ratio: float | None = None) -> dict:
    """Scalars of one row (one replication) from ``TrainingReference.nearest``, against the real
    leave-one-performance-out reference; actions with one performance are left out of every number."""
    labels = np.asarray(labels)
    d, real = nn["distance"], ref.lopo["distance"]
    judged = np.array([ref.judgeable(a) for a in labels], dtype=bool)
    real_judged = np.array([ref.judgeable(a) for a in ref.labels], dtype=bool)
    ratio = _ratio(d[judged], real[real_judged])
    per_action, z = {}, {}
    for a in np.unique(labels):
        if not ref.judgeable(a):
            continue
        per_action[action_names[a]] = _ratio(d[labels == a], real[ref.labels == a])
        z[action_names[a]] = mwu_z(d[labels == a], real[ref.labels == a])
    per_action = {k: v for k, v in per_action.items() if v is not None}
    weights = {action_names[a]: float((ref.labels == a).mean()) for a in np.unique(labels)}
    known = {k: v for k, v in z.items() if v is not None}
    total = sum(weights[k] for k in known)
    finite = d[np.isfinite(d)]
    out = {"median_nn_m": float(np.median(finite)) if finite.size else None, "ratio": ratio,
           "min_ratio_per_action": min(per_action.values()) if per_action else None,
           "c_t": sum(weights[k] * v for k, v in known.items()) / total if known else None,
           "copied_fraction": float(nn["copied"].mean()) if ref.recon_error is not None else None,
           "normalised_ratio": None}
    if ratio is not None and floor_ratio is not None and floor_ratio < 1.0:
        out["normalised_ratio"] = (ratio - floor_ratio) / (1.0 - floor_ratio)
    return out, {**per_action, **{f"z:{k}": v for k, v in known.items()}}


def unjudgeable_actions(ref: TrainingReference, action_names) -> list[str]:
    """Actions with one source performance: no held-out performance to compare with."""
    return [action_names[a] for a in sorted(ref.by_action) if not ref.judgeable(a)]


def real_novelty(ref: TrainingReference, action_names) -> dict:
    """The reference row: ratio 1 by definition; how often a real sequence's nearest other sequence (plain
    leave-one-out) comes from the same source clip — why the reference leaves a whole performance out."""
    row, per_action = row_novelty(ref.lopo, ref.labels, ref, action_names)
    out = {k: {"mean": v, "ci95": 0.0} for k, v in row.items() if v is not None}
    clip = ref.performances
    same = [clip[i] == clip[j] for i, j in enumerate(ref.loo["index"]) if j >= 0]
    if ref.sources is not None and same:
        out["nn_same_clip_fraction"] = {"mean": float(np.mean(same)), "ci95": 0.0}
    return {"summary": out, "ratio_per_action": {k: {"mean": v, "ci95": 0.0} for k, v in per_action.items()
                                                 if not k.startswith("z:")},
            "unjudgeable": unjudgeable_actions(ref, action_names)}


def summarise_rows(rows: list[tuple[dict, dict]]) -> dict:
    """mean ± 1.96·std/√R of each scalar over replications; per-action ratios and z-scores likewise; the bar."""
    summary, per_action, z = {}, {}, {}
    for key in rows[0][0]:
        vals = [r[key] for r, _ in rows if r[key] is not None]
        if vals:
            mean, ci = M.confidence_interval(vals)
            summary[key] = {"mean": mean, "ci95": ci}
    for name in rows[0][1]:
        if not all(name in p for _, p in rows):
            continue
        mean, ci = M.confidence_interval([p[name] for _, p in rows])
        (z if name.startswith("z:") else per_action)[name.removeprefix("z:")] = {"mean": mean, "ci95": ci}
    below = sorted(n for n, v in per_action.items() if v["mean"] < RATIO_BAR_PER_ACTION)
    bar = {"ratio_ok": summary["ratio"]["mean"] >= RATIO_BAR if "ratio" in summary else None,
           "per_action_ok": not below,
           "actions_below": below, "ratio_bar": RATIO_BAR, "per_action_bar": RATIO_BAR_PER_ACTION}
    return {"summary": summary, "ratio_per_action": per_action, "mwu_z_per_action": z, "bar": bar}


def _flags(summary: dict) -> dict[str, bool]:
    per, z = summary["ratio_per_action"], summary.get("mwu_z_per_action", {})
    return {n: per[n]["mean"] < RATIO_BAR_PER_ACTION or (n in z and z[n]["mean"] < COPY_Z) for n in per}


def calibration_verdict(summary: dict) -> dict:
    """A row is flagged as copying in an action when, against the training motions or against their
    reconstructions (``summary["decoded"]``), its ratio is below the per-action bar or its z-score below
    COPY_Z. A calibration row (a copy by construction) must be flagged in every judgeable action."""
    flagged = _flags(summary)
    for n, f in _flags(summary.get("decoded") or {"ratio_per_action": {}}).items():
        flagged[n] = flagged.get(n, False) or f
    missed = sorted(n for n, f in flagged.items() if not f)
    return {"flagged_in": sorted(n for n, f in flagged.items() if f), "missed_in": missed, "holds": not missed}


class NoveltyJudge:
    """Both references a row is judged against: the training motions (data space: a copy of a training
    motion) and their reconstructions from the code means (decoder space: a training code decoded again,
    whose motion differs from the training motion by the decoder's reconstruction error — in walks and turns
    that error is as large as the spacing of different performances, so only this space can see it)."""

    def __init__(self, real_joints, labels, recon_joints, sources, action_names):
        self.names = list(action_names)
        self.data = TrainingReference(real_joints, labels, recon_joints, sources)
        self.decoded = TrainingReference(recon_joints, labels, None, sources) if recon_joints is not None else None

    def row(self, joints, labels, floor_ratio: float | None = None):
        data = row_novelty(self.data.nearest(joints, labels), labels, self.data, self.names, floor_ratio)
        if self.decoded is None:
            return data, None
        return data, row_novelty(self.decoded.nearest(joints, labels), labels, self.decoded, self.names)

    def summarise(self, rows) -> dict:
        """The data-space summary, its decoder-space twin under "decoded", the copy verdict, and the bar met
        only where both spaces meet it."""
        out = summarise_rows([d for d, _ in rows])
        if rows[0][1] is not None:
            out["decoded"] = dec = summarise_rows([e for _, e in rows])
            bar = out["bar"]
            bar["actions_below"] = sorted(set(bar["actions_below"]) | set(dec["bar"]["actions_below"]))
            bar["per_action_ok"] = not bar["actions_below"]
            if bar["ratio_ok"] is not None and dec["bar"]["ratio_ok"] is not None:
                bar["ratio_ok"] = bar["ratio_ok"] and dec["bar"]["ratio_ok"]
        out["verdict"] = calibration_verdict(out)
        return out

    def real(self) -> dict:
        out = real_novelty(self.data, self.names)
        if self.decoded is not None:
            out["decoded"] = real_novelty(self.decoded, self.names)
        return out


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
