"""Joint-name families (CMU, Mixamo, Motion Builder style names) and retargeting onto the embedded humanoid.

Retargeting (``--retarget humanoid``, docs/dataset.md): each humanoid joint j takes the global rotation of
its source joint m(j), corrected by a constant rest-pose alignment A_j, so every humanoid bone points where
the source bone points on every frame:
  W   = the rotation taking the humanoid's body axes (forward +x, up +y, right +z) onto the source's
        (up +y; right = the rest-pose left→right hip axis; forward = up × right),
  A_j = Rmin(W·d_t → d_s) · W, with d_t / d_s the humanoid / source rest directions of the bone that j moves
        and Rmin the smallest rotation between two directions,
  G_t(j) = G_s(m(j)) · A_j,  R_t(j) = G_t(parent)ᵀ · G_t(j).
The root follows the source hips, scaled by the ratio of rest hip heights (leg lengths).
"""

from __future__ import annotations

import re

import numpy as np

from inrmotion.data.skeleton import Skeleton, deepmimic_skeleton
from inrmotion.errors import UserError

# Per family, the accepted names once the side is removed (lower case, letters and digits only), in order of
# preference: CMU's LeftArm is the upper arm and its LeftShoulder the clavicle, while Motion Builder style
# files (Boxing_Toes.bvh) call the upper arm LeftShoulder.
SIDE_FAMILIES = {
    "hip": ("upleg", "upperleg", "thigh", "hip", "femur"),
    "knee": ("leg", "lowerleg", "knee", "shin", "calf", "tibia"),
    "ankle": ("foot", "ankle"),
    "toe": ("toebase", "toes", "toe"),
    "shoulder": ("arm", "upperarm", "shoulder", "humerus"),
    "elbow": ("forearm", "lowerarm", "elbow"),
    "wrist": ("hand", "wrist"),
}
CENTRE_FAMILIES = {"root": ("hips", "hip", "pelvis", "root"), "neck": ("neck",), "head": ("head",)}


def split_side(name: str) -> tuple[str | None, str]:
    """('left' | 'right' | None, the rest normalised): LeftUpLeg, mixamorig:LeftArm, LHipJoint, thigh_L."""
    base = name.split(":")[-1]
    m = re.match(r"^(Left|Right|left|right|LEFT|RIGHT)[_\-. ]?(.*)$", base) or re.match(r"^([LR])(?=[A-Z_\-.])[_\-.]?(.*)$", base)
    side, rest = None, base
    if m:
        side, rest = ("left" if m.group(1)[0] in "lL" else "right"), m.group(2)
    else:
        m = re.match(r"^(.*?)[_\-. ](L|R|Left|Right|l|r)$", base)
        if m:
            side, rest = ("left" if m.group(2)[0] in "lL" else "right"), m.group(1)
    return side, re.sub(r"[^a-z0-9]", "", rest.lower())


def find_joint(names: list[str], family: str, side: str | None = None) -> int | None:
    keys = SIDE_FAMILIES[family] if side else CENTRE_FAMILIES[family]
    parsed = [split_side(n) for n in names]
    for key in keys:
        for j, (s, rest) in enumerate(parsed):
            if s == side and rest == key:
                return j
    return None


def mirror_by_name(names: list[str]) -> list[int]:
    """mirror[j]: the joint with j's name on the other side (j itself if none)."""
    parsed = [split_side(n) for n in names]
    out = []
    for j, (s, rest) in enumerate(parsed):
        other = {"left": "right", "right": "left"}.get(s)
        match = [k for k, (s2, r2) in enumerate(parsed) if other and s2 == other and r2 == rest]
        out.append(match[0] if match else j)
    return out


def right_axis(skeleton: Skeleton) -> np.ndarray | None:
    """The rest pose's left→right hip (else shoulder) direction, horizontal and normalised, or None."""
    X = skeleton.rest_positions()
    for family in ("hip", "shoulder"):
        left, right = find_joint(skeleton.joint_names, family, "left"), find_joint(skeleton.joint_names, family, "right")
        if left is not None and right is not None:
            d = X[right] - X[left]
            d[1] = 0.0
            if np.linalg.norm(d) > 1e-6:
                return d / np.linalg.norm(d)
    return None


