"""Motion seen up close: the measures a viewer notices once the action itself is right.

- **spectrum** (``band_power``): per motion, the power spectrum of every joint's root-relative position
  (mean removed, Hann window), summed over joints and axes, split into a gait band (0.5–3 Hz) and a high band
  (above 3 Hz). Damping lowers the gait band; jitter raises the high band; each is reported as a ratio to the
  real data's, so each failure has its own number.
- **extremes per action**: the largest one-frame root rotation (a pop), the fastest joint, and the deepest
  point below the floor, against the real sequences of the action.
- **rotation travelled** (pelvis): Σ of frame-to-frame root rotation angles at fixed lengths, the median over
  seeds against the median of the real sequences within ±15 % of the length.
- **flight**: for jumps, the highest the lowest foot point gets above the floor, over every length of the
  slider × seeds; every real jump clears ``FLIGHT_M``.
"""

from __future__ import annotations

import warnings

import numpy as np
import torch

from inrmotion.evaluate.progress import rotation_steps, rotation_travelled

GAIT_BAND_HZ = (0.5, 3.0)
FLIGHT_M = 0.10
TRAVEL_SEEDS = 12
FLIGHT_SEEDS = 20
TRAVEL_LENGTHS = (40, 60, 90, 120)  # plus each action's shortest and longest
NEAR_LENGTH = 0.15


def band_power(joints: np.ndarray, fps: float) -> tuple[float, float]:
    """(gait-band, high-band) mean-square power (m²) of one motion's root-relative joint positions [T, J, 3]."""
    j = np.asarray(joints, np.float64)
    T = j.shape[0]
    if T < 8:
        return 0.0, 0.0
    rel = j[:, 1:] - j[:, :1]
    rel = rel - rel.mean(axis=0)
    window = np.hanning(T)[:, None, None]
    spec = np.abs(np.fft.rfft(rel * window, axis=0)) ** 2 / np.sum(window ** 2)
    freq = np.fft.rfftfreq(T, 1.0 / fps)
    per_bin = spec.sum(axis=(1, 2))
    gait = (freq >= GAIT_BAND_HZ[0]) & (freq < GAIT_BAND_HZ[1])
    return float(per_bin[gait].sum()), float(per_bin[freq >= GAIT_BAND_HZ[1]].sum())


def spectrum(joint_list: list[np.ndarray], fps: float) -> dict:
    p = np.array([band_power(j, fps) for j in joint_list])
    return {"gait_band_power_m2": float(p[:, 0].mean()), "high_band_power_m2": float(p[:, 1].mean())}


def extremes(joints: np.ndarray, points: np.ndarray, root_rotations: np.ndarray, fps: float) -> dict:
    """One motion's largest one-frame root rotation (deg), fastest joint (m/s), deepest point below y = 0 (m)."""
    steps = rotation_steps(root_rotations)
    speed = np.linalg.norm(np.diff(np.asarray(joints, np.float64), axis=0), axis=-1) * fps
    return {"root_step_deg": float(steps.max()) if steps.size else 0.0,
            "joint_speed_m_s": float(speed.max()) if speed.size else 0.0,
            "deepest_m": float(max(0.0, -np.asarray(points)[..., 1].min()))}


def extremes_per_action(ms, fps: float, names) -> dict:
    """Per action the worst (max) of ``extremes`` over the set's motions of that action."""
    out = {}
    for a in np.unique(ms.labels):
        idx = np.flatnonzero(ms.labels == a)
        rows = [extremes(ms.joints[i], ms.points[i], ms.root_rotations[i], fps) for i in idx]
        out[names[int(a)]] = {k: max(r[k] for r in rows) for k in rows[0]}
    return out


def _decode(run, codes, length: int):
    with torch.no_grad():
        out = run.decode(torch.as_tensor(np.asarray(codes), dtype=torch.float32), int(length))
    return out


