"""Rotation conversions, batched over any leading dims and differentiable (torch, via roma).

Conventions (docs/artifacts.md):
- 6D = the first two columns of R laid out row by row: ``R[..., :, :2].reshape(..., 6)``; back to a matrix
  by Gram-Schmidt on ``x.reshape(..., 3, 2)`` (Zhou et al. 2019).
- Quaternions here are **(w, x, y, z)** as in the DeepMimic clips; roma uses (x, y, z, w), so we convert.
- Axis-angle = rotation vector (axis * angle, radians).

Every function accepts a torch tensor (returns one, keeps the graph; computed by roma) or a numpy array /
list (returns a float64 numpy array). The numpy path of the hot conversions uses scipy's Rotation, which is
~10x faster than torch on the small arrays of the data builder; tests check both paths against each other.
"""

from __future__ import annotations

import functools

import numpy as np
import roma
import torch
from scipy.spatial.transform import Rotation


def _numpy_friendly(fn=None, *, numpy_impl=None):
    """Let a torch function take numpy input: ``numpy_impl`` if given, else torch in float64, back to numpy."""

    def deco(fn):
        @functools.wraps(fn)
        def wrapper(*args, **kwargs):
            if any(isinstance(a, torch.Tensor) for a in args):
                return fn(*args, **kwargs)
            nargs = [np.asarray(a, dtype=np.float64) for a in args]
            if numpy_impl is not None:
                return numpy_impl(*nargs, **kwargs)
            return fn(*[torch.as_tensor(a) for a in nargs], **kwargs).numpy()

        return wrapper

    return deco(fn) if fn is not None else deco


def _np_rotvec_to_matrix(v):
    return Rotation.from_rotvec(v.reshape(-1, 3)).as_matrix().reshape(*v.shape[:-1], 3, 3)


def _np_matrix_to_rotvec(R):
    return Rotation.from_matrix(R.reshape(-1, 3, 3)).as_rotvec().reshape(*R.shape[:-2], 3)


def _np_quat_to_matrix(q):
    xyzw = np.roll(q.reshape(-1, 4), -1, axis=-1)
    return Rotation.from_quat(xyzw).as_matrix().reshape(*q.shape[:-1], 3, 3)


def _np_matrix_to_quat(R):
    q = np.roll(Rotation.from_matrix(R.reshape(-1, 3, 3)).as_quat(), 1, axis=-1).reshape(*R.shape[:-2], 4)
    return np.where(q[..., :1] < 0, -q, q)


def _np_slerp(R0, R1, t):
    R0, R1 = np.broadcast_arrays(R0, R1)
    rel = _np_matrix_to_rotvec(np.swapaxes(R0, -1, -2) @ R1)
    return R0 @ _np_rotvec_to_matrix(rel * t[..., None])


@_numpy_friendly
def matrix_to_sixd(R):
    """[..., 3, 3] -> [..., 6]: the first two columns, row by row."""
    return R[..., :, :2].reshape(*R.shape[:-2], 6)


@_numpy_friendly
def sixd_to_matrix(x):
    """[..., 6] -> [..., 3, 3] by Gram-Schmidt; columns b1, b2, b1 x b2."""
    return roma.special_gramschmidt(x.reshape(*x.shape[:-1], 3, 2))


@_numpy_friendly(numpy_impl=_np_quat_to_matrix)
def quat_to_matrix(q):
    """Unit quaternion (w, x, y, z) [..., 4] -> [..., 3, 3]. Normalises first (clips store 6 digits)."""
    q = q / torch.linalg.norm(q, dim=-1, keepdim=True)
    return roma.unitquat_to_rotmat(roma.quat_wxyz_to_xyzw(q))


@_numpy_friendly(numpy_impl=_np_matrix_to_quat)
def matrix_to_quat(R):
    """[..., 3, 3] -> unit quaternion (w, x, y, z) with w >= 0."""
    q = roma.quat_xyzw_to_wxyz(roma.rotmat_to_unitquat(R))
    return torch.where(q[..., :1] < 0, -q, q)


@_numpy_friendly(numpy_impl=_np_rotvec_to_matrix)
def axis_angle_to_matrix(v):
    """Rotation vector [..., 3] -> [..., 3, 3]."""
    return roma.rotvec_to_rotmat(v)


@_numpy_friendly(numpy_impl=_np_matrix_to_rotvec)
def matrix_to_axis_angle(R):
    """[..., 3, 3] -> rotation vector [..., 3] (angle in [0, pi])."""
    return roma.rotmat_to_rotvec(R)