def _rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation taking direction a onto direction b (Rodrigues)."""
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    v, c = np.cross(a, b), float(np.dot(a, b))
    if c < -1 + 1e-9:  # opposite: half a turn about any axis normal to a
        axis = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
        axis /= np.linalg.norm(axis)
        return 2 * np.outer(axis, axis) - np.eye(3)
    K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + K + K @ K / (1 + c)


def local_rotations(G: np.ndarray, parents: list[int]) -> np.ndarray:
    """Global rotations [T, J, 3, 3] → local ones: R_j = G_parentᵀ · G_j (the root keeps its global)."""
    R = G.copy()
    for j in range(1, len(parents)):
        R[:, j] = np.swapaxes(G[:, parents[j]], -1, -2) @ G[:, j]
    return R


def humanoid_mapping(names: list[str]) -> dict[str, int | None]:
    """Humanoid limb/root joint name → source joint index (None where not found), plus '<side>_toe'."""
    m: dict[str, int | None] = {"root": find_joint(names, "root")}
    if m["root"] is None:
        m["root"] = 0
    for side in ("left", "right"):
        for family in ("hip", "knee", "ankle", "toe", "shoulder", "elbow", "wrist"):
            m[f"{side}_{family}"] = find_joint(names, family, side)
    return m


def retarget_to_humanoid(src: Skeleton, rotations: np.ndarray, root: np.ndarray,
                         source: str) -> tuple[np.ndarray, np.ndarray]:
    """Source local rotations [T, Js, 3, 3] + root [T, 3] (metres) → humanoid rotations [T, 15, 3, 3], root."""
    names = src.joint_names
    tgt = deepmimic_skeleton()
    m = humanoid_mapping(names)
    head, neck = find_joint(names, "head"), find_joint(names, "neck")
    m["neck"] = src.parents[head] if head is not None else neck  # the joint that turns the head
    m["chest"] = src.parents[neck] if neck is not None and src.parents[neck] >= 0 else None
    missing = [n for n in tgt.joint_names if m.get(n) is None]
    if missing:
        raise UserError(f"{source}: --retarget humanoid found no joint for {', '.join(missing)} among "
                        f"{', '.join(names)}; expected Hips/Spine/Neck/Left*/Right* names (CMU, Mixamo)")
    Xs, Xt = src.rest_positions(), tgt.rest_positions()
    rs = right_axis(src)
    if rs is None:
        raise UserError(f"{source}: --retarget humanoid: the left and right hips coincide at rest, so the body's "
                        "right side is unknown")
    up = np.array([0.0, 1.0, 0.0])
    fs = np.cross(up, rs)
    W = np.stack([fs, up, rs], axis=1) @ np.stack([[1.0, 0, 0], up, [0, 0, 1.0]], axis=1).T

    def site(name):
        return next(np.asarray(s["offset"]) for s in tgt.end_sites if s["name"] == name)

    # The bone each humanoid joint turns: (humanoid direction, source direction), both at rest
    ti = tgt.index
    bones = {"root": (Xt[ti("chest")] - Xt[ti("root")], Xs[m["chest"]] - Xs[m["root"]]),
             "chest": (Xt[ti("neck")] - Xt[ti("chest")], Xs[m["neck"]] - Xs[m["chest"]])}
    if head is not None:
        bones["neck"] = (site("head"), Xs[head] - Xs[m["neck"]])
    for side in ("left", "right"):
        for a, b in (("hip", "knee"), ("knee", "ankle"), ("shoulder", "elbow"), ("elbow", "wrist")):
            bones[f"{side}_{a}"] = (Xt[ti(f"{side}_{b}")] - Xt[ti(f"{side}_{a}")], Xs[m[f"{side}_{b}"]] - Xs[m[f"{side}_{a}"]])
        if m[f"{side}_toe"] is not None:
            bones[f"{side}_ankle"] = (site(f"{side}_toe"), Xs[m[f"{side}_toe"]] - Xs[m[f"{side}_ankle"]])
    A = np.tile(W, (tgt.num_joints, 1, 1))
    for name, (dt, ds) in bones.items():
        if np.linalg.norm(dt) > 1e-9 and np.linalg.norm(ds) > 1e-9:
            A[ti(name)] = _rotation_between(W @ dt, ds) @ W
    P, G = src.fk(rotations, root, return_global=True)
    idx = [m[n] for n in tgt.joint_names]
    Gt = G[:, idx] @ A  # [T, 15, 3, 3]
    Rt = local_rotations(Gt, tgt.parents)
    hs = Xs[m["root"], 1] - Xs[m["left_ankle"], 1]
    ht = Xt[ti("root"), 1] - Xt[ti("left_ankle"), 1]
    return Rt, P[:, m["root"]] * (ht / hs)


# Joint positions → humanoid (used for the dm_control CMU fits, which carry body positions, not a BVH tree)
POSITION_JOINTS = ("root", "chest", "neck", "head", "left_hip", "left_knee", "left_ankle", "left_toe",
                   "right_hip", "right_knee", "right_ankle", "right_toe", "left_shoulder", "left_elbow",
                   "left_wrist", "right_shoulder", "right_elbow", "right_wrist")
_HINGE_FULL_DEG = 20.0  # from this bend on, a knee's or elbow's hinge axis is read from its own two bones


def _frame(primary: np.ndarray, secondary: np.ndarray) -> np.ndarray:
    """Orthonormal frames [..., 3, 3], columns (primary, secondary ⟂ primary, primary × secondary)."""
    e1 = primary / np.linalg.norm(primary, axis=-1, keepdims=True)
    s = secondary - (secondary * e1).sum(-1, keepdims=True) * e1
    e2 = s / np.linalg.norm(s, axis=-1, keepdims=True)
    return np.stack([e1, e2, np.cross(e1, e2)], axis=-1)


def _hinge_axis(upper: np.ndarray, lower: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Per frame, the hinge axis of a two-bone limb: the normal of the limb's plane when it bends at least
    _HINGE_FULL_DEG, sign matched to ``reference`` (the body's right axis), faded into ``reference`` as the
    limb straightens and the plane stops being defined."""
    u = upper / np.linalg.norm(upper, axis=-1, keepdims=True)
    w = lower / np.linalg.norm(lower, axis=-1, keepdims=True)
    n = np.cross(u, w)
    sin_bend = np.linalg.norm(n, axis=-1, keepdims=True)
    n = n / np.maximum(sin_bend, 1e-9)
    n = np.where((n * reference).sum(-1, keepdims=True) < 0, -n, n)
    weight = np.clip(sin_bend / np.sin(np.deg2rad(_HINGE_FULL_DEG)), 0.0, 1.0)
    weight = weight * weight * (3 - 2 * weight)
    return weight * n + (1 - weight) * reference


