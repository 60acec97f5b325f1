"""Completion from a clip: the auto-decoder's own inference (docs/sampling.md, "Completion from a clip").

A few observed frames t ∈ [a, b) of a motion are given. With the decoder frozen, a sequence code β is fitted to
them as training's code pass fits a training sequence's code: β ~ N(μ, σ²) drawn by reparameterisation each
step, the training loss (train/losses.py: the same terms and weights, the KL of β to N(0, I) included), Adam at
the run's code learning rates with its cosine schedule and gradient clipping. The action code α is held at the
action's trained mean. Without an action, one β per action is fitted side by side (one batch) and the action
whose code explains the observed frames best (lowest loss at μ) wins. The whole motion is then the decoder at
t = 0 … length − 1 of compose(μ, α): any length, the observed frames included.

The time axis is the clip's own: its frame 0 is t = 0 and is put into the canonical frame of the training set
(train data: frame 0's root at x = z = 0, heading +Z); the result is moved back into the clip's frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from inrmotion.errors import UserError

DEFAULT_STEPS = 300


@dataclass
class Observed:
    """One motion on the run's skeleton at the run's fps, canonical (frame 0 at the origin facing +Z), and
    the observed frame range [start, end). ``yaw``/``shift``: the rigid move back into the clip's frame."""
    rotations: np.ndarray  # [T, J, 3, 3]
    root: np.ndarray  # [T, 3]
    start: int
    end: int
    source: str
    yaw: float = 0.0
    shift: np.ndarray | None = None


def parse_frames(text: str, available: int, source: str) -> tuple[int, int]:
    """``A:B`` (end exclusive, like a Python slice; ``:B`` starts at 0) -> (A, B), checked against the clip."""
    parts = str(text).split(":")
    try:
        if len(parts) != 2:
            raise ValueError
        a = int(parts[0]) if parts[0].strip() else 0
        b = int(parts[1]) if parts[1].strip() else available
    except ValueError:
        raise UserError(f"--frames {text}: expected START:END frame indices, end exclusive (e.g. 0:30)") from None
    if a < 0 or b <= a:
        raise UserError(f"--frames {text}: needs 0 <= START < END (e.g. 0:30)")
    if b - a < 2:
        raise UserError(f"--frames {text}: observe at least 2 frames (the velocity term needs a frame pair)")
    if b > available:
        raise UserError(f"--frames {text}: {source} has {available} frames (0:{available}); choose an end "
                        f"<= {available}")
    return a, b


def observed_from_dataset(dataset, index: int, frames: str) -> Observed:
    if not 0 <= index < len(dataset.sequences):
        raise UserError(f"--sequence {index}: the dataset has sequences 0..{len(dataset.sequences) - 1}")
    s = dataset.sequences[index]
    source = f"sequence {index} ({dataset.action_names[s.action]}, {s.source})"
    a, b = parse_frames(frames, s.length, source)
    return Observed(s.rotations.astype(np.float64), s.root.astype(np.float64), a, b, source)