def _slider(run, gmms: dict | None) -> dict[int, tuple[int, int]]:
    """Per action the lengths the app's slider offers: the GMM's trained range, or (ACTOR, no GMM) the real
    sequences' range."""
    if gmms is not None:
        return {a: (g.spans[0][0], g.spans[-1][1]) for a, g in gmms.items()}
    lengths, labels = run.dataset.lengths(), run.dataset.labels()
    return {int(a): (int(lengths[labels == a].min()), int(lengths[labels == a].max())) for a in np.unique(labels)}


def _draws(run, gmms: dict | None, action: int, length: int, seeds: int) -> np.ndarray:
    """Codes of seeds 0..S−1 at one length: the length-conditional sampler, or ACTOR's prior."""
    if gmms is None:
        from inrmotion.generative.actor_prior import actor_codes

        return actor_codes(run.action_mu.numpy(), np.full(seeds, action), np.arange(seeds))
    from inrmotion.generative.sampler import sample_code

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return np.stack([sample_code(gmms[action], length, s, warn=False).code for s in range(seeds)])


def rotation_travelled_table(run, gmms: dict | None, seeds: int = TRAVEL_SEEDS) -> dict:
    """Per action and length: the median pelvis rotation travelled over ``seeds`` draws, the real median
    within ±15 % of the length (None where no real sequence is that long), and their ratio."""
    ds = run.dataset
    slider = _slider(run, gmms)
    real = {a: [(s.root.shape[0], rotation_travelled(s.rotations[:, 0])) for s in ds.sequences
                if int(s.action) == a] for a in slider}
    out = {}
    for a, (lo, hi) in sorted(slider.items()):
        rows = []
        for L in sorted({lo, hi, *(n for n in TRAVEL_LENGTHS if lo <= n <= hi)}):
            R = _decode(run, _draws(run, gmms, a, L, seeds), L)["rotations"].numpy()[:, :, 0]
            gen = float(np.median([rotation_travelled(r) for r in R]))
            near = [v for n, v in real[a] if abs(n - L) <= NEAR_LENGTH * L]
            ref = float(np.median(near)) if near else None
            rows.append({"length": L, "generated_deg": gen, "real_deg": ref,
                         "ratio": gen / ref if ref else None, "real_count": len(near)})
        out[ds.action_names[a]] = rows
    return out


def flight_sweep(run, gmms: dict | None, seeds: int = FLIGHT_SEEDS) -> dict:
    """For each action named like a jump: at every slider length, the share of ``seeds`` draws whose lowest
    foot point clears ``FLIGHT_M`` at some frame, and the real jumps' smallest flight."""
    ds = run.dataset
    sk = ds.skeleton
    site_idx, joint_idx = sk.foot_sites()
    out = {}
    for a, (lo, hi) in sorted(_slider(run, gmms).items()):
        name = ds.action_names[a]
        if "jump" not in name.lower():
            continue

        def flight(rotations, root) -> float:
            P, G = sk.fk(rotations.astype(np.float64), root.astype(np.float64), return_global=True)
            feet = sk.end_site_positions(P, G)[:, site_idx] if site_idx else P[:, joint_idx]
            return float(feet[..., 1].min(axis=1).max())

        real = [flight(s.rotations, s.root) for s in ds.sequences if int(s.action) == a]
        rows = []
        for L in range(lo, hi + 1):
            out_ = _decode(run, _draws(run, gmms, a, L, seeds), L)
            f = [flight(r, p) for r, p in zip(out_["rotations"].numpy(), out_["root"].numpy())]
            rows.append({"length": L, "flies": float(np.mean(np.array(f) >= FLIGHT_M)), "median_m": float(np.median(f))})
        out[name] = {"seeds": seeds, "flight_m": FLIGHT_M, "real_min_m": float(min(real)),
                     "real_share": float(np.mean(np.array(real) >= FLIGHT_M)),
                     "flies_min": min(r["flies"] for r in rows),
                     "lengths_not_all_flying": [r["length"] for r in rows if r["flies"] < 1.0],
                     "rows": rows}
    return out


