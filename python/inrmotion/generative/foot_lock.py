"""Foot contacts and the foot-locking clean-up of a generated motion (joint positions, metres, Y up, floor y = 0).

**Contacts.** A foot is *planted* at frame t when its lowest foot point (toe/heel end sites, or the ankle/foot
joints of a skeleton without sites) is at most ``contact_height`` above the floor and the horizontal speed of
its foot points' centre (central difference) is at most ``contact_speed``; runs of planted frames shorter than
``min_contact_frames`` are dropped. The thresholds are measured on the embedded data (docs/evaluation.md).

**Ground.** First, every frame whose lowest point (any joint or end site) is below the floor is lifted as a
whole by that depth, so no body part goes through it (a roll's back, a crawl's knees); the decoder's dips are
what this removes, the real data's own (fitted mocap, up to 8 cm in rolls) are removed alike.

**Locking.** During each contact span the ankle's horizontal position is held at its mean over the span; the
correction fades out linearly over ``blend_frames`` frames on either side. Then every frame's ankle is lifted
as far as needed to keep the foot's lowest point on or above the floor. The knee follows by two-bone IK: the
hip stays, thigh and shin keep their lengths, and the knee bends in the plane the original knee bent in (an
unreachable target is pulled towards the hip until the leg is straight). The foot's points move rigidly with
the ankle, so the foot keeps its orientation.

The browser runs the same algorithm (web/src/kinematics/foot-lock.ts), pinned by tests/vectors/foot_lock.json.
Only positions change: the decoded rotations (and so BVH/glTF exports) stay the raw motion's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from inrmotion.data.skeleton import CONTACT_HEIGHT_M


@dataclass(frozen=True)
class FootLockConfig:
    contact_height: float = CONTACT_HEIGHT_M  # m above the floor
    contact_speed: float = 2.0  # m/s: the 95th percentile of the real data's foot speed within 5 cm of the floor
    min_contact_frames: int = 2
    blend_frames: int = 4
    reach: float = 0.999  # fraction of thigh + shin an IK target may be from the hip


@dataclass(frozen=True)
class Leg:
    hip: int
    knee: int
    ankle: int
    feet: tuple[int, ...]  # indices into points = joints ++ end sites: the foot points that touch the floor
    moved: tuple[int, ...]  # every point rigid with the ankle below it (foot points included)


def legs(skeleton) -> list[Leg]:
    """The skeleton's legs: the chain hip → knee → ankle above each side's foot points."""
    J = skeleton.num_joints
    sites, joints = skeleton.foot_sites()
    parents = list(skeleton.parents)
    point_parent = parents + [int(s["parent"]) for s in skeleton.end_sites]
    foot_points = [J + i for i in sites] if sites else list(joints)
    out = []
    for side in ("left", "right"):
        names = [n.lower() for n in skeleton.joint_names] + [str(s["name"]).lower() for s in skeleton.end_sites]
        feet = [p for p in foot_points if side in names[p]]
        if not feet:
            continue
        ankle = min((p if p < J else point_parent[p] for p in feet), key=lambda j: _depth(parents, j))
        knee = parents[ankle]
        hip = parents[knee] if knee >= 0 else -1
        if hip < 0:
            continue
        moved = tuple(p for p in range(len(point_parent)) if p != ankle and _below(point_parent, p, ankle))
        out.append(Leg(hip, knee, ankle, tuple(feet), (ankle, *moved)))
    return out


def _depth(parents, j: int) -> int:
    d = 0
    while parents[j] >= 0:
        j, d = parents[j], d + 1
    return d


def _below(point_parent, p: int, ancestor: int) -> bool:
    while p >= 0:
        p = point_parent[p]
        if p == ancestor:
            return True
    return False


def foot_contacts(points: np.ndarray, leg_list: list[Leg], fps: float, cfg: FootLockConfig = FootLockConfig()
                  ) -> np.ndarray:
    """points [T, P, 3] (joints ++ end sites) -> planted [T, legs] (bool)."""
    T = points.shape[0]
    out = np.zeros((T, len(leg_list)), bool)
    for k, leg in enumerate(leg_list):
        feet = points[:, list(leg.feet)]
        centre = feet.mean(axis=1)[:, [0, 2]]
        speed = np.zeros(T)
        if T > 1:
            d = np.empty((T, 2))
            d[1:-1] = (centre[2:] - centre[:-2]) / 2
            d[0], d[-1] = centre[1] - centre[0], centre[-1] - centre[-2]
            speed = np.linalg.norm(d, axis=1) * fps
        planted = (feet[..., 1].min(axis=1) <= cfg.contact_height) & (speed <= cfg.contact_speed)
        out[:, k] = _drop_short(planted, cfg.min_contact_frames)
    return out


def _drop_short(mask: np.ndarray, shortest: int) -> np.ndarray:
    out = mask.copy()
    for s, e in spans(mask):
        if e - s < shortest:
            out[s:e] = False
    return out


def spans(mask: np.ndarray) -> list[tuple[int, int]]:
    """[start, end) of every run of True."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1).tolist(), np.flatnonzero(edges == -1).tolist()))


