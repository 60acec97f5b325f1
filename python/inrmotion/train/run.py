"""Loading a finished (or checkpointed) run folder for the later stages: fit, export, evaluate."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from inrmotion.data.rotations import repair_unreliable_rotations, sixd_to_matrix
from inrmotion.errors import UserError
from inrmotion.model import compose as _compose
from inrmotion.train.artifact import load_trained_state, state_file
from inrmotion.train.config import TrainConfig
from inrmotion.train.model_state import RunModel


@dataclass
class TrainedRun:
    path: Path
    config: TrainConfig
    dataset: object  # inrmotion.data.MotionDataset the run was trained on
    decoder: torch.nn.Module  # eval mode, CPU
    sequence_mu: torch.Tensor  # [N, Dβ]
    sequence_logvar: torch.Tensor
    action_mu: torch.Tensor  # [A, Dα]
    action_logvar: torch.Tensor
    composition: str
    epoch: int
    summary: dict = field(default_factory=dict)

    @property
    def beta_dim(self) -> int:
        return self.sequence_mu.shape[1]

    @property
    def alpha_dim(self) -> int:
        return self.action_mu.shape[1]

    @property
    def code_dim(self) -> int:
        return self.decoder.code_dim

    def compose(self, beta: torch.Tensor, alpha: torch.Tensor) -> torch.Tensor:
        return _compose(torch.as_tensor(beta, dtype=torch.float32), torch.as_tensor(alpha, dtype=torch.float32),
                        self.composition)

    @torch.no_grad()
    def decode(self, code: torch.Tensor, length: int, repair: bool = True) -> dict:
        """Motion codes [B, C] -> frames t = 0..length-1: motion [B, T, 3+6J] (as decoded), root [B, T, 3],
        rotations [B, T, J, 3, 3] (local), joints [B, T, J, 3] (global, metres).

        ``repair``: unreliable 6D frames (columns shrunk towards zero) take the rotation interpolated between
        their reliable neighbours (``repair_unreliable_rotations``), as the browser does; False gives the
        plain Gram-Schmidt rotations."""
        code = torch.as_tensor(code, dtype=torch.float32)
        if code.dim() == 1:
            code = code[None]
        t = torch.arange(int(length), dtype=torch.float32)
        motion = self.decoder(code, t)
        J = self.dataset.skeleton.num_joints
        sixd = motion[..., 3:].reshape(*motion.shape[:2], J, 6)
        rotations = sixd_to_matrix(sixd)
        if repair:
            rotations = torch.as_tensor(np.stack([repair_unreliable_rotations(x, r) for x, r in
                                                  zip(sixd.double().numpy(), rotations.double().numpy())]),
                                        dtype=rotations.dtype)
        root = motion[..., :3]
        return {"motion": motion, "root": root, "rotations": rotations,
                "joints": self.dataset.skeleton.fk(rotations, root)}


def load_run(path) -> TrainedRun:
    """Read ``runs/NAME`` (config.json + checkpoint.pt, or a packed folder's model.pt); rebuilds the dataset it was trained on and checks
    its fingerprint, so codes and sequences line up."""
    from inrmotion.train.datasets import load_training_dataset

    path = Path(path)
    config_path = path / "config.json"
    if not config_path.is_file():
        raise UserError(f"{path}: not a run folder (no config.json); train one with inrmotion train --out {path}")
    try:
        cfg = TrainConfig.from_dict(json.loads(config_path.read_text()), source=str(config_path))
    except json.JSONDecodeError as err:
        raise UserError(f"{config_path}: invalid JSON ({err}); re-run training") from None
    state = load_trained_state(path)
    dataset = load_training_dataset(cfg)
    if state.get("dataset_fingerprint") != dataset.fingerprint():
        raise UserError(f"{state_file(path)}: trained on a dataset whose fingerprint differs from today's "
                        f"'{cfg.dataset}' (seed {cfg.dataset_seed}); the data layer changed — train again")
    model = RunModel(cfg, len(dataset.sequences), len(dataset.action_names), dataset.skeleton.num_joints)
    model.decoder.load_state_dict(state["decoder"])
    model.sequence_codes.load_state_dict(state["sequence_codes"])
    model.action_codes.load_state_dict(state["action_codes"])
    decoder = model.decoder.eval().requires_grad_(False)
    summary_path = path / "summary.json"
    summary = json.loads(summary_path.read_text()) if summary_path.is_file() else {}
    return TrainedRun(
        path=path, config=cfg, dataset=dataset, decoder=decoder,
        sequence_mu=model.sequence_codes.mu.detach().clone(),
        sequence_logvar=model.sequence_codes.logvar.detach().clone(),
        action_mu=model.action_codes.mu.detach().clone(), action_logvar=model.action_codes.logvar.detach().clone(),
        composition=cfg.model.composition, epoch=int(state["epoch"]), summary=summary)