def observed_from_bvh(path, skeleton, fps: float, frames: str) -> Observed:
    """A BVH clip on the run's skeleton (same joint names and parents, any joint order and unit), resampled to
    ``fps`` and canonicalised like the training set."""
    from inrmotion.data.augment import ClipSampler
    from inrmotion.data.bvh import read_bvh
    from inrmotion.data.bvh_dataset import detect_scale, rest_height
    from inrmotion.data.deepmimic import Clip
    from inrmotion.data.retarget import right_axis
    from inrmotion.data.transforms import DEEPMIMIC_RIGHT, canonicalise, heading_angle

    clip = read_bvh(path)
    names = [j.name for j in clip.joints]
    parent = {j.name: (clip.joints[j.parent].name if j.parent >= 0 else None) for j in clip.joints}
    want = {n: (skeleton.joint_names[p] if p >= 0 else None) for n, p in zip(skeleton.joint_names, skeleton.parents)}
    missing, extra = [n for n in want if n not in parent], [n for n in names if n not in want]
    wrong = [n for n in want if n in parent and parent[n] != want[n]]
    if missing or extra or wrong:
        detail = "; ".join(x for x in (
            f"missing joints {missing[:4]}" if missing else "", f"unknown joints {extra[:4]}" if extra else "",
            f"joint '{wrong[0]}' has parent '{parent[wrong[0]]}', the run's skeleton has '{want[wrong[0]]}'"
            if wrong else "") if x)
        raise UserError(f"{path}: not the run's skeleton ({detail}); the run's skeleton has {len(want)} joints "
                        f"{skeleton.joint_names[:4]}…; retarget the clip first, or write one on this skeleton "
                        "with `inrmotion generate --out clip.bvh`")
    order = [names.index(n) for n in skeleton.joint_names]
    _, scale = detect_scale(rest_height(clip))
    R, root = clip.local_rotations()[:, order], clip.root_positions() * scale
    same_rate = abs(clip.fps - fps) <= 1e-4 * fps  # a BVH's Frame Time has 6-8 decimals: 1/30 is not exact
    if not same_rate:
        times = np.arange(clip.num_frames) * clip.frame_time
        n = int(np.floor(times[-1] * fps + 1e-3)) + 1
        if n < 2:
            raise UserError(f"{path}: lasts {times[-1]:.3f} s, under 2 frames at {fps:g} fps; use a longer clip")
        R, root = ClipSampler(Clip(name=str(path), times=times, rotations=R, root=root, loop=False),
                              loop=False).sample(np.arange(n) / fps)
    n = R.shape[0]
    axis = right_axis(skeleton)
    axis = DEEPMIMIC_RIGHT if axis is None else axis
    yaw0 = float(heading_angle(R[0, 0], axis))
    shift = np.array([root[0, 0], 0.0, root[0, 2]])
    Rc, pc = canonicalise(R, root, right_axis=axis)
    resampled = "" if same_rate else f" (resampled from {clip.fps:g} to {fps:g} fps)"
    a, b = parse_frames(frames, n, f"{path}{resampled}")
    return Observed(Rc, pc, a, b, str(path), yaw=yaw0, shift=shift)


def _target_batch(obs: Observed, skeleton, rows: int) -> dict:
    """The observed frames as a training batch (train/batches.py's C-N layout: consecutive frames, every
    neighbouring pair a velocity pair), repeated over ``rows`` candidate codes."""
    from inrmotion.data.rotations import matrix_to_sixd
    from inrmotion.train.batches import fk_from_motion

    a, b = obs.start, obs.end
    six = matrix_to_sixd(obs.rotations[a:b]).reshape(b - a, -1)
    motion = torch.as_tensor(np.concatenate([obs.root[a:b], six], axis=1), dtype=torch.float32)[None]
    joints, glob = fk_from_motion(skeleton, motion, return_global=True)
    batch = {"t": torch.arange(a, b, dtype=torch.float32).expand(rows, -1),
             "mask": torch.ones(rows, b - a, dtype=torch.bool),
             "motion": motion.expand(rows, -1, -1), "joints": joints.expand(rows, -1, -1, -1),
             "pairs": torch.stack([torch.arange(b - a - 1), torch.arange(1, b - a)])}
    feet = skeleton.foot_points(joints, glob)
    if feet is not None:
        batch["feet"] = feet.expand(rows, -1, -1, -1)
    return batch


def _clip_rows(params: list[torch.Tensor], max_norm: float) -> None:
    """Gradient-norm clipping as the trainer's, per candidate row (rows are independent fits)."""
    norm = torch.sqrt(sum(p.grad.square().sum(-1) for p in params))
    factor = (max_norm / (norm + 1e-6)).clamp(max=1.0)[:, None]
    for p in params:
        p.grad.mul_(factor)


def _row_terms(terms_fn, pred: torch.Tensor, batch: dict, rows: int) -> list[dict]:
    out = []
    for r in range(rows):
        one = {k: (v if k == "pairs" else v[r:r + 1]) for k, v in batch.items()}
        out.append({k: float(v) for k, v in terms_fn(pred[r:r + 1], one).items()})
    return out