def positions_to_humanoid(P: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Joint positions (name → [T, 3], metres, Y up; names POSITION_JOINTS) → humanoid local rotations
    [T, 15, 3, 3] and root [T, 3].

    Every humanoid bone takes its source bone's direction: G_j = F(world bone, world secondary) ·
    F(rest bone, rest secondary)ᵀ with F an orthonormal frame. The secondary axis fixes the twist about the
    bone: the left→right hip axis for the pelvis, the shoulder axis for the chest, and for the limbs the
    hinge axis of the knee or elbow below (so the humanoid's knees and elbows, hinges about their z axis in
    DeepMimic, stay hinges). The wrists keep the identity (fixed joints in the humanoid). The root follows
    the midpoint of the source hips, scaled by the ratio of leg lengths (thigh + shin).
    """
    tgt = deepmimic_skeleton()
    X = tgt.rest_positions()
    ti = tgt.index
    site = {s["name"]: X[s["parent"]] + np.asarray(s["offset"]) for s in tgt.end_sites}
    rest = {**{n: X[ti(n)] for n in tgt.joint_names}, **site}
    T = len(P["root"])
    G = np.tile(np.eye(3), (T, tgt.num_joints, 1, 1))
    z = np.array([0.0, 0.0, 1.0])  # the humanoid's right axis in every rest frame, and its hinges' axis

    def align(joint: str, child: str, sec_world: np.ndarray, sec_rest: np.ndarray, rest_child=None):
        rest_bone = (rest[rest_child or child] - rest[joint])
        G[:, ti(joint)] = _frame(P[child] - P[joint], sec_world) @ _frame(rest_bone, sec_rest).T

    hips = P["right_hip"] - P["left_hip"]
    align("root", "chest", hips, rest["right_hip"] - rest["left_hip"])
    align("chest", "neck", P["right_shoulder"] - P["left_shoulder"], rest["right_shoulder"] - rest["left_shoulder"])
    chest_right = G[:, ti("chest")] @ z
    align("neck", "head", chest_right, z, rest_child="head")
    pelvis_right = G[:, ti("root")] @ z
    for side in ("left", "right"):
        for a, b, c, ref in (("hip", "knee", "ankle", pelvis_right), ("shoulder", "elbow", "wrist", chest_right)):
            upper, lower = P[f"{side}_{b}"] - P[f"{side}_{a}"], P[f"{side}_{c}"] - P[f"{side}_{b}"]
            axis = _hinge_axis(upper, lower, ref)
            align(f"{side}_{a}", f"{side}_{b}", axis, z)
            align(f"{side}_{b}", f"{side}_{c}", axis, z)
        knee_axis = G[:, ti(f"{side}_knee")] @ z
        align(f"{side}_ankle", f"{side}_toe", knee_axis, z, rest_child=f"{side}_toe")
        G[:, ti(f"{side}_wrist")] = G[:, ti(f"{side}_elbow")]
    R = local_rotations(G, tgt.parents)
    # The humanoid's root sits between its hips; legs (thigh + shin) set the scale
    leg_src = np.median(sum(np.linalg.norm(P[f"{s}_{b}"] - P[f"{s}_{a}"], axis=-1)
                            for s in ("left", "right") for a, b in (("hip", "knee"), ("knee", "ankle"))) / 2)
    leg_tgt = X[ti("root"), 1] - X[ti("left_ankle"), 1]
    return R, 0.5 * (P["left_hip"] + P["right_hip"]) * (leg_tgt / leg_src)
