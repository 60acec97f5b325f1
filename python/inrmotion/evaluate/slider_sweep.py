"""The slider sweep: every integer length the app's slider offers, not only the lengths the data has.

The protocol's rows sample one motion per real sequence, at that sequence's length, so they never visit a
length no training sequence has — where the app's users go as often as anywhere. For every action and every
integer length of its trained range, ``seeds`` draws (seeds 0..S−1, the app's "New sample" sequence) are
scored three ways:

- **code plausibility** (evaluate/plausibility.py): median distance of the drawn β to the nearest training
  code of the action, over its median at trained lengths; bar ≤ 1.5;
- **whole-motion accuracy**: the share of the draws the recognizer assigns to the action (whole motion,
  time-normalised as in completeness; docs/evaluation.md);
- **near-identical seed pairs**: the share of seed pairs whose motions differ by less than
  ``NEAR_IDENTICAL_M`` (root-relative, mean over frames and joints) — "New sample" that gives the same motion.
- **pops**: the share of draws whose root turns more in one frame than ``POP_FACTOR`` × the fastest one-frame
  root turn of the action's real sequences — a body that flips between two frames.

Each action's worst lengths are listed, so a failure at one slider position cannot hide in a median.
"""

from __future__ import annotations

import itertools
import warnings

import numpy as np
import torch

from inrmotion.evaluate.novelty import root_relative
from inrmotion.evaluate.plausibility import RATIO_BAR, nearest_code_distance
from inrmotion.evaluate.progress import largest_rotation_step, normalised_windows

NEAR_IDENTICAL_M = 0.02  # 2 cm mean joint offset: a difference a viewer does not see (docs/evaluation.md)
WORST = 3  # lengths listed per action and measure
POP_FACTOR = 2.0  # a one-frame root turn over twice the real maximum is a pop


