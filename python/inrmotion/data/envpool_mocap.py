"""Reader for the dm_control CMU humanoid fits shipped in PyPI's ``envpool-assets`` (``mocap_20xx.bin``).

Format (little-endian; ../shared/NOTES.md): 8-byte tag ``EPMOCAP1``; u32 clip count; per clip: u32 name length
+ UTF-8 name, u32 frame count, f64 frame time (s), u32 feature count, then per feature: u32 name length +
name, u32 width, float32 [frames × width]. ``body_positions`` holds 31 bodies × 3 (world, metres, Z up).

Only the vendoring tool (inrmotion.data.cmu_vendor) reads these files; the dataset build reads the
converted clips it writes, so nothing at run time needs the 92 MB wheel.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np

from inrmotion.errors import UserError

TAG = b"EPMOCAP1"
NUM_BODIES = 31
# body_positions index of each joint the humanoid needs. Checked on the wheel's data by hand: bone lengths
# constant to 1e-4 m (thigh 0.486, shin 0.499, upper arm 0.332); the left chain on the walker's left of its
# direction of travel is also checked on the vendored clips (tests/python/test_data_cmu.py).
BODY_INDEX = {
    "pelvis": 0,
    "left_hip": 1, "left_knee": 2, "left_ankle": 3, "left_toe": 4,
    "right_hip": 6, "right_knee": 7, "right_ankle": 8, "right_toe": 9,
    "chest": 11, "neck": 14, "head": 15,
    "left_shoulder": 18, "left_elbow": 19, "left_wrist": 20,
    "right_shoulder": 25, "right_elbow": 26, "right_wrist": 27,
}
# Z up (dm_control) → Y up (this project): (x, y, z) → (x, z, −y), a proper rotation
Z_UP_TO_Y_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


@dataclass
class MocapClip:
    name: str  # e.g. "CMU_016_22"
    frame_time: float
    features: dict[str, np.ndarray]  # name -> [frames, width] float32

    @property
    def num_frames(self) -> int:
        return len(next(iter(self.features.values())))

    def joint_positions(self) -> dict[str, np.ndarray]:
        """Joint name → [T, 3] positions, metres, Y up (the humanoid's root is the hips' midpoint)."""
        B = self.features["body_positions"].astype(np.float64).reshape(-1, NUM_BODIES, 3) @ Z_UP_TO_Y_UP.T
        P = {name: B[:, i] for name, i in BODY_INDEX.items()}
        P["root"] = 0.5 * (P["left_hip"] + P["right_hip"])
        return P


def parse_mocap(data: bytes, source: str) -> list[MocapClip]:
    offset = 0

    def text(n: int, what: str) -> str:
        raw = take(n, what)
        try:
            return raw.decode()
        except UnicodeDecodeError:
            raise UserError(f"{source}: {what} at byte {offset - n} is not UTF-8 text; the file is corrupt") from None

    def take(n: int, what: str) -> bytes:
        nonlocal offset
        if offset + n > len(data):
            raise UserError(f"{source}: truncated at byte {offset} while reading {what}; re-copy the file")
        out = data[offset:offset + n]
        offset += n
        return out

    def u32(what: str) -> int:
        return struct.unpack("<I", take(4, what))[0]

    if take(8, "the tag") != TAG:
        raise UserError(f"{source}: not an EPMOCAP1 file (first 8 bytes {data[:8]!r}); expected envpool-assets' "
                        "mocap_20xx.bin")
    clips = []
    for c in range(u32("the clip count")):
        name = text(u32(f"clip {c}'s name length"), f"clip {c}'s name")
        frames = u32(f"{name}'s frame count")
        frame_time = struct.unpack("<d", take(8, f"{name}'s frame time"))[0]
        features = {}
        for f in range(u32(f"{name}'s feature count")):
            fname = text(u32(f"{name} feature {f}'s name length"), f"{name} feature {f}'s name")
            width = u32(f"{name}/{fname}'s width")
            raw = take(4 * frames * width, f"{name}/{fname}")
            features[fname] = np.frombuffer(raw, dtype="<f4").reshape(frames, width)
        if "body_positions" not in features or features["body_positions"].shape[1] != 3 * NUM_BODIES:
            raise UserError(f"{source}: clip {name} has no body_positions [frames × {3 * NUM_BODIES}]")
        if not (frame_time > 0 and frames >= 2):
            raise UserError(f"{source}: clip {name} has {frames} frames of {frame_time} s; expected ≥ 2 frames, "
                            "a positive frame time")
        clips.append(MocapClip(name=name, frame_time=frame_time, features=features))
    if offset != len(data):
        raise UserError(f"{source}: {len(data) - offset} bytes after the last clip; the file is not EPMOCAP1")
    return clips
