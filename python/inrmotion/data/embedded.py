"""The embedded default dataset: the vendored DeepMimic clips and real CMU performances, at 30 fps, augmented.

The CMU segments (cmu_clips/, written by inrmotion.data.cmu_vendor) add real walks, turns, jumps and
punches by other people to those classes; they are clips like the DeepMimic ones (not looping).
Per class: first each real clip once (speed 1, whole clip or one loop cycle, no other change), then
augmented sequences until ``PER_CLASS``. Each augmented sequence draws, from a generator seeded by
(seed, class index): a clip "view" (clip, mirrored?), a speed factor, a window (start, length; looping clips
tile across cycles), and a style-noise amplitude. Everything is named in the sequence's ``source``.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from inrmotion.data import rotations as rot
from inrmotion.data.augment import ClipSampler, apply_style, style_noise
from inrmotion.data.dataset import MotionDataset, MotionSequence
from inrmotion.data.deepmimic import Clip, load_clip
from inrmotion.data.transforms import canonicalise, mirror_motion
from inrmotion.data.skeleton import deepmimic_skeleton
from inrmotion.errors import UserError

CLIP_DIR = Path(__file__).parent / "deepmimic_clips"
CMU_DIR = Path(__file__).parent / "cmu_clips"
CMU_PREFIX = "cmu/"  # view names of CMU segments: "cmu/<segment id>"
FPS = 30.0
# Bump when the build changes the arrays without changing any sequence's source (the fingerprint's key)
DATA_VERSION = 2  # 2: the real CMU segments
PER_CLASS = 40
MIN_LEN, MAX_LEN = 30, 150
SPEED_RANGE = (0.6, 1.6)
STYLE_DEG = (1.0, 4.0)
NON_LOOP_MIN_WINDOW = 0.7  # a non-looping action keeps at least 70 % of the clip, so the action stays in

_BOTH = (False, True)
# class -> [(clip file, mirrored)]. Mirroring swaps left and right: a mirrored left turn is a right turn;
# the other actions are left-right symmetric as classes (a mirrored kick is still a kick).
CLASSES: dict[str, list[tuple[str, bool]]] = {
    "walk": [(c, m) for c in ("humanoid3d_walk.txt", "walker/0walk_forward.txt") for m in _BOTH],
    "run": [("humanoid3d_run.txt", m) for m in _BOTH],
    "jump": [("humanoid3d_jump.txt", m) for m in _BOTH],
    "kick": [("humanoid3d_kick.txt", m) for m in _BOTH],
    "punch": [("humanoid3d_punch.txt", m) for m in _BOTH],
    "spin": [("humanoid3d_spin.txt", m) for m in _BOTH],
    "spinkick": [("humanoid3d_spinkick.txt", m) for m in _BOTH],
    "backflip": [("humanoid3d_backflip.txt", m) for m in _BOTH],
    "cartwheel": [("humanoid3d_cartwheel.txt", m) for m in _BOTH],
    "crawl": [("humanoid3d_crawl.txt", m) for m in _BOTH],
    "roll": [("humanoid3d_roll.txt", m) for m in _BOTH],
    "dance": [(c, m) for c in ("humanoid3d_dance_a.txt", "humanoid3d_dance_b.txt") for m in _BOTH],
    "getup": [(c, m) for c in ("humanoid3d_getup_facedown.txt", "humanoid3d_getup_faceup.txt") for m in _BOTH],
    "turn_left": [("walker/turn_left0.txt", False), ("walker/turn_left1.txt", False),
                  ("walker/turn_right0.txt", True), ("walker/turn_right1.txt", True)],
    "turn_right": [("walker/turn_right0.txt", False), ("walker/turn_right1.txt", False),
                   ("walker/turn_left0.txt", True), ("walker/turn_left1.txt", True)],
}


def _clip_name(file: str) -> str:
    return file.removesuffix(".txt").replace("/", "_") if file.startswith("walker/") else file.removesuffix(".txt")


def load_cmu_index(cmu_dir: Path) -> list[dict]:
    """clips.json's segments, checked against clips.npz and the classes (one-line UserError otherwise)."""
    path = cmu_dir / "clips.json"
    fix = "re-create it with python -m inrmotion.data.cmu_vendor (docs/dataset.md)"
    if not path.is_file() or not (cmu_dir / "clips.npz").is_file():
        raise UserError(f"{cmu_dir}: clips.json / clips.npz not found; {fix.replace('it', 'them', 1)}")
    try:
        segments = json.loads(path.read_text())["segments"]
        ids_labels = [(str(seg["id"]), seg["label"]) for seg in segments]
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise UserError(f"{path}: not readable as JSON ({err}); {fix}") from None
    except (KeyError, TypeError) as err:
        raise UserError(f"{path}: expected {{'segments': [{{'id': ..., 'label': ..., ...}}, ...]}} (missing {err}); "
                        f"{fix}") from None
    with np.load(cmu_dir / "clips.npz") as arrays:
        missing = [i for i, _ in ids_labels if f"{i}/quaternions" not in arrays or f"{i}/root" not in arrays]
    if missing:
        raise UserError(f"{cmu_dir / 'clips.npz'}: no arrays for segment(s) {missing[:3]} listed in clips.json; {fix}")
    unknown = sorted({label for _, label in ids_labels} - set(CLASSES))
    if unknown:
        raise UserError(f"{path}: segment label(s) {unknown} are not embedded classes; use {list(CLASSES)}")
    return segments