def _decode(run, codes: np.ndarray, length: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(joints [S, T, J, 3], root rotations [S, T, 3, 3], the root rotations before the repair of unreliable
    6D frames (data/rotations.py) [S, T, 3, 3])."""
    from inrmotion.data.rotations import sixd_to_matrix

    with torch.no_grad():
        out = run.decode(torch.as_tensor(codes, dtype=torch.float32), int(length))
    unrepaired = sixd_to_matrix(out["motion"][..., 3:9].double()).numpy()
    return out["joints"].numpy(), out["rotations"].numpy()[:, :, 0], unrepaired


def real_pop_threshold(run, action: int) -> float:
    """POP_FACTOR × the largest one-frame root rotation over the action's real sequences (degrees)."""
    seqs = [s for s in run.dataset.sequences if int(s.action) == action]
    return POP_FACTOR * max(largest_rotation_step(s.rotations[:, 0]) for s in seqs)


def near_identical_share(joints: np.ndarray, threshold: float = NEAR_IDENTICAL_M) -> float:
    """joints [S, T, J, 3] of one length: the share of the S(S−1)/2 seed pairs closer than ``threshold``."""
    rel = [root_relative(j) for j in joints]
    pairs = list(itertools.combinations(range(len(rel)), 2))
    close = sum(float(np.linalg.norm(rel[a] - rel[b], axis=-1).mean()) < threshold for a, b in pairs)
    return close / len(pairs) if pairs else 0.0


def sweep_action(run, gmm, action: int, recognizer, training_betas: np.ndarray, trained_lengths,
                 seeds: int = 8) -> dict:
    from inrmotion.generative.sampler import sample_code

    from inrmotion.evaluate.verdicts import judge_for, summarise as summarise_verdicts

    lo, hi = gmm.spans[0][0], gmm.spans[-1][1]
    trained = {int(n) for n in trained_lengths}
    pop = real_pop_threshold(run, action)
    judge = judge_for(run.dataset, action)
    rows = []
    for length in range(lo, hi + 1):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            draws = [sample_code(gmm, length, s, warn=False) for s in range(seeds)]
        joints, root, unrepaired = _decode(run, np.stack([d.code for d in draws]), length)
        logits = recognizer.features(normalised_windows(list(joints), recognizer.num_frames))[1]
        rows.append({"length": length, "trained": length in trained,
                     "distance": float(np.median([nearest_code_distance(d.beta, training_betas) for d in draws])),
                     "accuracy": float(np.mean(np.argmax(logits, axis=1) == action)),
                     "near_identical": near_identical_share(joints),
                     "pops": float(np.mean([largest_rotation_step(r) > pop for r in root])),
                     "pops_unrepaired": float(np.mean([largest_rotation_step(r) > pop for r in unrepaired])),
                     "completes": None if judge is None else judge.share(length, list(joints), list(root))})
    reference = float(np.median([r["distance"] for r in rows if r["trained"]]))
    for r in rows:
        r["plausibility"] = r.pop("distance") / reference
    out = summarise(rows, reference)
    out["pop_threshold_deg"] = pop
    out["completion"] = None if judge is None else {"measure": judge.measure, **(summarise_verdicts(rows) or {})}
    return out


def summarise(rows: list[dict], reference: float) -> dict:
    def worst(key, reverse):
        ranked = sorted(rows, key=lambda r: r[key], reverse=reverse)[:WORST]
        return [[r["length"], round(r[key], 3)] for r in ranked]
    untrained = [r for r in rows if not r["trained"]]
    return {"lengths": len(rows), "untrained_lengths": len(untrained), "plausibility_reference": reference,
            "plausibility_worst": worst("plausibility", True),
            "plausibility_over_bar": [r["length"] for r in rows if r["plausibility"] > RATIO_BAR],
            "accuracy_mean": float(np.mean([r["accuracy"] for r in rows])),
            "accuracy_untrained": float(np.mean([r["accuracy"] for r in untrained])) if untrained else None,
            "accuracy_worst": worst("accuracy", False),
            "near_identical_mean": float(np.mean([r["near_identical"] for r in rows])),
            "near_identical_worst": worst("near_identical", True),
            "pops_mean": float(np.mean([r["pops"] for r in rows])),
            "pops_unrepaired_mean": float(np.mean([r["pops_unrepaired"] for r in rows])),
            "pops_worst": worst("pops", True),
            "rows": rows}


def slider_sweep(run, gmms: dict, recognizer, seeds: int = 8, log=print) -> dict:
    """``gmms``: action index → GMMFile (evaluate's load_run_gmms). Returns {action name: summary}."""
    ds = run.dataset
    mu = run.sequence_mu.double().numpy()
    lengths, labels = ds.lengths(), ds.labels()
    out = {}
    for a, g in sorted(gmms.items()):
        mask = labels == a
        out[ds.action_names[a]] = s = sweep_action(run, g, a, recognizer, mu[mask, :g.beta_dim], lengths[mask],
                                                   seeds=seeds)
        log(f"  {ds.action_names[a]:12s} {s['lengths']} lengths: plausibility worst {s['plausibility_worst'][0]}, "
            f"accuracy {s['accuracy_mean']:.2f}, near-identical pairs {s['near_identical_mean']:.2f}")
    return {"seeds": seeds, "near_identical_m": NEAR_IDENTICAL_M, "plausibility_bar": RATIO_BAR, "actions": out}


def render_markdown(sweep: dict, title: str) -> str:
    """The sweep as a report section: one row per action, its worst lengths by each measure."""
    lines = [f"## Slider sweep: {title}", "",
             f"Every integer length of each action's range, seeds 0–{sweep['seeds'] - 1} "
             f"(python/inrmotion/evaluate/slider_sweep.py). Plausibility = median distance of drawn codes to the "
             f"nearest training code over its median at trained lengths (bar ≤ {sweep['plausibility_bar']}); "
             f"accuracy = share of draws the recognizer assigns to the action (whole motion); near-identical = "
             f"share of seed pairs closer than {sweep['near_identical_m'] * 100:.0f} cm; pops = share of draws "
             "whose root turns more in one frame than twice the action's fastest real one-frame turn (as drawn, "
             "after the repair of unreliable 6D frames; in brackets without it). Worst lengths as [length, value].",
             "",
             "Completes = share of draws that do the action, judged per draw against the real sequences within "
             "±15 % of the length (evaluate/verdicts.py; – where the action has no criterion or no real sequence "
             "is near), mean over judged lengths, then the worst lengths.", "",
             "| action | lengths (untrained) | plausibility worst | lengths over bar | accuracy mean (untrained) | "
             "accuracy worst | near-identical mean | near-identical worst | pops mean | pops worst | completes |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, s in sweep["actions"].items():
        over = s["plausibility_over_bar"]
        over_text = "none" if not over else f"{len(over)}: {_ranges(over)}"
        acc_u = "–" if s["accuracy_untrained"] is None else f"{s['accuracy_untrained']:.2f}"
        lines.append(f"| {name} | {s['lengths']} ({s['untrained_lengths']}) | {_pairs(s['plausibility_worst'])} | "
                     f"{over_text} | {s['accuracy_mean']:.2f} ({acc_u}) | {_pairs(s['accuracy_worst'])} | "
                     f"{s['near_identical_mean']:.2f} | {_pairs(s['near_identical_worst'])} | "
                     + (f"{s['pops_mean']:.2f}{_unrepaired(s)} | {_pairs(s['pops_worst'])} |" if "pops_mean" in s
                        else "– | – |") + f" {_completes(s)} |")
    return "\n".join(lines) + "\n"


def _completes(s: dict) -> str:
    c = s.get("completion")
    if not c or "mean" not in c:
        return "–"
    return f"{c['mean']:.2f} ({c['judged_lengths']} lengths; worst {_pairs(c['worst'])})"


def _unrepaired(s: dict) -> str:
    return f" ({s['pops_unrepaired_mean']:.2f})" if "pops_unrepaired_mean" in s else ""


def _pairs(p) -> str:
    return ", ".join(f"{n}: {v:.2f}" for n, v in p)


def _ranges(values: list[int]) -> str:
    """[38, 39, 40, 43] → '38–40, 43'."""
    out, start = [], values[0]
    for prev, cur in zip(values, values[1:] + [None]):
        if cur != prev + 1 if cur is not None else True:
            out.append(f"{start}–{prev}" if prev != start else f"{start}")
            start = cur
    return ", ".join(out)