def close_up_row(ms, skeleton, fps: float, reference=None) -> dict:
    """The close-up measures of one set: skating, penetration, jerk (motion_metrics), the spectrum bands,
    the set's worst one-frame root rotation, fastest joint and deepest point, and with ``reference`` (a set
    index-aligned with this one) the mean per-joint position error against it (MPJPE, m)."""
    from inrmotion.evaluate import motion_metrics as MM

    row = {"jerk_m_s3": MM.mean_jerk(ms.joints, fps), **MM.ground_penetration(ms.points), **spectrum(ms.joints, fps)}
    if ms.feet is not None:
        row.update(MM.foot_skating(ms.feet, fps))
    ext = [extremes(j, p, r, fps) for j, p, r in zip(ms.joints, ms.points, ms.root_rotations)]
    row.update({f"max_{k}": max(e[k] for e in ext) for k in ext[0]})
    if reference is not None:
        row["mpjpe_m"] = float(np.mean([np.linalg.norm(a - b, axis=-1).mean() for a, b in
                                        zip(ms.joints, reference.joints)]))
    return row


CLOSE_UP_ROWS = [("real", "Real"), ("real_clean", "Real, cleaned"), ("reconstructed", "Reconstructed"),
                 ("reconstructed_clean", "Reconstructed, cleaned"), ("generated", "Generated"),
                 ("generated_clean", "Generated, cleaned")]
TRAVEL_ACTIONS = ("run", "dance", "spin", "cartwheel", "backflip", "roll")  # where the pelvis turns a lot
ROOT_STEP_FACTOR = 1.5
DEEPEST_BAR_M = 0.02


def _mean(entry):
    return entry["mean"] if isinstance(entry, dict) else entry


def render_markdown(detail: dict) -> str:
    rows = detail["rows"]
    real = {k: _mean(v) for k, v in rows["real"].items()}
    cols = [("foot_skating_m_s", "Skating (m/s)", 3), ("penetration_m", "Penetration (m)", 4),
            ("penetrating_frames", "Frames > 1 cm below", 3), ("max_deepest_m", "Deepest (m)", 3),
            ("jerk_m_s3", "Jerk (m/s³)", 0), ("gait_band_power_m2", "Gait band 0.5–3 Hz (× real)", "r"),
            ("high_band_power_m2", "Above 3 Hz (× real)", "r"), ("max_root_step_deg", "Largest root step (°)", 0),
            ("mpjpe_m", "MPJPE vs real (m)", 3), ("fid", "FID", 3), ("accuracy", "Accuracy", 3)]

    def fmt(key, v, digits):
        if v is None:
            return "–"
        return f"{v / real[key]:.2f}×" if digits == "r" else f"{v:.{digits}f}"
    lines = ["## Up close: feet, rhythm, pops, flight", "",
             "python/inrmotion/evaluate/detail.py; docs/evaluation.md. *Cleaned* = the clean-up the app applies by "
             "default (generative/foot_lock.py): each frame lifted out of the floor, then feet locked while planted "
             "(≤ 5 cm and ≤ 2 m/s; ankle pinned, two-bone leg IK). Generated rows: mean over the replications; the largest root step and the "
             "deepest point are the worst motion of the set.", "",
             "| | " + " | ".join(h for _, h, _ in cols) + " |", "|---" * (len(cols) + 1) + "|"]
    for key, label in CLOSE_UP_ROWS:
        if key in rows:
            r = {k: _mean(v) for k, v in rows[key].items()}
            lines.append(f"| {label} | " + " | ".join(fmt(k, r.get(k), d) for k, _, d in cols) + " |")
    ext = detail["extremes_per_action"]
    lines += ["", "Per action, the worst motion (generated: replication 0): largest one-frame root rotation, fastest "
              "joint, deepest point below the floor; real → generated (→ cleaned).", "",
              "| action | root step (°) | joint speed (m/s) | deepest (cm) |", "|---|---|---|---|"]
    for name, r in ext["real"].items():
        g, c = ext["generated"][name], ext["generated_clean"][name]
        flag = " **pop**" if g["root_step_deg"] > ROOT_STEP_FACTOR * r["root_step_deg"] else ""
        lines.append(f"| {name} | {r['root_step_deg']:.0f} → {g['root_step_deg']:.0f}{flag} | "
                     f"{r['joint_speed_m_s']:.1f} → {g['joint_speed_m_s']:.1f} | {100 * r['deepest_m']:.1f} → "
                     f"{100 * g['deepest_m']:.1f} → {100 * c['deepest_m']:.1f} |")
    travel = detail["rotation_travelled"]
    lines += ["", f"Pelvis rotation travelled, generated / real (median of {TRAVEL_SEEDS} seeds against the real "
              f"median within ±{round(100 * NEAR_LENGTH)} % of the length; – where no real sequence is that long):", "",
              "| action | " + " | ".join(["lengths: ratio"]) + " |", "|---|---|"]
    for name, rs in travel.items():
        cells = ", ".join(f"{r['length']}: {'–' if r['ratio'] is None else format(r['ratio'], '.2f')}" for r in rs)
        lines.append(f"| {name} | {cells} |")
    for name, f in (detail.get("flight") or {}).items():
        lines += ["", f"Flight ({name}): share of {f['seeds']} draws whose lowest foot point clears "
                  f"{f['flight_m']:.2f} m, at every slider length: lowest {f['flies_min']:.2f}; lengths where not every "
                  f"draw flies: {len(f['lengths_not_all_flying'])} of {len(f['rows'])}; real jumps: "
                  f"{f['real_share']:.2f} fly (smallest flight {f['real_min_m']:.3f} m)."]
    lines += ["", "| Criterion | Measured | Met |", "|---|---|---|"]
    for crit, measured, ok in close_up_bar(detail):
        lines.append(f"| {crit} | {measured} | {'yes' if ok else '**no**'} |")
    return "\n".join(lines) + "\n"


