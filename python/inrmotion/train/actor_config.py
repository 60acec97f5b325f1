"""Typed configuration of an ACTOR run (the baseline of docs/evaluation.md) and its two presets.

paper-actor carries ACTOR's published recipe (paper §4 and the reference code's HumanAct12 command:
8 layers, 4 heads, d 256, feed-forward 1024, dropout 0.1, GELU, AdamW lr 1e-4, batch 20, 60-frame windows,
KL weight 1e-5). default-actor is scaled down for the CPU like default-transformer (docs/training.md, "ACTOR").
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

from inrmotion.errors import UserError
from inrmotion.train.config import DATASETS, SCHEDULES, config_from_dict


@dataclass
class ActorModelConfig:
    architecture: str = "actor"  # tells a run folder's config.json apart from the INR decoders'
    d_model: int = 256  # also the latent size (ACTOR's latent_dim)
    layers: int = 8  # encoder and decoder each
    heads: int = 4
    feedforward: int = 1024
    dropout: float = 0.1


@dataclass
class ActorOptimConfig:
    lr: float = 1e-4  # AdamW
    weight_decay: float = 0.01  # torch's AdamW default, which ACTOR keeps
    schedule: str = "constant"  # ACTOR: constant
    final_lr_fraction: float = 0.05
    clip_norm: float | None = None  # ACTOR does not clip


@dataclass
class ActorLossConfig:
    reconstruction: float = 1.0  # "rc": MSE on root + 6D, mean over the real frames' elements
    joints: float = 1.0  # "rcxyz": MSE on root-relative joint positions (ACTOR's --no-vertstrans), mean
    kl: float = 1e-5  # KL to N(0, I), summed over the batch and the latent dimensions (ACTOR's reduction)


@dataclass
class ActorConfig:
    preset: str = "custom-actor"
    dataset: str = "deepmimic"
    dataset_path: str | None = None
    dataset_seed: int = 0
    dataset_options: dict | None = None  # as TrainConfig's (load_training_dataset reads it); left out while None
    max_sequences: int | None = None
    epochs: int = 5000
    time_budget_s: float | None = None
    window: int = 60  # ACTOR's num_frames: consecutive frames from a random start, shorter ones repeat their last
    batch: int = 20
    seed: int = 0
    deterministic: bool = False
    threads: int = 1
    checkpoint_every: int = 100
    model: ActorModelConfig = field(default_factory=ActorModelConfig)
    optim: ActorOptimConfig = field(default_factory=ActorOptimConfig)
    loss: ActorLossConfig = field(default_factory=ActorLossConfig)

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        if d["dataset_options"] is None:
            del d["dataset_options"]
        return d

    @classmethod
    def from_dict(cls, d: dict, source: str = "config") -> "ActorConfig":
        return config_from_dict(cls, d, source,
                                {"model": ActorModelConfig, "optim": ActorOptimConfig, "loss": ActorLossConfig})

    def validate(self) -> "ActorConfig":
        m, o, lo = self.model, self.optim, self.loss

        def bad(name, problem, fix):
            raise UserError(f"config ({self.preset}): field '{name}' {problem}; {fix}")

        if self.dataset not in DATASETS:
            bad("dataset", f"is {self.dataset!r}", f"use one of {list(DATASETS)}")
        if m.architecture != "actor":
            bad("model.architecture", f"is {m.architecture!r}", "use 'actor' (INR decoders use the other presets)")
        if o.schedule not in SCHEDULES:
            bad("optim.schedule", f"is {o.schedule!r}", f"use one of {list(SCHEDULES)}")
        for name in ("d_model", "layers", "heads", "feedforward"):
            if getattr(m, name) <= 0:
                bad(f"model.{name}", f"is {getattr(m, name)}", "use a positive integer")
        if m.d_model % 2:
            bad("model.d_model", f"is {m.d_model}", "use an even number (sin/cos positional pairs)")
        if m.d_model % m.heads:
            bad("model.heads", f"({m.heads}) does not divide d_model {m.d_model}", "pick a divisor")
        if not 0 <= m.dropout < 1:
            bad("model.dropout", f"is {m.dropout}", "use a value in [0, 1)")
        if not (math.isfinite(o.lr) and o.lr > 0):
            bad("optim.lr", f"is {o.lr}", "use a positive number")
        if o.weight_decay < 0:
            bad("optim.weight_decay", f"is {o.weight_decay}", "use a value >= 0")
        if not 0 < o.final_lr_fraction <= 1:
            bad("optim.final_lr_fraction", f"is {o.final_lr_fraction}", "use a value in (0, 1]")
        if o.clip_norm is not None and not o.clip_norm > 0:
            bad("optim.clip_norm", f"is {o.clip_norm}", "use a positive number or null (no clipping)")
        for name in ("reconstruction", "joints", "kl"):
            if getattr(lo, name) < 0:
                bad(f"loss.{name}", f"is {getattr(lo, name)}", "use a weight >= 0")
        for name in ("epochs", "window", "batch", "checkpoint_every", "threads"):
            if getattr(self, name) <= 0:
                bad(name, f"is {getattr(self, name)}", "use a positive integer")
        if self.time_budget_s is not None and self.time_budget_s <= 0:
            bad("time_budget_s", f"is {self.time_budget_s}", "use a positive number of seconds or null")
        if self.max_sequences is not None and self.max_sequences <= 0:
            bad("max_sequences", f"is {self.max_sequences}", "use a positive count or null (all)")
        return self


def is_actor_config(d: dict) -> bool:
    """Whether a run folder's config.json (as a dict) is an ACTOR run's."""
    return isinstance(d.get("model"), dict) and d["model"].get("architecture") == "actor"


def paper_actor() -> ActorConfig:
    # The reference code trains HumanAct12 for 5000 epochs (README's command); checkpoints every 100.
    return ActorConfig(preset="paper-actor", epochs=5000, window=60, batch=20, checkpoint_every=100)


def default_actor() -> ActorConfig:
    """Sizes as default-transformer (d 128, 2 layers, ff 256, dropout 0: its Bernoulli draws cost a quarter
    of an epoch); lr 5e-4 as default-transformer's decoder, because the CPU run has far fewer steps than
    ACTOR's 5000 epochs. Window, batch, loss and KL weight/reduction stay ACTOR's (docs/training.md, "ACTOR")."""
    cfg = paper_actor()
    cfg.preset = "default-actor"
    # Epoch-true: 300 epochs, 9,000 AdamW steps. Planned as ≈ 50 min from a 6-epoch calibration on loaded
    # cores; the shipped run took 1377 s (23 min, summary.json) against the INR Transformer's 3430 s, so it had
    # 40 % of that budget (docs/training.md "ACTOR"; the budget-matched rerun is default-actor-budget).
    cfg.epochs, cfg.checkpoint_every, cfg.deterministic, cfg.threads = 300, 10, True, 1
    cfg.model = ActorModelConfig(d_model=128, layers=2, heads=4, feedforward=256, dropout=0.0)
    cfg.optim = ActorOptimConfig(lr=5e-4, weight_decay=0.01, schedule="constant")
    return cfg


def tiny_actor() -> ActorConfig:
    """Seconds: 6 sequences, 1 layer, d 32 (tests)."""
    return ActorConfig(preset="tiny-actor", max_sequences=6, epochs=40, window=20, batch=3, checkpoint_every=10,
                       deterministic=True, model=ActorModelConfig(d_model=32, layers=1, heads=2, feedforward=64,
                                                                  dropout=0.0),
                       optim=ActorOptimConfig(lr=3e-3))
