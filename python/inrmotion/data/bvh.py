"""The BVH text format (Biovision hierarchy): a strict reader and our writer.

Conventions (docs/dataset.md, "BVH"):
- A joint's CHANNELS apply in the listed order, each a rotation about the joint's own (already rotated) axis,
  so ``Zrotation Yrotation Xrotation`` means ``R_local = Rz · Ry · Rx`` (degrees). Any order per joint reads.
- Joint position = parent position + R_parent_global · OFFSET; the root's position channels are added to its
  OFFSET (as three.js's BVHLoader and Blender do). Position channels of other joints are read but not used:
  our skeletons have fixed bone offsets.
- ``Frame Time`` is seconds per frame.

The writer emits the root as ``Xposition Yposition Zposition Zrotation Yrotation Xrotation`` with OFFSET 0,
every other joint as ``Zrotation Yrotation Xrotation``, ``Frame Time`` = 1/fps, the skeleton's end sites as
``End Site`` blocks (a leaf with none gets a zero-length one, which the reader drops), in metres.
Every reader problem is a UserError naming ``file:line``, the problem and the fix.
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from inrmotion.errors import UserError

POSITION_CHANNELS = ("Xposition", "Yposition", "Zposition")
ROTATION_CHANNELS = ("Xrotation", "Yrotation", "Zrotation")
CHANNELS = POSITION_CHANNELS + ROTATION_CHANNELS
WRITE_ORDER = "ZYX"  # Euler order the writer uses: R_local = Rz · Ry · Rx
MIN_FRAMES = 2


@dataclass
class BvhJoint:
    name: str
    parent: int  # -1 for the root; joints in file (depth-first) order
    offset: np.ndarray  # [3] file units, parent frame
    channels: list[str]


@dataclass
class BvhClip:
    source: str
    joints: list[BvhJoint]
    end_sites: list[dict]  # {"name", "parent", "offset"} (file units), zero-length ones dropped
    frame_time: float
    values: np.ndarray  # [F, C] float64, channels of all joints in file order

    @property
    def num_frames(self) -> int:
        return int(self.values.shape[0])

    @property
    def fps(self) -> float:
        return 1.0 / self.frame_time

    def hierarchy(self) -> list[tuple[str, int]]:
        return [(j.name, j.parent) for j in self.joints]

    def local_rotations(self) -> np.ndarray:
        """[F, J, 3, 3]: each joint's rotation channels composed in their listed order."""
        F, J = self.num_frames, len(self.joints)
        R = np.tile(np.eye(3), (F, J, 1, 1))
        col = 0
        for j, joint in enumerate(self.joints):
            for ch in joint.channels:
                if ch in ROTATION_CHANNELS:
                    axis = ch[0].lower()
                    R[:, j] = R[:, j] @ Rotation.from_euler(axis, self.values[:, col, None], degrees=True).as_matrix()
                col += 1
        return R

    def root_positions(self) -> np.ndarray:
        """[F, 3] file units: the root's OFFSET plus its position channels (missing axes: 0)."""
        root = np.tile(self.joints[0].offset, (self.num_frames, 1))
        for k, ch in enumerate(self.joints[0].channels):
            if ch in POSITION_CHANNELS:
                root[:, POSITION_CHANNELS.index(ch)] += self.values[:, k]
        return root


class _Tokens:
    """Whitespace tokens with their 1-based line numbers."""

    def __init__(self, lines: list[str], source: str):
        self.items = [(tok, n + 1) for n, line in enumerate(lines) for tok in line.split()]
        self.i = 0
        self.source = source
        self.last_line = len(lines)

    def fail(self, line: int, problem: str):
        raise UserError(f"{self.source}:{line}: {problem}")

    def peek(self):
        return self.items[self.i] if self.i < len(self.items) else (None, self.last_line)

    def next(self, what: str):
        if self.i >= len(self.items):
            self.fail(self.last_line, f"the file ends inside the HIERARCHY, expected {what}; the file is truncated")
        tok = self.items[self.i]
        self.i += 1
        return tok

    def expect(self, word: str):
        tok, line = self.next(f"'{word}'")
        if tok != word:
            self.fail(line, f"expected '{word}', found '{tok}'")
        return line


def _number(tokens: _Tokens, what: str) -> float:
    tok, line = tokens.next(what)
    try:
        v = float(tok)
    except ValueError:
        tokens.fail(line, f"{what} '{tok}' is not a number")
    if not math.isfinite(v):
        tokens.fail(line, f"{what} is {tok}; use a finite number")
    return v


