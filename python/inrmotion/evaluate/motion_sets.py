"""Real and generated motion sets: joint positions + foot points, with the labels and lengths they carry.

Generated sets follow ACTOR's protocol: one motion per real sequence, with that sequence's action and
length, so the generated set has the dataset's action frequencies and length distribution.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from inrmotion.errors import UserError


@dataclass
class MotionSet:
    joints: list[np.ndarray]  # per motion [T, J, 3] global positions (metres)
    points: list[np.ndarray]  # per motion [T, J + E, 3]: joints + end sites (penetration)
    feet: list[np.ndarray] | None  # per motion [T, F, 3] foot points (skating); None if the skeleton has none
    labels: np.ndarray  # [N]
    lengths: np.ndarray  # [N]
    # per motion [T, 3, 3] the root joint's (global = local) rotation: orientation measures (progress.py)
    root_rotations: list[np.ndarray] | None = None


def _assemble(skeleton, joints: np.ndarray, rotations: np.ndarray, root: np.ndarray):
    """Points and feet of one motion from local rotations/root (float64 FK for the end sites)."""
    P, G = skeleton.fk(rotations.astype(np.float64), root.astype(np.float64), return_global=True)
    E = skeleton.end_site_positions(P, G)
    site_idx, joint_idx = skeleton.foot_sites()
    feet = E[:, site_idx] if site_idx else (P[:, joint_idx] if joint_idx else None)
    return np.concatenate([joints, E], axis=1), feet


def real_motion_set(dataset) -> MotionSet:
    joints, points, feet, root_rot = [], [], [], []
    for s in dataset.sequences:
        root_rot.append(np.asarray(s.rotations[:, 0], np.float32))
        j = dataset.skeleton.fk(s.rotations.astype(np.float64), s.root.astype(np.float64))
        p, f = _assemble(dataset.skeleton, j, s.rotations, s.root)
        joints.append(j.astype(np.float32))
        points.append(p)
        feet.append(f)
    return MotionSet(joints, points, None if feet[0] is None else feet, dataset.labels(), dataset.lengths(),
                     root_rot)


def load_run_gmms(run_path, action_names: list[str], labels: np.ndarray) -> dict[int, object]:
    """The GMM file of every action that has training sequences; a missing one is a UserError."""
    from inrmotion.generative.fit import action_file_name
    from inrmotion.generative.gmm_json import read_gmm_file

    gmm_dir = Path(run_path) / "gmm"
    if not gmm_dir.is_dir():
        raise UserError(f"{run_path}: the run has no GMMs (no {gmm_dir} folder); fit them first with "
                        f"`inrmotion fit --run {run_path}`")
    gmms = {}
    for a in np.unique(labels):
        path = gmm_dir / action_file_name(action_names[int(a)])
        if not path.is_file():
            raise UserError(f"{path}: missing GMM for action '{action_names[int(a)]}', which has training "
                            f"sequences; re-run `inrmotion fit --run {run_path}`")
        gmms[int(a)] = read_gmm_file(path)
    return gmms


def check_gmms(gmms: dict, run) -> None:
    for g in gmms.values():
        if g.beta_dim != run.beta_dim or g.alpha_dim != run.alpha_dim or g.composition != run.composition:
            raise UserError(f"{g.source}: GMM has beta/alpha dims {g.beta_dim}/{g.alpha_dim} and composition "
                            f"'{g.composition}', the run has {run.beta_dim}/{run.alpha_dim} '{run.composition}'; "
                            f"re-run `inrmotion fit --run {run.path}`")


def sample_codes(gmms: dict, labels: np.ndarray, lengths: np.ndarray, seeds: np.ndarray):
    """One code per (label, length, seed) with the reference sampler (docs/sampling.md).
    Returns codes [N, C] float32 and the lengths actually used (clamped into the trained range)."""
    from inrmotion.generative.sampler import LengthClampedWarning, sample_code

    codes, used = [], []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LengthClampedWarning)  # counted by the caller via `used`
        for a, L, s in zip(labels, lengths, seeds):
            c = sample_code(gmms[int(a)], int(L), int(s) & 0xFFFFFFFF, warn=False)
            codes.append(c.code)
            used.append(c.length)
    return np.asarray(codes, dtype=np.float32), np.asarray(used, dtype=np.int64)


def generated_motion_set(run, gmms: dict, labels: np.ndarray, lengths: np.ndarray, seeds: np.ndarray,
                         batch: int = 128) -> MotionSet:
    """Sample and decode one motion per (label, length, seed). ``gmms`` None: an ACTOR run, whose codes are
    z ~ N(0, I) + b_a from the same seeds (inrmotion.generative.actor_prior) at the real lengths."""
    if gmms is None:
        from inrmotion.generative.actor_prior import actor_codes

        codes, used = actor_codes(run.action_mu.numpy(), labels, seeds), np.asarray(lengths, dtype=np.int64)
    else:
        codes, used = sample_codes(gmms, labels, lengths, seeds)
    return decoded_motion_set(run, codes, labels, used, batch)


def reconstructed_motion_set(run, batch: int = 128, lengths: np.ndarray | None = None) -> MotionSet:
    """The training sequences decoded from their code means (β μ_i with its action's α μ) at their own
    lengths: what the decoder achieves without the GMM, the upper bound for generated motions. ``lengths``:
    decode each at another length instead (novelty's calibration: a training code at a shorter length)."""
    labels = run.dataset.labels()
    lengths = run.dataset.lengths() if lengths is None else np.asarray(lengths, dtype=np.int64)
    codes = run.compose(run.sequence_mu, run.action_mu[torch.as_tensor(labels)]).numpy()
    return decoded_motion_set(run, codes, labels, lengths, batch)


def replay_motion_set(run, rng: np.random.Generator, batch: int = 128) -> MotionSet:
    """The copying reference: every training sequence decoded from one draw of its own posterior,
    β ~ N(μ_i, σ_i²), with its action's α μ, at its own length (no GMM)."""
    labels, lengths = run.dataset.labels(), run.dataset.lengths()
    mu, logvar = run.sequence_mu.double().numpy(), run.sequence_logvar.double().numpy()
    beta = mu + np.exp(0.5 * logvar) * rng.standard_normal(mu.shape)
    codes = run.compose(torch.as_tensor(beta, dtype=run.sequence_mu.dtype),
                        run.action_mu[torch.as_tensor(labels)]).numpy()
    return decoded_motion_set(run, codes, labels, lengths, batch)


def decoded_motion_set(run, codes: np.ndarray, labels: np.ndarray, lengths: np.ndarray,
                       batch: int = 128) -> MotionSet:
    """Decode codes [N, C] at lengths [N]; motions of equal length share a batch."""
    skeleton = run.dataset.skeleton
    n = len(labels)
    joints, points, feet, root_rot = [None] * n, [None] * n, [None] * n, [None] * n
    for L in np.unique(lengths):
        idx = np.flatnonzero(lengths == L)
        for s in range(0, idx.size, batch):
            chunk = idx[s:s + batch]
            with torch.no_grad():
                out = run.decode(torch.as_tensor(codes[chunk]), int(L))
            J = out["joints"].numpy()
            R = out["rotations"].numpy()
            root = out["root"].numpy()
            for k, i in enumerate(chunk):
                if not np.all(np.isfinite(J[k])):
                    raise UserError(f"{run.path}: the decoder produced NaN/Inf joints for action "
                                    f"{int(labels[i])}, length {int(L)}; the checkpoint is broken — retrain")
                joints[i] = J[k].astype(np.float32)
                root_rot[i] = R[k][:, 0].astype(np.float32)
                points[i], feet[i] = _assemble(skeleton, J[k].astype(np.float64), R[k], root[k])
    return MotionSet(joints, points, None if feet[0] is None else feet, np.asarray(labels), np.asarray(lengths),
                     root_rot)


def cleaned_motion_set(ms: MotionSet, skeleton, fps: float) -> MotionSet:
    """``ms`` after the foot-locking clean-up (generative/foot_lock.py); labels, lengths and root rotations
    are unchanged (the clean-up moves legs, not the pelvis)."""
    from inrmotion.generative.foot_lock import lock_feet

    J = skeleton.num_joints
    site_idx, joint_idx = skeleton.foot_sites()
    joints, points, feet = [], [], []
    for p in ms.points:
        out = lock_feet(p[:, :J], p[:, J:], skeleton, fps)
        q = np.concatenate([out["joints"], out["end_sites"]], axis=1)
        joints.append(out["joints"].astype(np.float32))
        points.append(q)
        feet.append(q[:, [J + i for i in site_idx]] if site_idx else q[:, joint_idx])
    return MotionSet(joints, points, None if ms.feet is None else feet, ms.labels, ms.lengths, ms.root_rotations)