def _pins(ankle: np.ndarray, foot: np.ndarray, planted: np.ndarray, blend: int):
    """One leg's pins: the ankle's horizontal correction [T, 2], and the foot points' offsets from the ankle
    [T, F, 3] to hold with their weight [T] (1 inside a span, fading out beside it, 0 elsewhere). A span holds
    the ankle at its mean position and the foot in its pose at the span's middle frame."""
    T = ankle.shape[0]
    offset, pose, weight = np.zeros((T, 2)), np.zeros_like(foot), np.zeros(T)
    for s, e in spans(planted):
        offset[s:e] = ankle[s:e, [0, 2]].mean(axis=0) - ankle[s:e, [0, 2]]
        pose[s:e], weight[s:e] = foot[(s + e - 1) // 2], 1.0
    inside = weight.copy()
    for s, e in spans(planted):
        for k in range(1, blend + 1):
            w = 1.0 - k / (blend + 1)
            for t, edge in ((s - k, s), (e - 1 + k, e - 1)):
                if 0 <= t < T and not inside[t] and w > weight[t]:
                    weight[t], offset[t], pose[t] = w, w * offset[edge], pose[edge]
    return offset, pose, weight


def _two_bone(hip, knee, ankle, target, reach: float):
    """Knee and ankle positions [T, 3] for ankle targets [T, 3]: lengths kept, knee in its original plane."""
    l1 = np.linalg.norm(knee - hip, axis=1)
    l2 = np.linalg.norm(ankle - knee, axis=1)
    to = target - hip
    d = np.linalg.norm(to, axis=1)
    far = np.maximum(d, 1e-9)
    d_ok = np.clip(d, np.abs(l1 - l2) + 1e-6, (l1 + l2) * reach)
    u = to / far[:, None]
    target = hip + u * d_ok[:, None]
    # the knee's original offset from the hip-ankle line gives the plane it bends in
    pole = knee - hip
    pole = pole - (pole * u).sum(1, keepdims=True) * u
    n = np.linalg.norm(pole, axis=1)
    straight = n < 1e-9
    if straight.any():  # a straight leg: bend it the way it points (any perpendicular is as good)
        alt = np.cross(u[straight], np.array([1.0, 0.0, 0.0]))
        pole[straight], n[straight] = alt, np.linalg.norm(alt, axis=1)
    pole = pole / n[:, None]
    a = (l1 ** 2 - l2 ** 2 + d_ok ** 2) / (2 * d_ok)
    h = np.sqrt(np.clip(l1 ** 2 - a ** 2, 0.0, None))
    return hip + u * a[:, None] + pole * h[:, None], target


def lock_feet(joints: np.ndarray, end_sites: np.ndarray, skeleton, fps: float,
              cfg: FootLockConfig = FootLockConfig()) -> dict:
    """joints [T, J, 3], end sites [T, E, 3] -> {"joints", "end_sites" (grounded and feet locked, float64),
    "planted" [T, legs]}."""
    J = joints.shape[1]
    points = np.concatenate([np.asarray(joints, np.float64), np.asarray(end_sites, np.float64)], axis=1)
    points[..., 1] += np.maximum(0.0, -points[..., 1].min(axis=1))[:, None]
    leg_list = legs(skeleton)
    planted = foot_contacts(points, leg_list, fps, cfg)
    out = points.copy()
    for k, leg in enumerate(leg_list):
        hip, knee, ankle = points[:, leg.hip], points[:, leg.knee], points[:, leg.ankle]
        moved = list(leg.moved[1:])
        rel = points[:, moved] - ankle[:, None]  # the foot's points from its ankle
        shift, pose, w = _pins(ankle, rel, planted[:, k], cfg.blend_frames)
        held = (1 - w)[:, None, None] * rel + w[:, None, None] * pose
        length = np.linalg.norm(rel, axis=-1, keepdims=True)
        held *= length / np.maximum(np.linalg.norm(held, axis=-1, keepdims=True), 1e-12)  # rigid lengths
        target = ankle.copy()
        target[:, [0, 2]] += shift
        heights = [target[:, 1] + held[:, moved.index(p), 1] if p in moved else target[:, 1] for p in leg.feet]
        lowest = np.min(heights, axis=0)
        target[:, 1] += np.maximum(0.0, -lowest)
        new_knee, new_ankle = _two_bone(hip, knee, ankle, target, cfg.reach)
        # frames with nothing to correct keep their leg as decoded (the IK would still straighten a leg
        # beyond its reach by a fraction of a millimetre)
        still = (target == ankle).all(axis=1) & (w == 0)
        new_knee[still], new_ankle[still], held[still] = knee[still], ankle[still], rel[still]
        out[:, leg.knee], out[:, leg.ankle] = new_knee, new_ankle
        out[:, moved] = new_ankle[:, None] + held
    return {"joints": out[:, :J], "end_sites": out[:, J:], "planted": planted}