@_numpy_friendly
def quat_to_axis_angle(q):
    q = q / torch.linalg.norm(q, dim=-1, keepdim=True)
    return roma.unitquat_to_rotvec(roma.quat_wxyz_to_xyzw(q))


@_numpy_friendly
def axis_angle_to_quat(v):
    q = roma.quat_xyzw_to_wxyz(roma.rotvec_to_unitquat(v))
    return torch.where(q[..., :1] < 0, -q, q)


def _about_axis(angle, axis: int):
    if isinstance(angle, torch.Tensor):
        v = torch.zeros(*angle.shape, 3, dtype=angle.dtype, device=angle.device)
        v = v.index_copy(-1, torch.tensor([axis], device=angle.device), angle.unsqueeze(-1))
        return roma.rotvec_to_rotmat(v)
    angle = np.asarray(angle, dtype=np.float64)
    v = np.zeros((*angle.shape, 3))
    v[..., axis] = angle
    return _np_rotvec_to_matrix(v)


def rotation_about_z(angle):
    """Angle [...] (rad) -> [..., 3, 3]; the DeepMimic knees and elbows are 1-DoF joints about local z."""
    return _about_axis(angle, 2)


def rotation_about_y(angle):
    """Angle [...] (rad) -> [..., 3, 3]; rotations about the world's up axis (heading)."""
    return _about_axis(angle, 1)


@_numpy_friendly(numpy_impl=_np_slerp)
def matrix_slerp(R0, R1, t):
    """Element-wise geodesic interpolation R0 -> R1 at fraction t (broadcast against [...]).

    Uses R0 · exp(t · log(R0ᵀ R1)), i.e. quaternion slerp along the shortest arc, with one t per element
    (roma's own slerp takes the outer product of steps and batch).
    """
    rel = roma.rotmat_to_rotvec(R0.transpose(-1, -2) @ R1)
    return R0 @ roma.rotvec_to_rotmat(rel * t[..., None])


@_numpy_friendly
def quat_slerp(q0, q1, t):
    """Element-wise slerp of (w, x, y, z) quaternions along the shortest arc."""
    return matrix_to_quat(matrix_slerp(quat_to_matrix(q0), quat_to_matrix(q1), t))


@_numpy_friendly
def geodesic_angle(R0, R1):
    """Angle (rad) of the rotation between R0 and R1, [...]."""
    return roma.rotmat_geodesic_distance(R0, R1)


# A decoded 6D pair whose parallelogram |a1 × a2| falls below this fraction of the joint's median over the
# sequence is unreliable: the network averaged rotations it could not tell apart and the columns shrank
# towards zero, where Gram-Schmidt turns a small change into a flip of up to 180° between two frames.
SIXD_RELIABLE_FRACTION = 0.5


def sixd_reliability(x) -> np.ndarray:
    """[..., 6] -> [...]: |a1 × a2|, the area the two decoded columns span (1 for an exact rotation)."""
    a = np.asarray(x, np.float64).reshape(*np.shape(x)[:-1], 3, 2)
    return np.linalg.norm(np.cross(a[..., 0], a[..., 1]), axis=-1)


def repair_unreliable_rotations(sixd, rotations, fraction: float = SIXD_RELIABLE_FRACTION) -> np.ndarray:
    """Decoded 6D [T, J, 6] and their Gram-Schmidt matrices [T, J, 3, 3] -> matrices [T, J, 3, 3] (float64)
    in which every unreliable frame of a joint (``sixd_reliability`` below ``fraction`` × the joint's median)
    is the geodesic interpolation between the nearest reliable frames before and after it, or a copy of the
    nearest one at either end. A joint with no reliable frame is left as it is. The browser does the same
    (web/src/kinematics/sixd-repair.ts), pinned by tests/vectors/sixd_repair.json."""
    R = np.array(rotations, dtype=np.float64)
    conf = sixd_reliability(sixd)
    for j in range(R.shape[1]):
        ok = conf[:, j] >= fraction * np.median(conf[:, j])
        good = np.flatnonzero(ok)
        if good.size in (0, ok.size):
            continue
        for t in np.flatnonzero(~ok):
            after = np.searchsorted(good, t)
            if after == 0 or after == good.size:
                R[t, j] = R[good[min(after, good.size - 1)], j]
                continue
            g0, g1 = good[after - 1], good[after]
            R[t, j] = _np_slerp(R[g0, j], R[g1, j], np.asarray((t - g0) / (g1 - g0)))
    return R
