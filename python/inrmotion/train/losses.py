"""The paper's loss: MSE on 6D rotations + MSE on joint positions through FK + MSE on the root trajectory
+ KL of both codes to N(0, I) (summed over dimensions, averaged over the batch), and optionally (not in the
paper; weight 0 by default) an MSE on joint velocities between neighbouring frames and a foot-contact term."""

from __future__ import annotations

import torch

from inrmotion.data.skeleton import CONTACT_HEIGHT_M
from inrmotion.train.batches import fk_from_motion


def _masked_mean(err: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Mean of err [B, T, ...] over the real frames (mask [B, T]) and the trailing channels."""
    per_frame = err.reshape(*err.shape[:2], -1).mean(-1)
    m = mask.to(per_frame.dtype)
    return (per_frame * m).sum() / m.sum().clamp_min(1.0)


def reconstruction_terms(pred: torch.Tensor, batch: dict, skeleton, loss_cfg, scaling,
                         root_scale: torch.Tensor | None = None) -> dict:
    """Per-term losses (unweighted) for predicted motion [B, T, 3 + 6J] against the batch's targets.

    ``root_scale`` [3]: the training set's overall root std per axis (used by the standardised space).
    """
    target, mask = batch["motion"], batch["mask"]
    diff = pred - target
    rot, root = diff[..., 3:], diff[..., :3]
    if loss_cfg.space == "standardised":
        # 6D channels in z-scores. The root by its overall per-axis std, constant over t: dividing by the
        # decoder's time-dependent spread would make a late frame's metre as cheap as an early centimetre.
        rot = rot / scaling.scale[3:]
        if root_scale is not None:
            root = root / root_scale
    terms = {
        "rotation": _masked_mean(rot.square(), mask),
        "root": _masked_mean(root.square(), mask),
    }
    joints = None  # global joint positions of pred, computed once for the terms that need them
    contact = loss_cfg.contact > 0 and "feet" in batch
    if loss_cfg.joints > 0 or loss_cfg.velocity > 0 or contact:
        # FK's root translation moves every joint alike: global = root-relative + root
        relative, glob = fk_from_motion(skeleton, pred, with_root=False, return_global=True)
        joints = relative + pred[..., None, :3]
    if loss_cfg.joints > 0:
        if loss_cfg.joint_frame == "global":
            terms["joints"] = _masked_mean((joints - batch["joints"]).square(), mask)
        else:
            target_joints = batch["joints"] - target[..., None, :3]
            terms["joints"] = _masked_mean((relative - target_joints).square(), mask)
    if loss_cfg.velocity > 0:
        terms["velocity"] = _velocity_term(joints, batch)
    if contact:
        terms["contact"] = _contact_term(skeleton.foot_points(joints, glob), batch)
    return terms


def _velocity_term(joints: torch.Tensor, batch: dict) -> torch.Tensor:
    """MSE between predicted (``joints``, global) and real joint displacements from frame t to t + 1 (metres
    per frame), over the batch's frame pairs. An MLP decodes each frame independently, so errors that change
    from frame to frame (jitter, the evaluation's jerk) cost nothing in the per-frame terms; this prices them."""
    a, b = batch["pairs"]
    velocity = joints[:, b] - joints[:, a]
    target = batch["joints"][:, b] - batch["joints"][:, a]
    both = batch["mask"][:, a] & batch["mask"][:, b]
    return _masked_mean((velocity - target).square(), both)


def _contact_term(feet: torch.Tensor, batch: dict) -> torch.Tensor:
    """MSE between predicted and real horizontal (x, z) foot-point displacements from t to t + 1, over the
    frame pairs where the real point is in ground contact at both frames. The per-frame terms let a foot that
    should stand drift by its position error from frame to frame (the evaluation's foot skating); the velocity
    term prices it, but averaged over every joint. A pair without contact costs nothing."""
    a, b = batch["pairs"]
    real = batch["feet"]
    moved = (feet[:, b] - feet[:, a])[..., [0, 2]]
    target = (real[:, b] - real[:, a])[..., [0, 2]]
    standing = ((real[:, a, :, 1] <= CONTACT_HEIGHT_M) & (real[:, b, :, 1] <= CONTACT_HEIGHT_M)
                & (batch["mask"][:, a] & batch["mask"][:, b])[..., None])
    err = (moved - target).square().mean(-1)  # [B, P, F]
    w = standing.to(err.dtype)
    return (err * w).sum() / w.sum().clamp_min(1.0)


KL_TERMS = ("kl_sequence", "kl_action")


def total_loss(terms: dict, loss_cfg, frame_share: float = 1.0, sequence_share: float = 1.0) -> torch.Tensor:
    """Weighted sum of the terms. A chunk of a pass that accumulates gradients over the whole set passes its
    share of the pass's real frames (reconstruction terms are means over frames) and of its sequences (KL
    is a mean over sequences), so the summed chunks equal one loss over the whole set."""
    weights = {"rotation": loss_cfg.rotation, "root": loss_cfg.root, "joints": loss_cfg.joints,
               "velocity": loss_cfg.velocity, "contact": loss_cfg.contact, "kl_sequence": loss_cfg.kl, "kl_action": loss_cfg.kl}
    return sum(weights[k] * v * (sequence_share if k in KL_TERMS else frame_share) for k, v in terms.items())
