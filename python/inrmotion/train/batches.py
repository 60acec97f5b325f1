"""The training set as padded tensors, and the paper's temporal mini-batches.

R-N: N random distinct frames per sequence with their absolute indices (MLP). C-N: N consecutive frames
from a random start (Transformer); a sequence shorter than N is **masked** (``padding="mask"``, the CPU
presets): its crop is the whole sequence, the missing frames carry mask False, are left out of the loss and
are excluded as attention keys. ``padding="repeat_last"`` (the paper presets, the authors' code) instead
fills the crop to N frames with the last pose at time indices L..N−1, all of them real frames of the loss. A batch is only as wide as its longest crop, and ``length_buckets`` groups
sequences of similar length, so long crops (N up to the whole sequence) cost their real frames, not padding.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from inrmotion.data.rotations import matrix_to_sixd


@dataclass
class PackedMotions:
    motion: torch.Tensor  # [N, Lmax, 3 + 6J] physical target (root metres, 6D), zero past each length
    joints: torch.Tensor  # [N, Lmax, J, 3] global joint positions of the target (FK)
    lengths: torch.Tensor  # [N] int64
    labels: torch.Tensor  # [N] int64 action index
    feet: torch.Tensor | None = None  # [N, Lmax, F, 3] global foot points of the target (contact term)

    @property
    def count(self) -> int:
        return self.motion.shape[0]

    @classmethod
    def from_dataset(cls, dataset) -> "PackedMotions":
        seqs = dataset.sequences
        J = dataset.skeleton.num_joints
        lengths = np.array([s.length for s in seqs], dtype=np.int64)
        lmax = int(lengths.max())
        motion = np.zeros((len(seqs), lmax, 3 + 6 * J), dtype=np.float32)
        for i, s in enumerate(seqs):
            six = matrix_to_sixd(s.rotations.astype(np.float64)).reshape(s.length, 6 * J)
            motion[i, : s.length, :3] = s.root
            motion[i, : s.length, 3:] = six
        motion_t = torch.from_numpy(motion)
        real = torch.arange(lmax)[None, :] < torch.from_numpy(lengths)[:, None]
        # Padding (all-zero 6D) would give NaN through Gram-Schmidt: keep it exactly zero instead.
        joints, glob = fk_from_motion(dataset.skeleton, motion_t, return_global=True)
        joints = torch.where(real[..., None, None], joints, 0.0)
        feet = dataset.skeleton.foot_points(joints, glob)
        if feet is not None:
            feet = torch.where(real[..., None, None], feet, 0.0)
        return cls(motion_t, joints, torch.from_numpy(lengths), torch.as_tensor(dataset.labels()), feet)

    def frame_mask(self) -> torch.Tensor:
        return torch.arange(self.motion.shape[1]) < self.lengths[:, None]

    def root_scale(self) -> torch.Tensor:
        """The root loss's units in the standardised space: the real frames' root std per axis, >= 5 cm."""
        return self.motion[self.frame_mask()][:, :3].std(0).clamp_min(0.05)

    def statistics(self, min_scale: float = 1e-2, min_root_scale: float = 0.05) -> dict:
        """The decoder's output scaling (OutputScaling.set_statistics keywords).

        6D channels: mean and standard deviation over all real frames. Root channels: mean and spread as
        linear functions of the frame index t, fitted (weighted by the number of sequences reaching t) to
        the per-t mean and the per-t RMS deviation from it. Spreads are kept >= ``min_scale`` (6D) and
        >= ``min_root_scale`` metres (root: frame 0 is canonicalised to x = z = 0, and a tiny spread there
        would make the standardised loss weigh the first frames' centimetres like metres).
        """
        mask = self.frame_mask()
        frames = self.motion[mask].double()
        mean, scale = frames.mean(0), frames.std(0).clamp_min(min_scale)
        mean_slope, scale_slope = torch.zeros_like(mean), torch.zeros_like(mean)
        count = mask.sum(0).double()  # sequences reaching each t
        t = torch.arange(mask.shape[1], dtype=torch.float64)
        m = mask.double()
        for c in range(3):
            x = self.motion[..., c].double()
            per_t_mean = (x * m).sum(0) / count
            b0, b1 = _weighted_line(t, per_t_mean, count)
            resid = (x - (b0 + b1 * t)) * m
            per_t_spread = (resid.square().sum(0) / count).sqrt()
            s0, s1 = _weighted_line(t, per_t_spread, count)
            if s1 < 0:  # no growth: a constant spread
                s0, s1 = float((resid.square().sum() / m.sum()).sqrt()), 0.0
            mean[c], mean_slope[c] = b0, b1
            scale[c], scale_slope[c] = max(s0, min_root_scale), s1
        return {"mean": mean.float(), "scale": scale.float(), "mean_slope": mean_slope.float(),
                "scale_slope": scale_slope.float()}


def _weighted_line(t: torch.Tensor, y: torch.Tensor, w: torch.Tensor) -> tuple[float, float]:
    """Least-squares y ≈ b0 + b1·t with weights w."""
    sw = w.sum()
    tm, ym = (w * t).sum() / sw, (w * y).sum() / sw
    var = (w * (t - tm).square()).sum()
    b1 = float((w * (t - tm) * (y - ym)).sum() / var) if var > 0 else 0.0
    return float(ym - b1 * tm), b1


def fk_from_motion(skeleton, motion: torch.Tensor, with_root: bool = True, return_global: bool = False):
    """[..., 3 + 6J] -> global joint positions [..., J, 3] (root-relative if not ``with_root``); with
    ``return_global`` also the global rotations [..., J, 3, 3]."""
    from inrmotion.data.rotations import sixd_to_matrix

    J = skeleton.num_joints
    rot = sixd_to_matrix(motion[..., 3:].reshape(*motion.shape[:-1], J, 6))
    root = motion[..., :3] if with_root else torch.zeros_like(motion[..., :3])
    return skeleton.fk(rot, root, return_global=return_global)


def sample_random_frames(lengths: torch.Tensor, n: int, generator: torch.Generator) -> torch.Tensor:
    """R-N: [B, n] distinct frame indices per sequence, each < its length (sorted; requires length >= n)."""
    lmax = int(lengths.max())
    keys = torch.rand(len(lengths), lmax, generator=generator)
    keys = keys.masked_fill(torch.arange(lmax) >= lengths[:, None], 2.0)  # frames past the end never win
    idx = keys.topk(n, dim=1, largest=False).indices
    return idx.sort(dim=1).values


def length_buckets(lengths: torch.Tensor, size: int, generator: torch.Generator,
                   jitter: float = 8.0) -> list[torch.Tensor]:
    """Chunks of ``size`` sequence indices with similar lengths, in random order.

    Sorting by length plus a uniform jitter of ``jitter`` frames varies which sequences share a batch from
    epoch to epoch while keeping each batch's padding to a few frames.
    """
    keys = lengths.double() + torch.rand(len(lengths), generator=generator, dtype=torch.float64) * jitter
    chunks = keys.argsort().split(size)
    return [chunks[i] for i in torch.randperm(len(chunks), generator=generator)]


def sample_consecutive_frames(lengths: torch.Tensor, n: int, generator: torch.Generator, full: bool = False):
    """C-N: ([B, n'] indices, [B, n'] mask) with n' = min(n, longest length), or n with ``full``. Start
    uniform in [0, L - n]; shorter sequences start at 0, are masked past their end and index their last
    frame there."""
    if not full:
        n = min(n, int(lengths.max()))  # columns past every crop's end would be all padding
    room = (lengths - n + 1).clamp_min(1)
    start = (torch.rand(len(lengths), generator=generator) * room).long()
    idx = start[:, None] + torch.arange(n)
    mask = idx < lengths[:, None]
    return torch.minimum(idx, (lengths - 1)[:, None]), mask


def temporal_batch(packed: PackedMotions, index: torch.Tensor, temporal: str, n: int,
                   generator: torch.Generator, neighbours: bool = False, padding: str = "mask") -> dict:
    """Frames, targets and mask for the sequences ``index``.

    ``neighbours`` (for the velocity loss): R-N frames come with their successors, laid out t_0, t_0 + 1,
    t_1, t_1 + 1, … (2N columns; the N anchors are drawn below L − 1). "pairs" [2, P] holds the column
    indices (a, b) of every frame pair one frame apart: the interleaved pairs for R-N, neighbouring columns
    for C-N crops (a pair counts only where both frames are real). ``padding``: "mask" or "repeat_last" for
    C-N crops of sequences shorter than N (module docstring).
    """
    lengths = packed.lengths[index]
    times = None  # the frames' time indices where they are not the frame indices (repeat_last padding)
    if temporal == "random" and neighbours:
        anchors = sample_random_frames(lengths - 1, n, generator)
        frames = torch.stack([anchors, anchors + 1], dim=2).reshape(len(index), 2 * n)
        mask = torch.ones_like(frames, dtype=torch.bool)
        pairs = torch.stack([torch.arange(0, 2 * n, 2), torch.arange(1, 2 * n, 2)])
    elif temporal == "random":
        frames = sample_random_frames(lengths, n, generator)
        mask = torch.ones_like(frames, dtype=torch.bool)
    else:
        frames, mask = sample_consecutive_frames(lengths, n, generator, full=padding == "repeat_last")
        if padding == "repeat_last":
            # A short sequence starts at 0, so its padded columns are the frames L..N−1, holding the last pose
            times = torch.where(mask, frames, torch.arange(frames.shape[1]).expand_as(frames))
            mask = torch.ones_like(mask)
        if neighbours:
            pairs = torch.stack([torch.arange(frames.shape[1] - 1), torch.arange(1, frames.shape[1])])
    rows = index[:, None]
    batch = {
        "index": index,
        "t": (frames if times is None else times).to(torch.float32),
        "mask": mask,
        "motion": packed.motion[rows, frames],
        "joints": packed.joints[rows, frames],
    }
    if packed.feet is not None:
        batch["feet"] = packed.feet[rows, frames]
    if neighbours:
        batch["pairs"] = pairs
    return batch
