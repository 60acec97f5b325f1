"""Training ACTOR with the project's run-folder machinery (Trainer's folder checks, resume, log truncation,
NaN guard and checkpoint cadence are inherited); one pass per epoch over ACTOR's windows with AdamW."""

from __future__ import annotations

import time
from collections import defaultdict
from pathlib import Path

import torch
from torch.nn.utils import clip_grad_norm_

from inrmotion.errors import UserError
from inrmotion.model.actor import ActorCVAE
from inrmotion.train.actor_objective import actor_loss, actor_terms, actor_windows
from inrmotion.train.batches import PackedMotions, fk_from_motion
from inrmotion.train.checkpoint import atomic_write_json
from inrmotion.train.determinism import determinism_context
from inrmotion.train.trainer import Trainer

PHASE = "train"  # losses.jsonl key of the epoch's terms (the INR runs have code_pass / decoder_pass)


def build_actor(cfg, num_actions: int, num_joints: int) -> ActorCVAE:
    m = cfg.model
    return ActorCVAE(num_joints, num_actions, m.d_model, m.layers, m.heads, m.feedforward, m.dropout)


class ActorTrainer(Trainer):
    PROGRESS_PHASE = PHASE  # Trainer.run's loop (checkpoints, log, progress bar) with this objective's epochs

    def __init__(self, cfg, dataset, out_dir: str | Path | None = None, resume: bool = False,
                 progress: bool = True, plot: bool = True):
        self.cfg = cfg.validate()
        self.dataset, self.progress, self.plot = dataset, progress, plot
        self.skeleton = dataset.skeleton
        self.packed = PackedMotions.from_dataset(dataset)
        if cfg.deterministic:
            torch.use_deterministic_algorithms(True)
        torch.manual_seed(cfg.seed)  # parameter init and dropout
        self.generator = torch.Generator().manual_seed(cfg.seed)  # batches, windows, reparameterisation
        self.model = build_actor(cfg, len(dataset.action_names), self.skeleton.num_joints)
        self.model.decoder.output.set_statistics(**self.packed.statistics())
        o = cfg.optim
        self.optimizer = torch.optim.AdamW(self.model.parameters(), lr=o.lr, weight_decay=o.weight_decay)
        self.epoch, self.train_seconds = 0, 0.0
        self.out = Path(out_dir) if out_dir is not None else None
        if self.out is not None:
            self._prepare_folder(resume)

    def state(self) -> dict:
        return {"epoch": self.epoch, "train_seconds": self.train_seconds, "config": self.cfg.to_dict(),
                "dataset_fingerprint": self.dataset.fingerprint(), "model": self.model.state_dict(),
                "optimizer": self.optimizer.state_dict(),
                "rng": {"torch": torch.get_rng_state(), "generator": self.generator.get_state()}}

    def load_state(self, state: dict) -> None:
        if state.get("dataset_fingerprint") != self.dataset.fingerprint():
            raise UserError(f"{self.checkpoint_path}: the checkpoint was trained on a different dataset "
                            "(fingerprint mismatch); resume with the same --dataset or start a new run")
        self.model.load_state_dict(state["model"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.epoch, self.train_seconds = int(state["epoch"]), float(state["train_seconds"])
        torch.set_rng_state(state["rng"]["torch"])
        self.generator.set_state(state["rng"]["generator"])

    def train_epoch(self) -> dict:
        start = time.perf_counter()
        cfg, factor = self.cfg, self._lr_factor()
        for g in self.optimizer.param_groups:
            g["lr"] = cfg.optim.lr * factor
        self.model.train()
        totals, n = defaultdict(float), self.packed.count
        for index in torch.randperm(n, generator=self.generator).split(cfg.batch):
            batch = actor_windows(self.packed, index, cfg.window, self.generator)
            pred, mu, logvar = self.model(batch["motion"], batch["labels"], self.generator)
            terms = actor_terms(pred, batch, mu, logvar, self.skeleton)
            loss = actor_loss(terms, cfg.loss)
            self._check({**terms, "total": loss}, "ACTOR pass")
            self.optimizer.zero_grad(set_to_none=True)
            loss.backward()
            if cfg.optim.clip_norm is not None:
                clip_grad_norm_(self.model.parameters(), cfg.optim.clip_norm)
            self.optimizer.step()
            for k, v in terms.items():  # the epoch's mean per batch (KL: per batch of `batch` sequences)
                totals[k] += float(v.detach()) * len(index) / n
        self.epoch += 1
        seconds = time.perf_counter() - start
        self.train_seconds += seconds
        return {"epoch": self.epoch, "seconds": round(seconds, 4), "train_seconds": round(self.train_seconds, 2),
                "lr_factor": factor, PHASE: dict(totals)}

    def evaluate(self) -> dict:
        return actor_reconstruction_errors(self.model, self.packed, self.skeleton)

    def finish(self) -> dict:
        summary = {"preset": self.cfg.preset, "epochs": self.epoch, "train_seconds": round(self.train_seconds, 1),
                   "dataset": {"name": self.dataset.name, "fingerprint": self.dataset.fingerprint(),
                               "num_sequences": self.packed.count},
                   "reconstruction": self.evaluate(), "determinism": determinism_context()}
        if self.out is not None:
            if self.plot:
                from inrmotion.train.plot import plot_losses

                plot_losses(self.out / "losses.jsonl", self.out / "losses.png", phases=(PHASE,))
            atomic_write_json(self.out / "summary.json", summary)
        return summary


@torch.no_grad()
def encode_sequences(model: ActorCVAE, packed, batch: int = 64) -> tuple[torch.Tensor, torch.Tensor]:
    """μ, log σ² [N, d] of every whole training sequence (padding masked; frames 0 … L−1)."""
    was_training = model.training
    model.eval()
    mu, logvar = torch.empty(packed.count, model.latent_dim), torch.empty(packed.count, model.latent_dim)
    for chunk in torch.argsort(packed.lengths).split(batch):
        lmax = int(packed.lengths[chunk].max())
        mask = torch.arange(lmax)[None, :] < packed.lengths[chunk, None]
        m, lv = model.encode(packed.motion[chunk, :lmax], packed.labels[chunk], mask)
        mu[chunk], logvar[chunk] = m, lv
    model.train(was_training)
    return mu, logvar


@torch.no_grad()
def actor_reconstruction_errors(model: ActorCVAE, packed, skeleton, batch: int = 64) -> dict:
    """MPJPE of the whole training sequences encoded to μ and decoded at their own lengths (the keys of
    inrmotion.train.reconstruction)."""
    was_training = model.training
    model.eval()
    mu, _ = encode_sequences(model, packed, batch)
    sums, frames = {"global": 0.0, "root_relative": 0.0, "root": 0.0}, 0
    for chunk in torch.argsort(packed.lengths).split(batch):
        lengths = packed.lengths[chunk]
        lmax = int(lengths.max())
        real = torch.arange(lmax)[None, :] < lengths[:, None]
        code = model.decoder.code(mu[chunk], packed.labels[chunk])
        pred = model.decoder(code, torch.arange(lmax, dtype=torch.float32), frame_mask=real)
        joints, target = fk_from_motion(skeleton, pred), packed.joints[chunk, :lmax]
        true_root = packed.motion[chunk, :lmax, None, :3]
        sums["global"] += float((joints - target).norm(dim=-1).mean(-1)[real].sum())
        sums["root_relative"] += float(((joints - pred[..., None, :3]) - (target - true_root))
                                       .norm(dim=-1).mean(-1)[real].sum())
        sums["root"] += float((pred[..., :3] - packed.motion[chunk, :lmax, :3]).norm(dim=-1)[real].sum())
        frames += int(real.sum())
    model.train(was_training)
    return {"mpjpe_global_m": sums["global"] / frames, "mpjpe_root_relative_m": sums["root_relative"] / frames,
            "root_error_m": sums["root"] / frames, "frames": frames}
