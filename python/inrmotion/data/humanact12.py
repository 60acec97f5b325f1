"""HumanAct12 loader for ACTOR's ``humanact12poses.pkl`` (the user supplies the file).

The file is a (joblib) pickle of a dict: ``poses`` list of [T, 72] SMPL axis-angle (joint 0 = global
orientation), ``joints3D`` list of [T, 24, 3], ``y`` list of labels 0..11. The rest offsets are not in the
file: we estimate each bone's offset in its parent's frame by least squares over every frame of every
sequence (d = G_parent · o, with G orthonormal the solution is the mean of G_parentᵀ · d), then check that
FK(poses, offsets) reproduces joints3D and record the error in the provenance. Root = joints3D[:, 0].
joints3D are metres, Y-up (SMPL's own frame) or Z-up (detected from the pelvis -> head direction and rotated
to Y-up); each sequence is put on the ground (lowest joint at y = 0) and canonicalised like the embedded set.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from inrmotion.data import rotations as rot
from inrmotion.data.dataset import MotionDataset, MotionSequence
from inrmotion.data.transforms import canonicalise
from inrmotion.data.skeleton import SMPL_JOINTS, SMPL_PARENTS, Skeleton, smpl_mirror
from inrmotion.errors import UserError

ACTION_NAMES = ["warm_up", "walk", "run", "jump", "drink", "lift_dumbbell", "sit", "eat",
                "turn_steering_wheel", "phone", "boxing", "throw"]
FPS = 20.0  # HumanAct12 as used by Action2Motion/ACTOR
SMPL_RIGHT = np.array([-1.0, 0.0, 0.0])  # SMPL faces +Z with Y up: its left hip sits at +x
NUM_JOINTS = 24
# A fit this far off means the poses and joints3D do not describe the same motion (wrong file/order).
MAX_MEAN_FK_ERROR_M = 0.10


def _read(path: Path) -> dict:
    if not path.is_file():
        raise UserError(f"{path}: file not found; download ACTOR's humanact12poses.pkl and pass it with --path")
    with open(path, "rb") as f:
        head = f.read(64)
    # A pickle (protocol >= 2) starts with PROTO (0x80), a compressed joblib file with its codec's magic bytes;
    # text is neither, and unpickling it fails with a meaningless KeyError: name what it is instead.
    if not head or all(32 <= c < 127 or c in (9, 10, 13) for c in head):
        kind = "empty" if not head else "JSON text" if head.lstrip()[:1] in (b"{", b"[") else "a text file"
        raise UserError(f"{path}: is {kind}, not a Python pickle; expected ACTOR's humanact12poses.pkl "
                        "(a joblib/pickle dict of poses, joints3D and y)")
    try:
        import joblib

        data = joblib.load(path)
    except Exception as err:  # pickle raises many types on a corrupt file
        raise UserError(f"{path}: not a readable pickle ({type(err).__name__}: {err}); "
                        "expected ACTOR's humanact12poses.pkl") from None
    if not isinstance(data, dict):
        raise UserError(f"{path}: expected a dict with keys poses, joints3D, y; got {type(data).__name__}")
    for key in ("poses", "joints3D", "y"):
        if key not in data:
            raise UserError(f"{path}: missing key '{key}' (expected poses, joints3D, y as in ACTOR's file)")
    n = len(data["poses"])
    for key in ("joints3D", "y"):
        if len(data[key]) != n:
            raise UserError(f"{path}: field '{key}' has {len(data[key])} entries but 'poses' has {n}")
    if n == 0:
        raise UserError(f"{path}: field 'poses' is empty; the file holds no sequences")
    return data


def _check_sequence(path: Path, i: int, poses, joints, label) -> tuple[np.ndarray, np.ndarray, int]:
    tag = f"{path}: sequence {i}"
    try:
        poses = np.asarray(poses, dtype=np.float64)
        joints = np.asarray(joints, dtype=np.float64)
    except (TypeError, ValueError):
        raise UserError(f"{tag}: fields 'poses'/'joints3D' are not numeric arrays") from None
    if poses.ndim != 2 or poses.shape[1] != 3 * NUM_JOINTS:
        raise UserError(f"{tag}: field 'poses' has shape {poses.shape}, expected [T, 72] (24 SMPL joints × 3)")
    if joints.ndim != 3 or joints.shape[1:] != (NUM_JOINTS, 3):
        raise UserError(f"{tag}: field 'joints3D' has shape {joints.shape}, expected [T, 24, 3]")
    if joints.shape[0] != poses.shape[0]:
        raise UserError(f"{tag}: 'poses' has {poses.shape[0]} frames but 'joints3D' has {joints.shape[0]}")
    if poses.shape[0] < 2:
        raise UserError(f"{tag}: has {poses.shape[0]} frame(s); a motion needs at least 2")
    if not (np.all(np.isfinite(poses)) and np.all(np.isfinite(joints))):
        raise UserError(f"{tag}: 'poses' or 'joints3D' contains NaN or Inf")
    try:
        label = int(np.asarray(label).reshape(()))
    except (TypeError, ValueError):
        raise UserError(f"{tag}: field 'y' is {label!r}, expected an integer label 0..11") from None
    if not 0 <= label < len(ACTION_NAMES):
        raise UserError(f"{tag}: field 'y' = {label} is out of range 0..{len(ACTION_NAMES) - 1}")
    return poses, joints, label


# Rotations taking a source's up axis onto +Y (right-handed, so SMPL's left stays left)
UP_TO_Y = {
    "+y": np.eye(3),
    "+z": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]),  # -90° about x: z -> y, y -> -z
    "-y": np.diag([1.0, -1.0, -1.0]),  # 180° about x
}
HEAD, PELVIS = 15, 0


def detect_up_axis(path: Path, joints: list[np.ndarray]) -> str:
    """The world axis the body's pelvis -> head direction points along, averaged over every frame: HumanAct12
    copies are Y-up (SMPL's frame) or Z-up (re-exported for Blender and mocap tools)."""
    spine = np.concatenate([P[:, HEAD] - P[:, PELVIS] for P in joints]).mean(axis=0)
    if float(np.linalg.norm(spine)) < 0.05:  # no up axis to find: a body needs its head away from its pelvis
        extent = float(max(np.ptp(P.reshape(-1, 3), axis=0).max() for P in joints))
        raise UserError(f"{path}: field 'joints3D' has head and pelvis {float(np.linalg.norm(spine)):.3f} m apart "
                        f"on average (all joints span {extent:.3f} m)"
                        + ("; the joints are all zero" if extent == 0 else "")
                        + "; expected SMPL-24 joint positions in metres, as in ACTOR's humanact12poses.pkl")
    axis = int(np.argmax(np.abs(spine)))
    up = f"{'+' if spine[axis] > 0 else '-'}{'xyz'[axis]}"
    if up not in UP_TO_Y:
        raise UserError(f"{path}: field 'joints3D' has its pelvis->head direction along {up} "
                        f"(mean {np.round(spine, 3).tolist()} m); supported up axes are {sorted(UP_TO_Y)}: "
                        "rotate the file's poses and joints3D so the body stands along +Y or +Z")
    return up


def estimate_offsets(rotations: list[np.ndarray], joints: list[np.ndarray], parents=SMPL_PARENTS) -> np.ndarray:
    """Least-squares rest offsets [J, 3] (parent frame) from local rotations [T, J, 3, 3] and positions."""
    probe = Skeleton(joint_names=[str(j) for j in range(len(parents))], parents=list(parents),
                     offsets=np.zeros((len(parents), 3)), mirror=list(range(len(parents))))
    total = np.zeros((len(parents), 3))
    count = 0
    for R, P in zip(rotations, joints):
        _, G = probe.fk(R, P[:, 0], return_global=True)
        for j in range(1, len(parents)):
            p = parents[j]
            d = P[:, j] - P[:, p]
            total[j] += np.einsum("tji,tj->i", G[:, p], d)  # Σ G_pᵀ d
        count += R.shape[0]
    return total / count


def load_humanact12(path) -> MotionDataset:
    path = Path(path)
    data = _read(path)
    rotations, joints, labels = [], [], []
    for i, (poses, j3d, y) in enumerate(zip(data["poses"], data["joints3D"], data["y"])):
        poses, j3d, y = _check_sequence(path, i, poses, j3d, y)
        rotations.append(rot.axis_angle_to_matrix(poses.reshape(-1, NUM_JOINTS, 3)))
        joints.append(j3d)
        labels.append(y)
    missing = [ACTION_NAMES[a] for a in range(len(ACTION_NAMES)) if a not in labels]
    if missing:
        raise UserError(f"{path}: field 'y' has no sequence of class(es) {missing}; every one of HumanAct12's "
                        f"{len(ACTION_NAMES)} classes needs one (each class's action code is learnt and its GMM "
                        "fitted from its own sequences, and the labels 0..11 are the published recognizer's); use "
                        "the whole humanact12poses.pkl, or put other data in a BVH folder (--dataset bvh), whose "
                        "classes are its sub-folders")
    offsets = estimate_offsets(rotations, joints)
    skeleton = Skeleton(joint_names=list(SMPL_JOINTS), parents=list(SMPL_PARENTS), offsets=offsets,
                        mirror=smpl_mirror(), lateral_axis=0,
                        end_sites=[])
    errors = [np.linalg.norm(skeleton.fk(R, P[:, 0]) - P, axis=-1) for R, P in zip(rotations, joints)]
    mean_err = float(np.mean(np.concatenate([e.ravel() for e in errors])))
    max_err = float(max(e.max() for e in errors))
    if mean_err > MAX_MEAN_FK_ERROR_M:
        raise UserError(f"{path}: FK of 'poses' with the estimated offsets misses 'joints3D' by {mean_err:.3f} m "
                        "on average; the two fields do not describe the same motions")
    up = detect_up_axis(path, joints)
    to_y_up = UP_TO_Y[up]
    sequences = []
    for i, (R, P, y) in enumerate(zip(rotations, joints, labels)):
        R, P = R.copy(), P @ to_y_up.T  # world rotation: offsets (parent frames) are unchanged
        R[:, 0] = to_y_up @ R[:, 0]
        P[..., 1] -= P[..., 1].min()  # the lowest joint of the sequence touches the ground plane y = 0
        Rc, pc = canonicalise(R, P[:, 0], right_axis=SMPL_RIGHT)
        sequences.append(MotionSequence(rotations=Rc.astype(np.float32), root=pc.astype(np.float32),
                                        action=y, source=f"humanact12[{i}]"))
    provenance = {
        "source": f"HumanAct12 (Guo et al. 2020) via ACTOR's humanact12poses.pkl: {path}",
        "offsets": "estimated by least squares from joints3D and poses",
        "up_axis": up,
        "ground": "each sequence shifted so its lowest joint touches y = 0",
        "fk_mean_error_m": round(mean_err, 6),
        "fk_max_error_m": round(max_err, 6),
        "fps": FPS,
        "file_sha256": hashlib.sha256(Path(path).read_bytes()).hexdigest(),
    }
    ds = MotionDataset(sequences=sequences, action_names=list(ACTION_NAMES), fps=FPS, skeleton=skeleton,
                       name="humanact12", provenance=provenance)
    return ds.validate(str(path))
