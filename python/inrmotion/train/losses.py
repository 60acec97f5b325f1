"""The paper's loss: MSE on 6D rotations + MSE on joint positions through FK + MSE on the root trajectory
+ KL of both codes to N(0, I) (summed over dimensions, averaged over the batch)."""

from __future__ import annotations

import torch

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
    if loss_cfg.joints > 0:
        if loss_cfg.joint_frame == "global":
            joints, target_joints = fk_from_motion(skeleton, pred), batch["joints"]
        else:
            joints = fk_from_motion(skeleton, pred, with_root=False)
            target_joints = batch["joints"] - target[..., None, :3]
        terms["joints"] = _masked_mean((joints - target_joints).square(), mask)
    return terms


KL_TERMS = ("kl_sequence", "kl_action")


def total_loss(terms: dict, loss_cfg, frame_share: float = 1.0, sequence_share: float = 1.0) -> torch.Tensor:
    """Weighted sum of the terms. A chunk of a pass that accumulates gradients over the whole set passes its
    share of the pass's real frames (reconstruction terms are means over frames) and of its sequences (KL
    is a mean over sequences), so the summed chunks equal one loss over the whole set."""
    weights = {"rotation": loss_cfg.rotation, "root": loss_cfg.root, "joints": loss_cfg.joints,
               "kl_sequence": loss_cfg.kl, "kl_action": loss_cfg.kl}
    return sum(weights[k] * v * (sequence_share if k in KL_TERMS else frame_share) for k, v in terms.items())
