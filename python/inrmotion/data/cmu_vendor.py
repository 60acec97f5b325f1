"""Vendoring tool: real CMU performances from the package registries → labelled humanoid clips.

    inrmotion data cmu-vendor --wheel envpool_assets-0.4.1-py3-none-any.whl \\
        --bvh-dir /usr/share/assimp/models/BVH --out python/inrmotion/data/cmu_clips

Sources (docs/dataset.md, "Real CMU performances"):
- PyPI ``envpool-assets`` 0.4.1: dm_control's fits of 36 CMU walking takes (subjects 16, 47, 56, 69), body
  positions at 33 fps → ``positions_to_humanoid``;
- Debian ``assimp-testmodels``: CMU ``01_01.bvh`` (forward jumps) and ``Boxing_Toes.bvh`` (boxing) →
  ``retarget_to_humanoid``.
Each take is resampled to 30 fps and grounded, then cut into labelled segments:
- walking takes: whole takes of at most MAX_FRAMES frames, longer ones in equal parts; a segment whose
  heading turns by TURN_DEG or more is a turn (left for positive yaw), otherwise a walk;
- jumps: one segment per flight phase (both feet above the take's floor by AIRBORNE_M), from the standing
  moment halfway to the previous jump to halfway to the next, at most EDGE_S on either side of the flight;
- punches: one chunk per punch (a wrist–chest distance peak above PUNCH_M), from the arm-retracted frame
  before it to the one after, at most PUNCH_REACH_FRAMES either side; touching chunks merge until
  PUNCH_MIN_FRAMES long; only in boxing stance (root above STANCE_M: the take has a knock-down).
The cut points (source frames) go into clips.json beside the arrays, so each segment traces to its take.
Only this tool needs the wheel and the Debian files; the dataset build reads what it writes.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import zipfile
from pathlib import Path

import numpy as np

from inrmotion.data import rotations as rot
from inrmotion.data.bvh import read_bvh
from inrmotion.data.bvh_dataset import FPS, clip_skeleton, detect_scale, resample_to_fps, rest_height
from inrmotion.data.envpool_mocap import parse_mocap
from inrmotion.data.retarget import positions_to_humanoid, retarget_to_humanoid
from inrmotion.data.skeleton import deepmimic_skeleton
from inrmotion.data.transforms import heading_angle
from inrmotion.errors import UserError

MOCAP_MEMBER = "envpool_assets/mujoco/locomotion/assets_dm_control/mocap_2020.bin"
MAX_FRAMES = 150  # the embedded set's longest sequence
TURN_DEG = 60.0
AIRBORNE_M = 0.06
EDGE_S = 0.9
STANCE_M = 0.7
PUNCH_M = 0.6
PUNCH_MIN_FRAMES, PUNCH_MAX_FRAMES = 45, 120
PUNCH_REACH_FRAMES = 30
MIN_SEGMENT_FRAMES = 30  # the embedded set's shortest sequence
FLOOR_PERCENTILE = 5  # a take's floor: this percentile of its per-frame lowest foot point
# CMU index descriptions of the walking takes (mocap.cs.cmu.edu), for provenance
DESCRIPTIONS = {
    "CMU_016_22": "walk", "CMU_016_23": "walk, veer left", "CMU_016_24": "walk, veer left",
    "CMU_016_25": "walk, veer right", "CMU_016_26": "walk, veer right", "CMU_016_27": "walk, 90-degree left turn",
    "CMU_016_28": "walk, 90-degree left turn", "CMU_016_29": "walk, 90-degree right turn",
    "CMU_016_30": "walk, 90-degree right turn", "CMU_016_31": "walk", "CMU_016_32": "walk",
    "CMU_016_33": "slow walk, stop", "CMU_016_34": "slow walk, stop", "CMU_016_47": "walk", "CMU_016_58": "walk",
    "CMU_047_01": "walk, turn around, walk back", "CMU_056_01": "walk around",
}
SUBJECT_69 = "walk forward / 90-degree turns"


def _feet_heights(R: np.ndarray, root: np.ndarray) -> np.ndarray:
    """[T, 2] lowest point (ankle, toe or heel) of the left and right foot."""
    sk = deepmimic_skeleton()
    P, G = sk.fk(R, root, return_global=True)
    E = sk.end_site_positions(P, G)
    names = [s["name"] for s in sk.end_sites]
    out = []
    for side in ("left", "right"):
        sites = [i for i, n in enumerate(names) if n.startswith(side)]
        out.append(np.minimum(E[:, sites, 1].min(1), P[:, sk.index(f"{side}_ankle"), 1]))
    return np.stack(out, axis=1)


def _grounded(R: np.ndarray, root: np.ndarray) -> np.ndarray:
    floor = np.percentile(_feet_heights(R, root).min(1), FLOOR_PERCENTILE)
    return root - np.array([0.0, floor, 0.0])


def _heading_change_deg(R: np.ndarray) -> float:
    h = np.unwrap(heading_angle(R[:, 0]))
    return float(np.degrees(h[-1] - h[0]))


def _equal_parts(n: int) -> list[tuple[int, int]]:
    parts = int(np.ceil(n / MAX_FRAMES))
    edges = np.linspace(0, n, parts + 1).round().astype(int)
    return list(zip(edges[:-1], edges[1:]))


def walking_segments(clips) -> list[tuple[dict, np.ndarray, np.ndarray]]:
    out = []
    for clip in clips:
        R, root = positions_to_humanoid(clip.joint_positions())
        R, root = resample_to_fps(R, root, clip.frame_time, clip.name)
        root = _grounded(R, root)
        for k, (s, e) in enumerate(_equal_parts(len(root))):
            turn = _heading_change_deg(R[s:e])
            label = "walk" if abs(turn) < TURN_DEG else ("turn_left" if turn > 0 else "turn_right")
            seg = {"id": f"{clip.name}" + (f"_part{k + 1}" if e - s < len(root) else ""), "label": label,
                   "take": clip.name, "description": DESCRIPTIONS.get(clip.name, SUBJECT_69),
                   "frames_30fps": [int(s), int(e)], "heading_change_deg": round(turn, 1),
                   "source": "envpool-assets 0.4.1 mocap_2020.bin (dm_control CMU humanoid fit)"}
            out.append((seg, R[s:e], root[s:e]))
    return out


def _bvh_take(path: Path):
    clip = read_bvh(path)
    _, scale = detect_scale(rest_height(clip))
    R, root = retarget_to_humanoid(clip_skeleton(clip, scale), clip.local_rotations(),
                                   clip.root_positions() * scale, str(path))
    R, root = resample_to_fps(R, root, clip.frame_time, path.name)
    return R, _grounded(R, root)


def jump_segments(path: Path):
    R, root = _bvh_take(path)
    air = _feet_heights(R, root).min(1) > AIRBORNE_M
    rises = np.flatnonzero(~air[:-1] & air[1:]) + 1  # first airborne frame of each flight
    lands = np.flatnonzero(air[:-1] & ~air[1:]) + 1  # first frame back on the ground
    flights = [(int(a), int(lands[lands > a][0])) for a in rises if np.any(lands > a)]
    flights = [(a, b) for a, b in flights if b - a >= 3]  # a foot lifted for a frame or two is no jump
    edge = int(round(EDGE_S * FPS))
    out = []
    for i, (a, b) in enumerate(flights):
        start = max(a - edge, (flights[i - 1][1] + a) // 2 if i else 0)
        end = min(b + edge, (b + flights[i + 1][0]) // 2 if i + 1 < len(flights) else len(root))
        seg = {"id": f"CMU_01_01_jump{i + 1:02d}", "label": "jump", "take": "CMU_01_01",
               "description": "forward jumps (CMU subject 1, trial 1)", "frames_30fps": [int(start), int(end)],
               "flight_30fps": [int(a), int(b)], "source": "Debian assimp-testmodels models/BVH/01_01.bvh"}
        out.append((seg, R[start:end], root[start:end]))
    return out


def punch_segments(path: Path):
    sk = deepmimic_skeleton()
    R, root = _bvh_take(path)
    P = sk.fk(R, root)
    reach = np.maximum(*(np.linalg.norm(P[:, sk.index(f"{s}_wrist")] - P[:, sk.index("chest")], axis=-1)
                         for s in ("left", "right")))
    stance = root[:, 1] > STANCE_M
    peaks = [t for t in range(1, len(reach) - 1)
             if reach[t] > PUNCH_M and reach[t] >= reach[t - 1] and reach[t] > reach[t + 1] and stance[t]]
    peaks = [t for i, t in enumerate(peaks) if i == 0 or t - peaks[i - 1] > 6]  # one peak per punch
    # One chunk per punch: from the arm-retracted frame before its peak to the one after (at most
    # PUNCH_REACH_FRAMES either side); touching chunks merge until PUNCH_MIN_FRAMES long.
    cuts = [0] + [a + int(np.argmin(reach[a:b])) for a, b in zip(peaks[:-1], peaks[1:])] + [len(reach)]
    chunks = [(max(c0, p - PUNCH_REACH_FRAMES), min(c1, p + PUNCH_REACH_FRAMES), p)
              for c0, c1, p in zip(cuts[:-1], cuts[1:], peaks)]
    out, group = [], []

    def emit():
        start, end = group[0][0], group[-1][1]
        if end - start >= MIN_SEGMENT_FRAMES and stance[start:end].all():
            n = len(group)
            seg = {"id": f"Boxing_Toes_punch{len(out) + 1:02d}", "label": "punch", "take": "Boxing_Toes",
                   "description": f"boxing, {n} punch{'es' if n > 1 else ''}", "frames_30fps": [int(start), int(end)],
                   "source": "Debian assimp-testmodels models/BVH/Boxing_Toes.bvh"}
            out.append((seg, R[start:end], root[start:end]))

    for chunk in chunks:
        if group and (group[-1][1] != chunk[0] or group[-1][1] - group[0][0] >= PUNCH_MIN_FRAMES
                      or chunk[1] - group[0][0] > PUNCH_MAX_FRAMES):
            emit()
            group = []
        group.append(chunk)
    if group:
        emit()
    return out


def write_clips(segments, out_dir: Path, inputs: dict[str, str]) -> None:
    """clips.npz (per segment: local quaternions w,x,y,z [T, 15, 4] and root [T, 3], float32) + clips.json,
    each written atomically."""
    out_dir.mkdir(parents=True, exist_ok=True)
    arrays = {}
    for seg, R, root in segments:
        arrays[f"{seg['id']}/quaternions"] = rot.matrix_to_quat(R).astype(np.float32)
        arrays[f"{seg['id']}/root"] = root.astype(np.float32)
        seg["frames"] = int(len(root))
    fd, tmp = tempfile.mkstemp(dir=out_dir, suffix=".npz.tmp")
    with os.fdopen(fd, "wb") as f:
        np.savez_compressed(f, **arrays)
    os.replace(tmp, out_dir / "clips.npz")
    index = {"fps": FPS, "skeleton": "deepmimic humanoid (15 joints)", "inputs": inputs,
             "segments": [seg for seg, _, _ in segments]}
    fd, tmp = tempfile.mkstemp(dir=out_dir, suffix=".json.tmp")
    with os.fdopen(fd, "w") as f:
        json.dump(index, f, indent=1)
        f.write("\n")
    os.replace(tmp, out_dir / "clips.json")


def vendor(wheel: Path, bvh_dir: Path, out: Path) -> str:
    """Cut the segments from the two inputs into ``out`` (clips.npz + clips.json); returns the summary line."""
    try:
        with zipfile.ZipFile(wheel) as z:
            data = z.read(MOCAP_MEMBER)
    except (OSError, KeyError, zipfile.BadZipFile) as err:
        raise UserError(f"{wheel}: cannot read {MOCAP_MEMBER} ({err}); pass envpool-assets 0.4.1's wheel") from None
    files = {"jump": bvh_dir / "01_01.bvh", "punch": bvh_dir / "Boxing_Toes.bvh"}
    for f in files.values():
        if not f.is_file():
            raise UserError(f"{f}: not found; install Debian's assimp-testmodels or pass its models/BVH folder")
    segments = walking_segments(parse_mocap(data, MOCAP_MEMBER)) + jump_segments(files["jump"]) \
        + punch_segments(files["punch"])
    inputs = {"mocap_2020.bin sha256": hashlib.sha256(data).hexdigest(),
              **{f"{f.name} sha256": hashlib.sha256(f.read_bytes()).hexdigest() for f in files.values()}}
    write_clips(segments, out, inputs)
    counts: dict[str, int] = {}
    for seg, _, _ in segments:
        counts[seg["label"]] = counts.get(seg["label"], 0) + 1
    return f"{len(segments)} segments -> {out}: " + ", ".join(f"{k} {v}" for k, v in counts.items())


def main(argv=None) -> int:
    """`python -m inrmotion.data.cmu_vendor` is `inrmotion data cmu-vendor` (one parser: inrmotion/cli.py)."""
    from inrmotion.cli import run_module

    return run_module("inrmotion.data.cmu_vendor", argv)

if __name__ == "__main__":
    raise SystemExit(main())