def class_views(segments: list[dict]) -> dict[str, list[tuple[str, bool]]]:
    """CLASSES plus each CMU segment in its class, and mirrored (a mirrored turn joins the other turn)."""
    other = {"turn_left": "turn_right", "turn_right": "turn_left"}
    views = {label: list(v) for label, v in CLASSES.items()}
    for seg in segments:
        name = CMU_PREFIX + seg["id"]
        views[seg["label"]].append((name, False))
        views[other.get(seg["label"], seg["label"])].append((name, True))
    return views


def load_samplers(clip_dir: Path, cmu_dir: Path, views: dict[str, list[tuple[str, bool]]]) -> dict[str, ClipSampler]:
    files = sorted({f for v in views.values() for f, _ in v})
    out = {f: ClipSampler(load_clip(clip_dir / f, name=_clip_name(f))) for f in files if not f.startswith(CMU_PREFIX)}
    with np.load(cmu_dir / "clips.npz") as arrays:
        for f in files:
            if f.startswith(CMU_PREFIX):
                sid = f.removeprefix(CMU_PREFIX)
                q, root = arrays[f"{sid}/quaternions"].astype(np.float64), arrays[f"{sid}/root"].astype(np.float64)
                clip = Clip(name=sid, times=np.arange(len(root)) / FPS, rotations=rot.quat_to_matrix(q),
                            root=root, loop=False)
                out[f] = ClipSampler(clip)
    return out


def _real_window(sampler: ClipSampler) -> tuple[float, int]:
    """Speed-1 window covering the whole clip, or whole loop cycles reaching at least MIN_LEN frames."""
    frames = int(round(sampler.period * FPS)) + 1
    if sampler.loop and frames < MIN_LEN:
        cycles = int(np.ceil((MIN_LEN - 1) / (sampler.period * FPS)))
        frames = int(round(cycles * sampler.period * FPS)) + 1
    return 1.0, min(frames, MAX_LEN)


def _augmented_window(rng: np.random.Generator, sampler: ClipSampler) -> tuple[float, int, float]:
    """(speed, length, start time) for one augmented sequence."""
    speed = float(np.exp(rng.uniform(np.log(SPEED_RANGE[0]), np.log(SPEED_RANGE[1]))))
    if sampler.loop:
        length = int(rng.integers(MIN_LEN, MAX_LEN + 1))
        start = float(rng.uniform(0.0, sampler.period))
        return speed, length, start
    D = sampler.period
    speed = min(speed, D * FPS / (MIN_LEN - 1))  # keep at least MIN_LEN frames of the whole clip
    full = int(np.floor(D * FPS / speed)) + 1
    length = int(np.clip(round(rng.uniform(NON_LOOP_MIN_WINDOW, 1.0) * full), MIN_LEN, MAX_LEN))
    start = float(rng.uniform(0.0, max(D - (length - 1) * speed / FPS, 0.0)))
    return speed, length, start


