"""A folder of BVH files as a dataset (``--dataset bvh --path DIR``; docs/dataset.md, "Your own BVH data").

Layout: ``DIR/<action>/*.bvh`` — each sub-folder is one action, its name the label. Every file is read in
full before anything is built, so a bad file stops the whole load with one line naming it (never a partial
dataset). Per file: its channels → local rotations, file units → metres (``--scale``, or the unit detected
from the rest pose's height), resampled to 30 fps (geodesic slerp, linear root), optionally retargeted onto
the embedded humanoid (``--retarget humanoid``), lifted so its lowest joint over the take touches y = 0, cut
into windows (``--window N``), and each sequence canonicalised like the embedded set (frame 0 at x = z = 0,
facing +Z). Without retargeting all files must share one hierarchy (joint names and parents); the
dataset's skeleton is the first file's, in metres.
"""

from __future__ import annotations

import dataclasses
import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from inrmotion.data.augment import ClipSampler
from inrmotion.data.bvh import BvhClip, read_bvh
from inrmotion.data.dataset import MotionDataset, MotionSequence
from inrmotion.data.deepmimic import Clip
from inrmotion.data.retarget import mirror_by_name, retarget_to_humanoid, right_axis
from inrmotion.data.skeleton import Skeleton, deepmimic_skeleton
from inrmotion.data.transforms import DEEPMIMIC_RIGHT, canonicalise
from inrmotion.errors import UserError

FPS = 30.0  # the project's frame rate (the embedded set's)
DATA_VERSION = "bvh-1"
RETARGETS = ("humanoid",)
# Units a BVH file may be in (metres per file unit). Detection picks the one that makes the rest pose
# closest to HUMAN_HEIGHT_M tall. CMU's converted files use the ASF unit, 1/0.45 inch.
UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "inch": 0.0254, "CMU ASF unit (1/0.45 in)": 0.0254 / 0.45}
HUMAN_HEIGHT_M = 1.7
DEFAULT_RIGHT = np.array([-1.0, 0.0, 0.0])  # BVH's usual frame: Y up, facing +Z, so the right side is −X


@dataclass
class BvhOptions:
    scale: float | None = None  # metres per file unit; None: detected per file (UNITS)
    retarget: str | None = None  # None: train on the files' own skeleton; "humanoid": the embedded one
    window: int | None = None  # cut takes into windows of this many frames (at 30 fps); None: whole takes

    def validate(self) -> "BvhOptions":
        if self.scale is not None and not (np.isfinite(self.scale) and self.scale > 0):
            raise UserError(f"--scale {self.scale}: use a positive number of metres per file unit (cm: 0.01)")
        if self.retarget is not None and self.retarget not in RETARGETS:
            raise UserError(f"--retarget {self.retarget}: unknown target; use {', '.join(RETARGETS)}")
        if self.window is not None and self.window < 2:
            raise UserError(f"--window {self.window}: use at least 2 frames")
        return self

    @classmethod
    def from_dict(cls, d: dict | None, source: str = "dataset_options") -> "BvhOptions":
        d = dict(d or {})
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(d) - names)
        if unknown:
            raise UserError(f"{source}: unknown BVH option(s) {unknown}; known: {sorted(names)}")
        return cls(**d)


def detect_scale(rest_height: float) -> tuple[str, float]:
    """The unit (name, metres per unit) whose conversion puts a rest pose this tall nearest to 1.7 m."""
    if not rest_height > 0:
        return "m", 1.0
    name = min(UNITS, key=lambda u: abs(np.log(rest_height * UNITS[u] / HUMAN_HEIGHT_M)))
    return name, UNITS[name]


def clip_skeleton(clip: BvhClip, scale: float) -> Skeleton:
    names = [j.name for j in clip.joints]
    return Skeleton(
        joint_names=names, parents=[j.parent for j in clip.joints],
        offsets=np.stack([j.offset for j in clip.joints]) * scale, mirror=mirror_by_name(names),
        end_sites=[{"name": s["name"], "parent": s["parent"], "offset": list(np.asarray(s["offset"]) * scale)}
                   for s in clip.end_sites],
        lateral_axis=None)


def rest_height(clip: BvhClip) -> float:
    """Height of the rest pose (joints and end sites), file units."""
    sk = clip_skeleton(clip, 1.0)
    X = sk.rest_positions()
    y = np.concatenate([X[:, 1], [X[s["parent"], 1] + s["offset"][1] for s in sk.end_sites]])
    return float(y.max() - y.min())


def _find_files(root: Path) -> dict[str, list[Path]]:
    if not root.exists():
        raise UserError(f"{root}: folder not found; --path must be a folder with one sub-folder of .bvh files "
                        "per action (DIR/<action>/*.bvh)")
    if not root.is_dir():
        raise UserError(f"{root}: is a file, not a folder; --path takes a folder DIR/<action>/*.bvh")
    entries = sorted(p for p in root.iterdir() if not p.name.startswith("."))
    if not entries:
        raise UserError(f"{root}: the folder is empty; add one sub-folder of .bvh files per action")
    loose = [p.name for p in entries if p.is_file() and p.suffix.lower() == ".bvh"]
    if loose:
        raise UserError(f"{root}: {loose[0]} sits directly in the dataset folder; put each file in a "
                        "sub-folder named after its action (DIR/<action>/*.bvh)")
    folders = {d.name: sorted(f for f in d.iterdir() if f.is_file() and f.suffix.lower() == ".bvh")
               for d in entries if d.is_dir()}
    if not any(folders.values()):
        raise UserError(f"{root}: no .bvh files found; expected DIR/<action>/*.bvh")
    for label, files in folders.items():
        if not files:
            raise UserError(f"{root / label}: no .bvh files in this action folder; add clips or remove it")
    return folders