def close_up_bar(detail: dict) -> list[tuple[str, str, bool]]:
    rows = {k: {m: _mean(v) for m, v in r.items()} for k, r in detail["rows"].items()}
    real, gen, clean = rows["real"], rows["generated"], rows["generated_clean"]
    out = []
    for key, r in (("raw", gen), ("cleaned", clean)):
        s = r["foot_skating_m_s"] / real["foot_skating_m_s"]
        out.append((f"foot skating ≤ 1.2× real ({key})", f"{s:.2f}×", s <= 1.2))
    j = gen["jerk_m_s3"] / real["jerk_m_s3"]
    out.append(("jerk 0.8–1.2× real", f"{j:.2f}×", 0.8 <= j <= 1.2))
    ext = detail["extremes_per_action"]
    pops = [n for n in ext["real"] if ext["generated"][n]["root_step_deg"] > ROOT_STEP_FACTOR * ext["real"][n]["root_step_deg"]]
    out.append((f"no one-frame root rotation above {ROOT_STEP_FACTOR}× the action's largest real one",
                f"{len(pops)} actions over: {', '.join(pops) or 'none'}", not pops))
    deep = max(v["deepest_m"] for v in ext["generated_clean"].values())
    out.append((f"no point more than {100 * DEEPEST_BAR_M:.0f} cm below the floor (cleaned)",
                f"deepest {100 * deep:.1f} cm", deep <= DEEPEST_BAR_M))
    ratios = [r["ratio"] for n, rs in detail["rotation_travelled"].items() if any(a in n for a in TRAVEL_ACTIONS)
              for r in rs if r["ratio"] is not None]
    if ratios:
        inside = sum(0.8 <= x <= 1.25 for x in ratios)
        out.append(("pelvis rotation travelled 0.8–1.25× real (run, dance, spin, cartwheel, backflip, roll)",
                    f"{inside}/{len(ratios)} lengths; range {min(ratios):.2f}–{max(ratios):.2f}", inside == len(ratios)))
    for name, f in (detail.get("flight") or {}).items():
        out.append((f"every {name} flies at every length", f"lowest share {f['flies_min']:.2f}", f["flies_min"] == 1.0))
    return out
