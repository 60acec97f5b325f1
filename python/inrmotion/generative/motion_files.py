"""`inrmotion generate --out`: one generated motion as .npz, .bvh or .glb, the format taken from the extension, or
all of ``--count``'s motions on one .png contact sheet (each as decoded and cleaned, ``motion_sheet``)."""

from __future__ import annotations

from pathlib import Path

from inrmotion.errors import UserError

FORMATS = (".npz", ".bvh", ".glb", ".png")
SHEET = ".png"  # one file for every motion of --count


def check_out(path: Path) -> Path:
    path = Path(path)
    if path.suffix.lower() not in FORMATS:
        raise UserError(f"--out {path}: unknown file type '{path.suffix}'; use a name ending in "
                        f"{', '.join(FORMATS)}")
    return path


def numbered(path: Path, count: int) -> list[Path]:
    """``motion.bvh`` → [motion.bvh] for one motion, [motion_000.bvh, motion_001.bvh, …] for several."""
    path = check_out(path)
    if count == 1 or path.suffix.lower() == SHEET:
        return [path]
    width = max(3, len(str(count - 1)))
    return [path.with_name(f"{path.stem}_{i:0{width}d}{path.suffix}") for i in range(count)]


def save_motion(path: Path, result: dict, skeleton) -> None:
    """Write ``result`` (generate()'s dict) atomically; BVH/GLB carry ``skeleton``'s hierarchy."""
    from inrmotion.generative.generate import save_npz
    from inrmotion.train.checkpoint import atomic_write_bytes, atomic_write_text

    path = check_out(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    suffix = path.suffix.lower()
    if suffix == ".npz":
        save_npz(path, result)
    elif suffix == ".bvh":
        from inrmotion.data.bvh import write_bvh

        atomic_write_text(path, write_bvh(skeleton, result["rotations"], result["root"], result["fps"]))
    else:
        from inrmotion.data.glb import motion_glb

        data = motion_glb(skeleton, result["rotations"], result["root"], result["fps"],
                          name=result["metadata"]["action"])
        atomic_write_bytes(path, lambda f: f.write(data))


def motion_sheet(path: Path, results: list[dict], skeleton, poses: int = 8) -> Path:
    """A contact sheet (data/preview.py) of generate()'s results: per motion a row as decoded and a row after
    the clean-up (generative/foot_lock.py), its planted feet marked green."""
    import numpy as np

    from inrmotion.data.preview import SheetRow, pose_sheet
    from inrmotion.generative.foot_lock import legs, lock_feet

    rows = []
    leg_list = legs(skeleton)
    for r in results:
        m = r["metadata"]
        P, G = skeleton.fk(r["rotations"].astype(np.float64), r["root"].astype(np.float64), return_global=True)
        E = skeleton.end_site_positions(P, G)
        clean = lock_feet(P, E, skeleton, r["fps"])
        marks = np.zeros((P.shape[0], P.shape[1] + E.shape[1]), bool)
        for k, leg in enumerate(leg_list):
            marks[:, list(leg.feet)] |= clean["planted"][:, k:k + 1]
        label = f"{m['action']} T={m['length']}\nseed {m['seed']}"
        rows.append(SheetRow(label + " raw", np.concatenate([P, E], 1)))
        rows.append(SheetRow(label + " cleaned", np.concatenate([clean["joints"], clean["end_sites"]], 1), marks))
    title = (f"{results[0]['metadata']['run']}: side view, +Z to the right, +Y up; right limbs red; "
             "green: planted feet")
    return pose_sheet(skeleton, rows, path, poses, title)