def _hierarchy_difference(a: BvhClip, b: BvhClip) -> str | None:
    ha, hb = a.hierarchy(), b.hierarchy()
    if len(ha) != len(hb):
        return f"{len(hb)} joints, {Path(a.source).name} has {len(ha)}"
    for j, ((na, pa), (nb, pb)) in enumerate(zip(ha, hb)):
        if na != nb or pa != pb:
            parent = lambda h, p: h[p][0] if p >= 0 else "none"  # noqa: E731
            return (f"joint {j} is '{nb}' (parent {parent(hb, pb)}), {Path(a.source).name} has '{na}' "
                    f"(parent {parent(ha, pa)})")
    return None


def resample_to_fps(R: np.ndarray, root: np.ndarray, frame_time: float, source: str) -> tuple[np.ndarray, np.ndarray]:
    times = np.arange(R.shape[0]) * frame_time
    n = int(np.floor(times[-1] * FPS + 1e-6)) + 1
    if n < 2:
        raise UserError(f"{source}: lasts {times[-1]:.3f} s, under 2 frames at {FPS:g} fps; use a longer clip")
    sampler = ClipSampler(Clip(name=source, times=times, rotations=R, root=root, loop=False), loop=False)
    return sampler.sample(np.arange(n) / FPS)


def _windows(length: int, window: int | None) -> list[tuple[int, int]]:
    """[start, end) frame ranges: whole take, or consecutive windows (a shorter tail is dropped; a take
    shorter than one window stays whole)."""
    if window is None or length <= window:
        return [(0, length)]
    return [(s, s + window) for s in range(0, length - window + 1, window)]


def load_bvh_dataset(path, options: BvhOptions | dict | None = None) -> MotionDataset:
    opts = (options if isinstance(options, BvhOptions) else BvhOptions.from_dict(options)).validate()
    root_dir = Path(path)
    folders = _find_files(root_dir)
    clips = {label: [read_bvh(f) for f in files] for label, files in folders.items()}  # all read first
    every = [c for cs in clips.values() for c in cs]
    if opts.retarget is None:
        for c in every[1:]:
            diff = _hierarchy_difference(every[0], c)
            if diff:
                raise UserError(f"{c.source}: its hierarchy differs from {every[0].source} ({diff}); all files of "
                                "a BVH dataset share one skeleton — fix the file, or use --retarget humanoid")
    scales = [("--scale", opts.scale) if opts.scale is not None else detect_scale(rest_height(c)) for c in every]
    if opts.retarget == "humanoid":
        skeleton, right = deepmimic_skeleton(), DEEPMIMIC_RIGHT
    else:
        skeleton = clip_skeleton(every[0], scales[0][1])
        r = right_axis(skeleton)
        right = r if r is not None else DEFAULT_RIGHT
        dominant = int(np.argmax(np.abs(right)))
        skeleton.lateral_axis = dominant if abs(right[dominant]) > 0.99 else None

    action_names = list(clips)
    sequences, files = [], []
    labelled = [(a, c) for a, label in enumerate(action_names) for c in clips[label]]  # the order of `every`
    for (a, c), (unit, scale) in zip(labelled, scales):
        R, p = c.local_rotations(), c.root_positions() * scale
        if opts.retarget == "humanoid":
            R, p = retarget_to_humanoid(clip_skeleton(c, scale), R, p, c.source)
        R, p = resample_to_fps(R, p, c.frame_time, c.source)
        P, G = skeleton.fk(R, p, return_global=True)
        floor = min(P[..., 1].min(), skeleton.end_site_positions(P, G)[..., 1].min(initial=np.inf))
        p = p - np.array([0.0, floor, 0.0])
        rel = Path(c.source).relative_to(root_dir).as_posix()
        for s, e in _windows(R.shape[0], opts.window):
            Rc, pc = canonicalise(R[s:e], p[s:e], right_axis=right)
            sequences.append(MotionSequence(rotations=Rc.astype(np.float32), root=pc.astype(np.float32),
                                            action=a, source=f"{rel} [{s}:{e}] | real"))
        files.append(f"{rel} ({c.num_frames} frames @ {c.fps:.4g} fps, {len(c.joints)} joints, unit {unit} "
                     f"= {scale:.6g} m)")
    digest = hashlib.sha256()
    for c in every:
        digest.update(Path(c.source).relative_to(root_dir).as_posix().encode())
        digest.update(Path(c.source).read_bytes())
    provenance = {
        "source": f"BVH folder {root_dir}",
        "files": files,
        "options": dataclasses.asdict(opts),
        "data_version": f"{DATA_VERSION} {dataclasses.asdict(opts)}",  # the options shape the arrays
        "file_sha256": digest.hexdigest(),
        "fps": FPS,
    }
    ds = MotionDataset(sequences=sequences, action_names=action_names, fps=FPS, skeleton=skeleton,
                       name="bvh" if opts.retarget is None else f"bvh-{opts.retarget}", provenance=provenance)
    return ds.validate(str(root_dir))