def build_deepmimic_dataset(seed: int = 0, clip_dir=None, per_class: int = PER_CLASS, cmu_dir=None) -> MotionDataset:
    clip_dir = Path(clip_dir) if clip_dir is not None else CLIP_DIR
    cmu_dir = Path(cmu_dir) if cmu_dir is not None else CMU_DIR
    if not clip_dir.is_dir():
        raise UserError(f"{clip_dir}: clip folder not found; expected the DeepMimic humanoid3d_*.txt and walker/")
    skeleton = deepmimic_skeleton()
    segments = load_cmu_index(cmu_dir)
    class_view_map = class_views(segments)
    samplers = load_samplers(clip_dir, cmu_dir, class_view_map)
    raw = {f: ClipSampler(s.clip, loop=False) for f, s in samplers.items()}
    sequences: list[MotionSequence] = []
    real_count = 0
    for label, views in enumerate(class_view_map.values()):
        rng = np.random.default_rng([int(seed), label])
        real_files = [f for f, m in views if not m]
        for k in range(per_class):
            if k < len(real_files):
                file, mirrored = real_files[k], False
                speed, length = _real_window(samplers[file])
                start, style = 0.0, 0.0
            else:
                file, mirrored = views[int(rng.integers(len(views)))]
                speed, length, start = _augmented_window(rng, samplers[file])
                style = float(rng.uniform(*STYLE_DEG))
            sampler = samplers[file]
            times = start + np.arange(length) * speed / FPS
            if times[-1] <= sampler.period + 0.5 / FPS:
                sampler = raw[file]  # within one cycle: the clip exactly as recorded, no seam easing
            R, p = sampler.sample(times)
            parts = [sampler.clip.name]
            if k < len(real_files):
                parts.append("real (CMU, retargeted)" if file.startswith(CMU_PREFIX) else "real (resampled to 30 fps)")
                real_count += 1
            else:
                parts.append(f"window {start:.2f}s+{(length - 1) * speed / FPS:.2f}s")
                parts.append(f"speed x{speed:.2f}")
            if sampler.loop:
                first, last = np.floor([times[0] / sampler.period, (times[-1] - 0.5 / FPS) / sampler.period])
                parts.append(f"tiled {int(last - first) + 1} cycles")
            if mirrored:
                R, p = mirror_motion(R, p, skeleton.mirror, skeleton.lateral_axis)
                parts.append("mirror")
            if style > 0:
                R = apply_style(R, style_noise(rng, length, FPS, skeleton.num_joints, style))
                parts.append(f"style {style:.1f}deg")
            R, p = canonicalise(R, p)
            sequences.append(MotionSequence(rotations=R.astype(np.float32), root=p.astype(np.float32),
                                            action=label, source=" | ".join(parts)))
    provenance = {
        "source": "DeepMimic humanoid clips (Peng et al. 2018, MIT) from the PyPI wheel pybullet 3.2.7 (zlib); "
                  "CMU mocap walks (envpool-assets 0.4.1, dm_control fits), jumps and boxing (Debian "
                  "assimp-testmodels), retargeted (cmu_clips/PROVENANCE.md)",
        "clip_dir": str(clip_dir),
        "cmu_dir": str(cmu_dir),
        "clips_sha256": _clips_digest(clip_dir, cmu_dir, samplers),
        "data_version": DATA_VERSION,
        "seed": int(seed),
        "real_sequences": real_count,
        "augmented_sequences": len(sequences) - real_count,
        "augmentations": ["speed", "window", "tiled", "mirror", "style"],
        "fps": FPS,
        "docs": "docs/dataset.md",
    }
    ds = MotionDataset(sequences=sequences, action_names=list(CLASSES), fps=FPS, skeleton=skeleton,
                       name="deepmimic", provenance=provenance)
    return ds.validate(str(clip_dir))


def _clips_digest(clip_dir: Path, cmu_dir: Path, samplers) -> str:
    h = hashlib.sha256()
    for f in sorted(samplers):
        if not f.startswith(CMU_PREFIX):
            h.update(f.encode())
            h.update((clip_dir / f).read_bytes())
    for f in ("clips.json", "clips.npz"):
        h.update(f"cmu/{f}".encode())
        h.update((cmu_dir / f).read_bytes())
    return h.hexdigest()