def fit_code(run, obs: Observed, actions: list[int], steps: int = DEFAULT_STEPS, seed: int = 0) -> dict:
    """Fit one β per candidate action to ``obs``'s observed frames (decoder frozen, eval mode). Returns the
    means, the per-candidate loss at the means and the winner."""
    from inrmotion.model import VariationalCodes
    from inrmotion.train.batches import PackedMotions
    from inrmotion.train.losses import reconstruction_terms, total_loss

    if steps < 1:
        raise UserError(f"--steps {steps}: use a positive number of optimisation steps")
    cfg, skeleton, decoder = run.config, run.dataset.skeleton, run.decoder.eval()
    rows = len(actions)
    root_scale = PackedMotions.from_dataset(run.dataset).root_scale()
    batch = _target_batch(obs, skeleton, rows)
    alpha = run.action_mu[torch.as_tensor(actions)]
    codes = VariationalCodes(rows, run.beta_dim, cfg.model.logvar_init)
    o = cfg.optim
    opt = torch.optim.Adam([{"params": [codes.mu], "lr": o.sequence_lr},
                            {"params": [codes.logvar], "lr": o.logvar_lr}])
    for g in opt.param_groups:
        g["initial_lr"] = g["lr"]
    generator = torch.Generator().manual_seed(int(seed))
    index = torch.arange(rows)

    def terms_fn(pred, b):
        return reconstruction_terms(pred, b, skeleton, cfg.loss, decoder.output, root_scale)

    decoder.requires_grad_(False)
    for step in range(steps):
        f = o.final_lr_fraction  # the trainer's cosine schedule, over the fit's steps
        factor = 1.0 if o.schedule == "constant" else f + (1 - f) * 0.5 * (1 + np.cos(np.pi * step / steps))
        for g in opt.param_groups:
            g["lr"] = g["initial_lr"] * factor
        code = run.compose(codes.sample(index, generator), alpha)
        terms = terms_fn(decoder(code, batch["t"]), batch)
        terms["kl_sequence"] = codes.kl(index).mean()
        # Each row's loss as if it were fitted alone: the batch means are over equal-sized rows, so rows × mean
        # is the sum of the per-row losses and a row's gradient does not depend on how many rows there are.
        loss = total_loss(terms, cfg.loss) * rows
        if not torch.isfinite(loss):
            raise UserError(f"completion diverged at step {step + 1} (loss {float(loss)}); try fewer --steps or "
                            "another --seed")
        opt.zero_grad(set_to_none=True)
        loss.backward()
        _clip_rows([codes.mu, codes.logvar], o.clip_norm)
        opt.step()
    with torch.no_grad():
        mu = codes.mu.detach().clone()
        pred = decoder(run.compose(mu, alpha), batch["t"])
        per_row = _row_terms(terms_fn, pred, batch, rows)
        kl = codes.kl(index)
    for r, k in zip(per_row, kl.tolist()):
        r["kl_sequence"] = k
    losses = [float(total_loss({k: torch.tensor(v) for k, v in r.items()}, cfg.loss)) for r in per_row]
    best = int(np.argmin(losses))
    return {"beta": mu, "alpha": alpha, "losses": losses, "best": best, "action": actions[best],
            "terms": per_row[best]}


def complete(run, obs: Observed, length: int, action: str | None = None, steps: int = DEFAULT_STEPS,
             seed: int = 0) -> dict:
    """Fit and decode ``length`` frames; returns generate()'s dict (arrays in the clip's frame) + metadata."""
    from inrmotion.data.transforms import apply_yaw

    if length < 1:
        raise UserError(f"--length {length}: use a positive number of frames")
    names = list(run.dataset.action_names)
    if action is None:
        actions = list(range(len(names)))
    elif action in names:
        actions = [names.index(action)]
    else:
        raise UserError(f"--action {action}: the run has no such action; choose one of {', '.join(names)} "
                        "(or leave --action out to let the fit choose)")
    fit = fit_code(run, obs, actions, steps, seed)
    b = fit["best"]
    code = run.compose(fit["beta"][b:b + 1], fit["alpha"][b:b + 1])
    out = run.decode(code, length)
    R, root = out["rotations"][0].numpy().astype(np.float64), out["root"][0].numpy().astype(np.float64)
    if obs.shift is not None:
        R, root = apply_yaw(R, root, obs.yaw, obs.shift)
    joints = run.dataset.skeleton.fk(R, root)
    ranked = sorted(zip(fit["losses"], actions))
    return {
        "joints": joints.astype(np.float32), "rotations": R.astype(np.float32), "root": root.astype(np.float32),
        "motion": out["motion"][0].numpy().astype(np.float32), "beta": fit["beta"][b].numpy(),
        "code": code[0].numpy(), "fps": float(run.dataset.fps),
        "metadata": {"run": str(run.path), "action": names[fit["action"]], "length": int(length),
                     "observed": [obs.start, obs.end], "source": obs.source, "steps": int(steps), "seed": int(seed),
                     "loss": fit["losses"][b], "terms": fit["terms"],
                     "ranking": [[names[a], round(v, 6)] for v, a in ranked[:5]],
                     "joint_names": list(run.dataset.skeleton.joint_names),
                     "parents": [int(p) for p in run.dataset.skeleton.parents]},
    }
