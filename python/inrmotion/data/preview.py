"""Dataset summaries for people: a text report and a contact sheet of stick figures."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from inrmotion.data.dataset import MotionDataset
from inrmotion.errors import UserError


def length_histogram(lengths: np.ndarray, bins: int = 8) -> list[tuple[int, int, int]]:
    """[(low, high, count)] over equal-width bins of the sequence lengths; fewer bins than ``bins`` when the
    lengths span fewer values (one bin per length: every sequence of one length is one bin, not eight empty
    ones with edges like "90-89")."""
    lo, hi = int(lengths.min()), int(lengths.max())
    bins = max(1, min(bins, hi + 1 - lo))
    edges = np.linspace(lo, hi + 1, bins + 1).round().astype(int)
    counts, _ = np.histogram(lengths, bins=edges)
    return [(int(edges[i]), int(edges[i + 1]) - 1, int(c)) for i, c in enumerate(counts)]


def info_text(ds: MotionDataset) -> str:
    lengths, labels = ds.lengths(), ds.labels()
    lines = [
        f"dataset: {ds.name}   sequences: {len(ds)}   classes: {len(ds.action_names)}   fps: {ds.fps:g}",
        f"skeleton: {ds.skeleton.num_joints} joints ({', '.join(ds.skeleton.joint_names)})",
        f"frames: {int(lengths.sum())} total, length {int(lengths.min())}-{int(lengths.max())} "
        f"(median {int(np.median(lengths))})",
        f"fingerprint: {ds.fingerprint()}",
        "",
        f"{'class':<12} {'count':>5} {'real':>5} {'min':>5} {'median':>6} {'max':>5}",
    ]
    for a, name in enumerate(ds.action_names):
        mask = labels == a
        L = lengths[mask]
        real = sum(1 for s, m in zip(ds.sequences, mask) if m and "real" in s.source)
        lines.append(f"{name:<12} {int(mask.sum()):>5} {real:>5} {int(L.min()):>5} {int(np.median(L)):>6} {int(L.max()):>5}")
    lines += ["", "length histogram (frames: sequences)"]
    peak = max(c for _, _, c in length_histogram(lengths))
    for lo, hi, c in length_histogram(lengths):
        lines.append(f"  {lo:>4}-{hi:<4} {c:>4} {'#' * max(1, round(40 * c / peak)) if c else ''}")
    lines += ["", "provenance:"]
    lines += [f"  {k}: {v}" for k, v in ds.provenance.items()]
    return "\n".join(lines)


def check_out_path(out) -> Path:
    out = Path(out)
    if out.suffix.lower() != ".png":
        raise UserError(f"{out}: the contact sheet is written as PNG; give a path ending in .png")
    if not out.parent.exists():
        raise UserError(f"{out.parent}: folder does not exist; create it or choose another --out")
    return out


def contact_sheet(ds: MotionDataset, out, poses: int = 6, per_class: int = 1, seed: int = 0,
                  match: str | None = None) -> Path:
    """One row per action (``per_class`` sequences each), ``poses`` frames evenly over time (``pose_sheet``)."""
    out = check_out_path(out)
    rng = np.random.default_rng(seed)
    labels = ds.labels()
    rows = []
    for a, name in enumerate(ds.action_names):
        idx = np.flatnonzero(labels == a)
        if match is not None:
            idx = np.array([i for i in idx if match in ds.sequences[i].source], dtype=int)
        if len(idx) == 0:
            continue
        rows += [(name, int(i)) for i in rng.choice(idx, size=min(per_class, len(idx)), replace=False)]
    if not rows:
        raise UserError(f"--match {match!r}: no sequence's source contains it; `inrmotion data info` lists sources")
    sk = ds.skeleton
    sheet = []
    for name, i in rows:
        seq = ds.sequences[i]
        P, G = sk.fk(seq.rotations.astype(np.float64), seq.root.astype(np.float64), return_global=True)
        sheet.append(SheetRow(f"{name}\n#{i} T={seq.length}", np.concatenate([P, sk.end_site_positions(P, G)], 1),
                              title=seq.source if match is not None else None))
    return pose_sheet(sk, sheet, out, poses, f"{ds.name}: side view, +Z (heading) to the right, +Y up; right limbs red")


@dataclass
class SheetRow:
    label: str
    points: np.ndarray  # [T, J + E, 3]: joints, then end sites
    marks: np.ndarray | None = None  # [T, J + E] points drawn as green dots (e.g. planted feet)
    title: str | None = None


def pose_sheet(sk, rows: list[SheetRow], out, poses: int = 6, title: str = "") -> Path:
    """A PNG of stick figures, one row per ``SheetRow``, ``poses`` frames evenly over its time.

    Side view: world +Z (the canonical heading) to the right, +Y up, ground at y = 0. Right limbs red,
    left limbs blue; toes are drawn, so a figure facing +Z has its feet pointing right.
    """
    out = check_out_path(out)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    bones = [(sk.parents[j], j) for j in range(1, sk.num_joints)]
    colours = ["tab:red" if "right" in sk.joint_names[j] else "tab:blue" if "left" in sk.joint_names[j] else "0.2"
               for _, j in bones]
    site_colours = ["tab:red" if "right" in e["name"] else "tab:blue" if "left" in e["name"] else "0.2"
                    for e in sk.end_sites]
    J = sk.num_joints
    gap = 1.8  # metres between poses in a row
    fig, axes = plt.subplots(len(rows), 1, figsize=(1.5 * poses, 1.6 * len(rows)), squeeze=False)
    for r, row in enumerate(rows):
        ax = axes[r, 0]
        pts = row.points
        segments, cols, marked = [], [], []
        frames = np.linspace(0, pts.shape[0] - 1, poses).round().astype(int)
        for c, t in enumerate(frames):
            # Side view: z (the heading) is drawn to the right, each pose centred on its own root.
            shift = np.array([c * gap - pts[t, 0, 2], 0.0])
            yz = lambda x: x[..., [2, 1]] + shift  # noqa: E731, B023 (called only in this iteration)
            segments += [yz(pts[t, [p, j]]) for p, j in bones]
            cols += colours
            segments += [yz(np.stack([pts[t, e["parent"]], pts[t, J + k]])) for k, e in enumerate(sk.end_sites)]
            cols += site_colours
            if row.marks is not None:
                marked += [yz(pts[t, k]) for k in np.flatnonzero(row.marks[t])]
            ax.text(c * gap, 1.75, f"f{t}", fontsize=6, ha="center")
        ax.add_collection(LineCollection(segments, colors=cols, linewidths=1.5))
        if marked:
            m = np.array(marked)
            ax.scatter(m[:, 0], m[:, 1], s=9, color="tab:green", zorder=3)
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_xlim(-0.9, (poses - 1) * gap + 0.9)
        ax.set_ylim(-0.1, 1.9)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_ylabel(row.label, fontsize=7)
        if row.title:
            ax.set_title(row.title, fontsize=6, loc="left")
    fig.suptitle(title, fontsize=8)
    fig.tight_layout(rect=(0, 0, 1, 0.985))
    from inrmotion.atomic import atomic_write_bytes

    try:
        atomic_write_bytes(out, lambda f: fig.savefig(f, format="png", dpi=80))
    finally:
        plt.close(fig)
    return out