def _parse_joint(tokens: _Tokens, name: str, parent: int, line: int, joints: list, end_sites: list, seen: dict):
    if name in seen:
        tokens.fail(line, f"joint name '{name}' appears twice (first at line {seen[name]}); joint names must be unique")
    seen[name] = line
    index = len(joints)
    joint = BvhJoint(name=name, parent=parent, offset=None, channels=[])
    joints.append(joint)
    tokens.expect("{")
    while True:
        tok, tline = tokens.next(f"OFFSET, CHANNELS, JOINT, End Site or '}}' in joint '{name}'")
        if tok == "}":
            break
        if tok == "OFFSET":
            joint.offset = np.array([_number(tokens, f"OFFSET value of joint '{name}'") for _ in range(3)])
        elif tok == "CHANNELS":
            count = _number(tokens, f"CHANNELS count of joint '{name}'")
            if count != int(count) or count < 0:
                tokens.fail(tline, f"CHANNELS count {count} of joint '{name}' must be a whole number")
            for k in range(int(count)):
                ch, cline = tokens.peek()
                if ch in (None, "}", "JOINT", "End", "OFFSET", "CHANNELS"):
                    tokens.fail(cline, f"joint '{name}' declares CHANNELS {int(count)} but lists {k} channel "
                                       "name(s); make the count match the names")
                tokens.next("a channel name")
                if ch not in CHANNELS:
                    tokens.fail(cline, f"unknown channel '{ch}' in joint '{name}'; use Xposition, Yposition, "
                                       "Zposition, Xrotation, Yrotation or Zrotation")
                if ch in joint.channels:
                    tokens.fail(cline, f"channel '{ch}' appears twice in joint '{name}'")
                joint.channels.append(ch)
            nxt, nline = tokens.peek()
            if nxt in CHANNELS or _is_channel_like(nxt):
                tokens.fail(nline, f"joint '{name}' declares CHANNELS {int(count)} but lists more channel names "
                                   f"('{nxt}'); make the count match the names")
        elif tok == "JOINT":
            child, cline = tokens.next("a joint name")
            _parse_joint(tokens, child, index, cline, joints, end_sites, seen)
        elif tok == "End":
            tokens.expect("Site")
            tokens.expect("{")
            tokens.expect("OFFSET")
            offset = np.array([_number(tokens, f"End Site OFFSET value of joint '{name}'") for _ in range(3)])
            tokens.expect("}")
            if np.linalg.norm(offset) > 0:  # the writer's zero-length placeholders are dropped
                k = sum(s["parent"] == index for s in end_sites)
                end_sites.append({"name": f"{name}_end" + (str(k + 1) if k else ""), "parent": index, "offset": offset})
        else:
            tokens.fail(tline, f"unexpected '{tok}' in joint '{name}'; expected OFFSET, CHANNELS, JOINT, End Site or '}}'")
    if joint.offset is None:
        tokens.fail(line, f"joint '{name}' has no OFFSET; every joint needs 'OFFSET x y z'")


def _is_channel_like(tok) -> bool:
    return tok is not None and re.fullmatch(r"[A-Za-z]+(position|rotation)", tok) is not None


def _header_value(lines: list[str], n: int, key: str, source: str) -> tuple[str, int]:
    """The value after ``key`` on the first non-blank line at or after index n; returns (value, next index)."""
    while n < len(lines) and not lines[n].strip():
        n += 1
    if n >= len(lines):
        raise UserError(f"{source}:{len(lines)}: the MOTION section ends before '{key}'; the file is truncated")
    line = lines[n].strip()
    if not line.startswith(key):
        raise UserError(f"{source}:{n + 1}: expected '{key} …' in the MOTION section, found '{line[:40]}'")
    return line[len(key):].strip(), n + 1


