"""Per-sample completion verdicts: does *this* motion do its action, not does the median of a cell.

An action with a whole-motion criterion is judged by one progress measure (evaluate/progress.py):

| action | measure | the motion completes when |
|---|---|---|
| getup | root height change | it rises |
| backflip, cartwheel, roll, spin, spinkick | pelvis rotation travelled | it turns over / round |
| turn_left, turn_right | heading turned (Σ of frame-to-frame heading changes, so a turn past 180° stays one) | it turns, the real turns' way |
| walk, run, crawl | root displacement | it travels |

The bar comes from the real data at the motion's length: the real sequences of the action within ±15 % of
the length (``NEAR_LENGTH``), oriented by the sign of their median; a sample completes when its oriented
measure reaches ``FRACTION`` of the smallest of theirs. So every real sequence that sets a bar passes it, and
lengths no real sequence is near are "cannot be judged" (None), never a number. Jumps are judged by flight
(evaluate/detail.py). Other actions (kick, punch, dance) have no whole-motion criterion here.
"""

from __future__ import annotations

import numpy as np

from inrmotion.evaluate.progress import heading, motion_measures, wrap_degrees

CRITERIA = {"getup": "root_height_change_m", "backflip": "root_rotation_travelled_deg",
            "cartwheel": "root_rotation_travelled_deg", "roll": "root_rotation_travelled_deg",
            "spin": "root_rotation_travelled_deg", "spinkick": "root_rotation_travelled_deg",
            "turn_left": "heading_turned_deg", "turn_right": "heading_turned_deg",
            "walk": "root_displacement_m", "run": "root_displacement_m", "crawl": "root_displacement_m"}
FRACTION = 0.75
NEAR_LENGTH = 0.15
BAR = 0.9  # samples complete in ≥ 90 % of draws wherever the real sequences of that length complete


def measure_of(measure: str, joints: np.ndarray, root_rotation: np.ndarray) -> float:
    if measure == "heading_turned_deg":
        return float(wrap_degrees(np.diff(heading(root_rotation))).sum())
    return motion_measures(joints, root_rotation)[measure]


class CompletionJudge:
    """One action's criterion, with its real sequences' measures and lengths."""

    def __init__(self, measure: str, real_values: np.ndarray, real_lengths: np.ndarray):
        self.measure = measure
        self.values, self.lengths = np.asarray(real_values, np.float64), np.asarray(real_lengths)
        self.sign = 1.0 if np.median(self.values) >= 0 else -1.0

    def threshold(self, length: int) -> float | None:
        near = np.abs(self.lengths - length) <= NEAR_LENGTH * length
        return float(FRACTION * (self.sign * self.values[near]).min()) if near.any() else None

    def share(self, length: int, joints: list[np.ndarray], root_rotations: list[np.ndarray]) -> float | None:
        """The share of motions (all of ``length`` frames) that complete; None where it cannot be judged."""
        bar = self.threshold(length)
        if bar is None:
            return None
        vals = [measure_of(self.measure, j, r) for j, r in zip(joints, root_rotations)]
        return float(np.mean([self.sign * v >= bar for v in vals]))


def judge_for(dataset, action: int) -> CompletionJudge | None:
    measure = CRITERIA.get(dataset.action_names[action])
    if measure is None:
        return None
    seqs = [s for s in dataset.sequences if int(s.action) == action]
    values = [measure_of(measure, dataset.skeleton.fk(s.rotations.astype(np.float64), s.root.astype(np.float64)),
                         s.rotations[:, 0]) for s in seqs]
    return CompletionJudge(measure, np.array(values), np.array([s.root.shape[0] for s in seqs]))


def summarise(rows: list[dict]) -> dict | None:
    """From the sweep's rows (``completes`` per length, None where it cannot be judged)."""
    judged = [r for r in rows if r.get("completes") is not None]
    if not judged:
        return None
    below = [r["length"] for r in judged if r["completes"] < BAR]
    return {"judged_lengths": len(judged), "mean": float(np.mean([r["completes"] for r in judged])),
            "worst": sorted(([r["length"], round(r["completes"], 3)] for r in judged), key=lambda x: x[1])[:3],
            "lengths_below_bar": below}
