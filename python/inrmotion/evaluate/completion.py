"""Completion from a clip, measured on held-out real sequences (docs/evaluation.md, "Completion from a clip").

Held-out sequences: the run's dataset rebuilt with another dataset seed gives other windows, speeds, mirrorings
and style noise of the same performances; those whose source (clip + every augmentation) is not a training
sequence's were never seen in training. For each, the first ``observed`` frames are given, `inrmotion complete`'s
fit runs, and the decoded motion is compared with the real sequence (MPJPE, global joints, metres):
- observed: frames [0, observed) — how well the fitted code explains what it saw;
- remainder: frames [observed, L) — the completion against what really happened next.
Baseline: the nearest training sequence by the observed frames (MPJPE over [0, observed), among training
sequences at least L frames long), whose own later frames are its completion.

    python -m inrmotion.evaluate.completion --run reports/shipped-runs/default-mlp --count 12 \
        --out reports/completion/default-mlp.json
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from inrmotion.errors import UserError


def held_out_sequences(run, seed: int, min_length: int) -> tuple[object, list[int]]:
    """(dataset built with ``seed``, indices of its sequences absent from the run's training set and at least
    ``min_length`` frames long), in dataset order."""
    from inrmotion.data import load_dataset

    cfg = run.config
    if seed == cfg.dataset_seed:
        raise UserError(f"--dataset-seed {seed}: is the run's own dataset seed; its sequences are the training set")
    ds = load_dataset(cfg.dataset, cfg.dataset_path, seed, options=cfg.dataset_options)
    seen = {s.source for s in run.dataset.sequences}
    return ds, [i for i, s in enumerate(ds.sequences) if s.source not in seen and s.length >= min_length]


def spread(ds, indices: list[int], count: int) -> list[int]:
    """``count`` of ``indices`` taking the actions in turn (a few of every action before many of one)."""
    by_action: dict[int, list[int]] = {}
    for i in indices:
        by_action.setdefault(ds.sequences[i].action, []).append(i)
    picked, depth = [], 0
    while len(picked) < count and any(depth < len(v) for v in by_action.values()):
        for a in sorted(by_action):
            if depth < len(by_action[a]) and len(picked) < count:
                picked.append(by_action[a][depth])
        depth += 1
    return picked


def mpjpe(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b, axis=-1).mean())


def errors(pred: np.ndarray, real: np.ndarray, observed: int) -> dict:
    """MPJPE of joints [T, J, 3] over the observed frames and the remainder: global, and root-relative (the pose
    alone: both root joints moved onto each other frame by frame)."""
    rel = lambda x: x - x[:, :1]  # noqa: E731
    return {"observed_m": mpjpe(pred[:observed], real[:observed]), "remainder_m": mpjpe(pred[observed:], real[observed:]),
            "observed_pose_m": mpjpe(rel(pred[:observed]), rel(real[:observed])),
            "remainder_pose_m": mpjpe(rel(pred[observed:]), rel(real[observed:]))}


def nearest_training_sequence(run, real: np.ndarray, observed: int) -> tuple[int, float]:
    """The training sequence (>= len(real) frames) whose first ``observed`` frames are nearest to ``real``'s."""
    best, best_err = -1, np.inf
    for i, s in enumerate(run.dataset.sequences):
        if s.length < len(real):
            continue
        err = mpjpe(run.dataset.joints(i)[:observed], real[:observed])
        if err < best_err:
            best, best_err = i, err
    if best < 0:
        raise UserError(f"no training sequence is {len(real)} frames long or longer; evaluate shorter sequences")
    return best, best_err


def evaluate_completion(run, ds, indices: list[int], observed: int, steps: int, seed: int = 0,
                        choose_action: bool = False) -> list[dict]:
    """One record per held-out sequence: the fit's and the baseline's observed and remainder MPJPE."""
    from inrmotion.generative.complete import complete, observed_from_dataset

    names = list(run.dataset.action_names)
    rows = []
    for i in indices:
        s = ds.sequences[i]
        real = ds.joints(i)
        start = time.perf_counter()
        result = complete(run, observed_from_dataset(ds, i, f"0:{observed}"), s.length,
                          action=None if choose_action else names[s.action], steps=steps, seed=seed)
        seconds = time.perf_counter() - start
        nearest, _ = nearest_training_sequence(run, real, observed)
        base = run.dataset.joints(nearest)[: s.length]
        rows.append({
            "index": i, "action": names[s.action], "length": s.length, "source": s.source,
            "fitted_action": result["metadata"]["action"], "seconds": round(seconds, 2),
            "inr": errors(result["joints"], real, observed),
            "nearest": {"sequence": nearest, "action": names[run.dataset.sequences[nearest].action],
                        **errors(base, real, observed)},
        })
    return rows


def summarise(rows: list[dict]) -> dict:
    def med(key, part):
        return float(np.median([r[key][part] for r in rows]))

    parts = ("observed_m", "remainder_m", "observed_pose_m", "remainder_pose_m")
    out = {m: {p: med(m, p) for p in parts} for m in ("inr", "nearest")}
    out["sequences"] = len(rows)
    out["inr_better_remainder"] = int(sum(r["inr"]["remainder_m"] < r["nearest"]["remainder_m"] for r in rows))
    out["inr_better_remainder_pose"] = int(sum(r["inr"]["remainder_pose_m"] < r["nearest"]["remainder_pose_m"]
                                               for r in rows))
    out["fitted_action_correct"] = int(sum(r["fitted_action"] == r["action"] for r in rows))
    return out


def main(argv=None) -> int:
    from inrmotion.outputs import check_file_out
    from inrmotion.atomic import atomic_write_json
    from inrmotion.train.run import load_run

    p = argparse.ArgumentParser(prog="python -m inrmotion.evaluate.completion", description=__doc__.split("\n")[0])
    p.add_argument("--run", required=True)
    p.add_argument("--count", type=int, default=12, help="held-out sequences (the actions in turn)")
    p.add_argument("--observed", type=int, default=30, help="observed frames [0, N)")
    p.add_argument("--min-length", type=int, default=90, help="held-out sequences at least this long")
    p.add_argument("--steps", type=int, default=300)
    p.add_argument("--dataset-seed", type=int, default=1)
    p.add_argument("--out", required=True)
    p.add_argument("--force", action="store_true")
    args = p.parse_args(argv)
    check_file_out(Path(args.out), force=args.force)
    import torch

    torch.set_num_threads(1)
    torch.set_flush_denormal(True)
    run = load_run(Path(args.run))
    ds, pool = held_out_sequences(run, args.dataset_seed, args.min_length)
    indices = spread(ds, pool, args.count)
    report = {"command": "python -m inrmotion.evaluate.completion " + " ".join(argv or __import__("sys").argv[1:]),
              "observed": args.observed, "steps": args.steps, "dataset_seed": args.dataset_seed}
    for mode, choose in (("action_given", False), ("action_fitted", True)):
        rows = evaluate_completion(run, ds, indices, args.observed, args.steps, choose_action=choose)
        report[mode] = {"summary": summarise(rows), "sequences": rows}
        print(mode, json.dumps(report[mode]["summary"]))
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    atomic_write_json(Path(args.out), report)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