def parse_bvh(text: str, source: str = "<bvh>") -> BvhClip:
    lines = text.splitlines()
    tokens = _Tokens(lines, source)
    tok, line = tokens.peek()
    if tok is None:
        raise UserError(f"{source}: the file is empty; expected a BVH file starting with HIERARCHY")
    tokens.expect("HIERARCHY")
    tokens.expect("ROOT")
    name, nline = tokens.next("the root joint's name")
    joints: list[BvhJoint] = []
    end_sites: list[dict] = []
    _parse_joint(tokens, name, -1, nline, joints, end_sites, {})
    tok, line = tokens.peek()
    if tok != "MOTION":
        if tok is None:
            raise UserError(f"{source}:{line}: the file ends after the HIERARCHY, no MOTION section; "
                            "the file is truncated")
        tokens.fail(line, f"expected 'MOTION' after the hierarchy, found '{tok}' (only one ROOT is supported)")
    n = line  # index of the line after MOTION
    value, n = _header_value(lines, n, "Frames:", source)
    try:
        frames = int(value)
    except ValueError:
        raise UserError(f"{source}:{n}: 'Frames: {value}' is not a whole number") from None
    if frames < MIN_FRAMES:
        raise UserError(f"{source}:{n}: 'Frames: {frames}'; a clip needs at least {MIN_FRAMES} frames")
    value, n = _header_value(lines, n, "Frame Time:", source)
    try:
        frame_time = float(value)
    except ValueError:
        raise UserError(f"{source}:{n}: 'Frame Time: {value}' is not a number") from None
    if not (math.isfinite(frame_time) and frame_time > 0):
        raise UserError(f"{source}:{n}: 'Frame Time: {value}' must be a positive number of seconds per frame")
    C = sum(len(j.channels) for j in joints)
    rows = [(k + 1, lines[k]) for k in range(n, len(lines)) if lines[k].strip()]
    if len(rows) < frames:
        last = rows[-1][0] if rows else n
        raise UserError(f"{source}:{last}: 'Frames: {frames}' but the MOTION section ends after {len(rows)} "
                        "frame line(s); the file is truncated or the frame count is wrong")
    rows = rows[:frames]  # real files (Boxing_Toes.bvh) carry a spare line; like three.js, read the declared count
    values = np.empty((frames, C))
    for f, (ln, text_line) in enumerate(rows):
        parts = text_line.split()
        if len(parts) != C:
            raise UserError(f"{source}:{ln}: frame {f} has {len(parts)} values but the hierarchy declares {C} "
                            "channels")
        try:
            values[f] = [float(p) for p in parts]
        except ValueError:
            bad = next(p for p in parts if not _is_float(p))
            raise UserError(f"{source}:{ln}: frame {f} value '{bad}' is not a number") from None
        if not np.all(np.isfinite(values[f])):
            bad = parts[int(np.argmin(np.isfinite(values[f])))]
            raise UserError(f"{source}:{ln}: frame {f} contains '{bad}'; every value must be finite")
    return BvhClip(source=source, joints=joints, end_sites=end_sites, frame_time=frame_time, values=values)


def _is_float(s: str) -> bool:
    try:
        float(s)
        return True
    except ValueError:
        return False


def read_bvh(path) -> BvhClip:
    path = Path(path)
    if not path.is_file():
        raise UserError(f"{path}: BVH file not found")
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as err:
        raise UserError(f"{path}: not a readable text file ({err}); expected a BVH file") from None
    return parse_bvh(text, str(path))


# --- writing ----------------------------------------------------------------------------------------------

def _depth_first(parents: list[int]) -> list[int]:
    children = {j: [c for c, p in enumerate(parents) if p == j] for j in range(len(parents))}
    order, stack = [], [0]
    while stack:
        j = stack.pop()
        order.append(j)
        stack.extend(reversed(children[j]))
    return order


def _fmt(v: float) -> str:
    s = f"{v:.6f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def write_bvh(skeleton, rotations: np.ndarray, root: np.ndarray, fps: float) -> str:
    """BVH text of one motion: local rotations [T, J, 3, 3] + root [T, 3] (metres) on ``skeleton``."""
    T, J = rotations.shape[:2]
    order = _depth_first(list(skeleton.parents))
    children = {j: [c for c, p in enumerate(skeleton.parents) if p == j] for j in range(J)}
    sites = {j: [s for s in skeleton.end_sites if s["parent"] == j] for j in range(J)}
    rot_channels = " ".join(f"{a}rotation" for a in WRITE_ORDER)
    out = ["HIERARCHY"]

    def joint(j: int, depth: int):
        pad = "\t" * depth
        kind = "ROOT" if j == 0 else "JOINT"
        off = np.zeros(3) if j == 0 else skeleton.offsets[j]
        out.append(f"{pad}{kind} {skeleton.joint_names[j]}")
        out.append(f"{pad}{{")
        out.append(f"{pad}\tOFFSET {' '.join(_fmt(v) for v in off)}")
        chans = ("Xposition Yposition Zposition " if j == 0 else "") + rot_channels
        out.append(f"{pad}\tCHANNELS {6 if j == 0 else 3} {chans}")
        for c in children[j]:
            joint(c, depth + 1)
        leaf_sites = sites[j] or ([] if children[j] else [{"offset": [0.0, 0.0, 0.0]}])
        for s in leaf_sites:
            out.append(f"{pad}\tEnd Site")
            out.append(f"{pad}\t{{")
            out.append(f"{pad}\t\tOFFSET {' '.join(_fmt(float(v)) for v in s['offset'])}")
            out.append(f"{pad}\t}}")
        out.append(f"{pad}}}")

    joint(0, 0)
    euler = Rotation.from_matrix(np.asarray(rotations, dtype=np.float64)[:, order].reshape(-1, 3, 3))
    with warnings.catch_warnings():  # at gimbal lock scipy warns but still returns angles that compose to R
        warnings.simplefilter("ignore", UserWarning)
        angles = euler.as_euler(WRITE_ORDER, degrees=True).reshape(T, J * 3)  # uppercase: intrinsic, Rz·Ry·Rx
    frame = np.concatenate([np.asarray(root, dtype=np.float64), angles], axis=1)
    out += ["MOTION", f"Frames: {T}", f"Frame Time: {1.0 / fps:.8f}"]
    out += [" ".join(f"{v:.6f}" for v in row) for row in frame]
    return "\n".join(out) + "\n"
