"""Alternating training (paper A.1): each epoch a code pass (sequence + action codes move, decoder fixed)
then a decoder pass (decoder moves, codes fixed). Checkpoints, resume, NaN guard and logs live here too."""

from __future__ import annotations

import json
import math
import time
from collections import defaultdict
from pathlib import Path

import torch
from torch.nn.utils import clip_grad_norm_

from inrmotion.errors import UserError
from inrmotion.train.batches import PackedMotions, length_buckets, temporal_batch
from inrmotion.train.checkpoint import atomic_write_json, load_checkpoint, save_checkpoint
from inrmotion.train.determinism import determinism_context
from inrmotion.train.artifact import MODEL_FILE
from inrmotion.train.losses import KL_TERMS, reconstruction_terms, total_loss
from inrmotion.train.model_state import RunModel
from inrmotion.train.reconstruction import reconstruction_errors


class TrainingDiverged(UserError):
    """A loss term became NaN/Inf; the last checkpoint on disk is the last good state."""


class Trainer:
    PROGRESS_PHASE = "decoder_pass"  # the epoch record's losses shown on the progress bar

    def __init__(self, cfg, dataset, out_dir: str | Path | None = None, resume: bool = False,
                 progress: bool = True, plot: bool = True):
        self.cfg = cfg.validate()
        self.dataset, self.progress, self.plot = dataset, progress, plot
        self.skeleton = dataset.skeleton
        self.packed = PackedMotions.from_dataset(dataset)
        # R-N with frame pairs (velocity / contact terms) draws its N anchors below L − 1 (each needs a successor)
        needed = cfg.frames + (1 if cfg.needs_frame_pairs else 0)
        if cfg.temporal == "random" and int(self.packed.lengths.min()) < needed:
            raise UserError(f"config ({cfg.preset}): field 'frames' is R{cfg.frames} but the shortest training "
                            f"sequence has {int(self.packed.lengths.min())} frames (R-N needs {needed}); "
                            "lower 'frames'")
        if cfg.deterministic:
            torch.use_deterministic_algorithms(True)
        torch.manual_seed(cfg.seed)  # dropout draws from the global generator
        self.generator = torch.Generator().manual_seed(cfg.seed)  # frames and code noise
        self.model = RunModel(cfg, self._code_rows(), len(dataset.action_names), self.skeleton.num_joints)
        if self.model.decoder.output is not None:  # model.output_standardisation
            self.model.decoder.output.set_statistics(**self.packed.statistics())
        self.root_scale = self.packed.root_scale()  # the root loss's units (standardised space)
        self.epoch, self.train_seconds = 0, 0.0
        self.out = Path(out_dir) if out_dir is not None else None
        if self.out is not None:
            self._prepare_folder(resume)

    # ---- run folder -------------------------------------------------------------------------------------
    @property
    def checkpoint_path(self) -> Path:
        return self.out / "checkpoint.pt"

    # Hooks the sharded trainer (train/sharded.py) overrides: one process holds every sequence code and writes.
    def _code_rows(self) -> int:
        return self.packed.count

    @property
    def writes_files(self) -> bool:
        return self.out is not None

    def _prepare_folder(self, resume: bool) -> None:
        self.out.mkdir(parents=True, exist_ok=True)
        config_path = self.out / "config.json"
        if resume:
            if not self.checkpoint_path.is_file():
                packed = (self.out / MODEL_FILE).is_file()
                raise UserError(f"{self.checkpoint_path}: --resume given but there is no checkpoint; "
                                + ("the folder holds a packed run (model.pt, no optimiser state), which cannot "
                                   "resume: train into a new --out folder" if packed else "start without --resume"))
            saved = json.loads(config_path.read_text()) if config_path.is_file() else None
            if saved is not None and saved != self.cfg.to_dict():
                raise UserError(f"{config_path}: the run was started with a different config; resume with the "
                                "same preset/flags or use a new --out folder")
            self.load_state(load_checkpoint(self.checkpoint_path))
            if self.writes_files:
                self._truncate_log()
        else:
            if self.checkpoint_path.exists():
                raise UserError(f"{self.out}: already holds a run (checkpoint.pt); pass --resume to continue "
                                "it or choose another --out folder")
            if (self.out / MODEL_FILE).exists():
                raise UserError(f"{self.out}: already holds a packed run (model.pt); choose another --out folder")
            if self.writes_files:
                (self.out / "losses.jsonl").write_text("")
        if self.writes_files:
            atomic_write_json(config_path, self.cfg.to_dict())

    def _truncate_log(self) -> None:
        """Drop log lines after the checkpoint's epoch: they belong to work the resumed run will redo."""
        path = self.out / "losses.jsonl"
        lines = path.read_text().splitlines() if path.is_file() else []
        kept = [ln for ln in lines if ln.strip() and json.loads(ln)["epoch"] <= self.epoch]
        path.write_text("".join(ln + "\n" for ln in kept))

    # ---- state ------------------------------------------------------------------------------------------
    def state(self) -> dict:
        return {"epoch": self.epoch, "train_seconds": self.train_seconds, "config": self.cfg.to_dict(),
                "dataset_fingerprint": self.dataset.fingerprint(), **self.model.state_dict(),
                "rng": {"torch": torch.get_rng_state(), "generator": self.generator.get_state()}}

    def load_state(self, state: dict) -> None:
        if state.get("dataset_fingerprint") != self.dataset.fingerprint():
            raise UserError(f"{self.checkpoint_path}: the checkpoint was trained on a different dataset "
                            "(fingerprint mismatch); resume with the same --dataset or start a new run")
        self.model.load_state_dict(state)
        self.epoch, self.train_seconds = int(state["epoch"]), float(state["train_seconds"])
        torch.set_rng_state(state["rng"]["torch"])
        self.generator.set_state(state["rng"]["generator"])

    # ---- one epoch ----------------------------------------------------------------------------------------
    # Sequences per forward when a pass covers the whole set in one step: only memory and padding depend on it.
    WHOLE_SET_CHUNK = 64

    def _chunks(self, batch: int | None):
        """Mini-batches of sequence indices for one pass; ``None``: the whole set (split into length buckets
        for C-N crops so a whole-set step does not pad every sequence to the longest)."""
        n = self.packed.count
        if self.cfg.temporal == "consecutive" and self.cfg.optim.batch_order == "length_buckets":
            return length_buckets(self.packed.lengths, batch or self.WHOLE_SET_CHUNK, self.generator)
        if batch is None or batch >= n:
            return [torch.arange(n)]
        return list(torch.randperm(n, generator=self.generator).split(batch))

    def _pass_frames(self) -> int:
        """Real frames in one pass's crops (R-N: N per sequence, 2N with the frame pairs' successors;
        C-N: min(N, L) per sequence, N with repeat_last padding)."""
        if self.cfg.temporal == "consecutive" and self.cfg.temporal_padding == "repeat_last":
            return self.cfg.frames * self.packed.count
        if self.cfg.temporal == "random":
            return self.cfg.frames * self.packed.count * (2 if self.cfg.needs_frame_pairs else 1)
        return int(self.packed.lengths.clamp(max=self.cfg.frames).sum())

    def _forward(self, index: torch.Tensor, with_grad_codes: bool):
        cfg = self.cfg
        batch = temporal_batch(self.packed, index, cfg.temporal, cfg.frames, self.generator,
                               neighbours=cfg.needs_frame_pairs, padding=cfg.temporal_padding)
        labels = self.packed.labels[index]
        with torch.set_grad_enabled(with_grad_codes):
            code, kl = self.model.sample_code(index, labels, self.generator)
        terms = self._reconstruct(code, batch)
        if with_grad_codes:
            terms.update(kl)
        return terms, int(batch["mask"].sum())

    def _reconstruct(self, code: torch.Tensor, batch: dict) -> dict:
        """Decode the batch's frames from the motion codes; the unweighted reconstruction terms."""
        dec = self.model.decoder
        if dec.architecture == "transformer":
            mask = batch["mask"]
            pred = dec(code, batch["t"], frame_mask=None if bool(mask.all()) else mask)
        else:
            pred = dec(code, batch["t"])
        return reconstruction_terms(pred, batch, self.skeleton, self.cfg.loss, dec.output, self.root_scale)

    def _check(self, terms: dict, phase: str) -> None:
        for name, value in terms.items():
            if not math.isfinite(float(value.detach())):
                last = (f"the last good checkpoint ({self.checkpoint_path}) is intact"
                        if self.out is not None else "no checkpoint was being written")
                raise TrainingDiverged(
                    f"training diverged at epoch {self.epoch + 1}: loss term '{name}' is {float(value.detach())} in the "
                    f"{phase}; {last}. Lower the learning rates (optim.*_lr) or the loss weights and "
                    "start again or --resume")

    def _pass(self, phase: str, batch: int | None, groups: list, codes: bool) -> dict:
        """One pass over the set. ``groups``: (optimiser, parameters) pairs that step, each clipped on its own.
        ``batch`` None: gradients accumulate over all chunks and each optimiser steps once (optim.epoch_gradient
        "sum": over mini-batches of code_batch sequences, each with its own mean loss, as the authors' code)."""
        totals, n, total_frames = defaultdict(float), self.packed.count, self._pass_frames()
        accumulate = batch is None
        summed = accumulate and self.cfg.optim.epoch_gradient == "sum"
        if accumulate:
            for opt, _ in groups:
                opt.zero_grad(set_to_none=True)
        for index in self._chunks(self.cfg.optim.code_batch if summed else batch):
            terms, frames = self._forward(index, with_grad_codes=codes)
            share = {"frames": frames / total_frames, "sequences": len(index) / n}
            loss = total_loss(terms, self.cfg.loss, share["frames"], share["sequences"]) \
                if accumulate and not summed else total_loss(terms, self.cfg.loss)
            self._check({**terms, "total": loss}, phase)
            if not accumulate:
                for opt, _ in groups:
                    opt.zero_grad(set_to_none=True)
            loss.backward()
            if not accumulate:
                self._step(groups)
            for k, v in terms.items():  # the pass's mean per frame (KL: per sequence), as the loss
                totals[k] += float(v.detach()) * share["sequences" if k in KL_TERMS else "frames"]
        if accumulate:
            self._step(groups)
        return dict(totals)

    def _step(self, groups: list) -> None:
        for opt, params in groups:
            clip_grad_norm_(params, self.cfg.optim.clip_norm)
            opt.step()

    def _code_pass(self) -> dict:
        m = self.model
        m.decoder.requires_grad_(False)
        try:
            return self._pass("code pass", self.cfg.optim.code_batch,
                              [(m.opt_sequence, list(m.sequence_codes.parameters())),
                               (m.opt_action, list(m.action_codes.parameters()))], codes=True)
        finally:
            m.decoder.requires_grad_(True)

    def _decoder_pass(self) -> dict:
        # decoder_batch None: one step from the whole epoch's gradient (the reference code's MLP scheme).
        m = self.model
        return self._pass("decoder pass", self.cfg.optim.decoder_batch,
                          [(m.opt_decoder, list(m.decoder.parameters()))], codes=False)

    def progress_fraction(self) -> float:
        p = self.epoch / self.cfg.epochs
        if self.cfg.time_budget_s is not None:
            p = max(p, self.train_seconds / self.cfg.time_budget_s)
        return min(p, 1.0)

    def _lr_factor(self) -> float:
        o = self.cfg.optim
        if o.schedule == "constant":
            return 1.0
        f = o.final_lr_fraction
        return f + (1.0 - f) * 0.5 * (1.0 + math.cos(math.pi * self.progress_fraction()))

    def train_epoch(self) -> dict:
        start = time.perf_counter()
        factor = self._lr_factor()
        self.model.set_lr_factor(factor)
        self.model.decoder.train()
        code_terms = self._code_pass()
        dec_terms = self._decoder_pass()
        self.epoch += 1
        seconds = time.perf_counter() - start
        self.train_seconds += seconds
        lv = self.model.sequence_codes.logvar.detach()
        return {"epoch": self.epoch, "seconds": round(seconds, 4), "train_seconds": round(self.train_seconds, 2),
                "lr_factor": factor, "code_pass": code_terms, "decoder_pass": dec_terms,
                "sequence_logvar_mean": float(lv.mean())}

    def finished(self) -> bool:
        return self.epoch >= self.cfg.epochs or (
            self.cfg.time_budget_s is not None and self.train_seconds >= self.cfg.time_budget_s)

    # ---- the whole run ------------------------------------------------------------------------------------
    def run(self) -> dict:
        from tqdm import tqdm

        cfg = self.cfg
        bar = tqdm(total=cfg.epochs, initial=self.epoch, disable=not self.progress, desc=cfg.preset,
                   unit="ep", mininterval=1.0, dynamic_ncols=True)
        log = open(self.out / "losses.jsonl", "a") if self.writes_files else None
        try:
            while not self.finished():
                rec = self.train_epoch()
                if log is not None:
                    log.write(json.dumps(rec) + "\n")
                    log.flush()
                d = rec[self.PROGRESS_PHASE]
                bar.set_postfix({k: f"{v:.3g}" for k, v in d.items()} | {"s/ep": f"{rec['seconds']:.2f}"},
                                refresh=False)
                bar.update(1)
                if self.out is not None and (self.epoch % cfg.checkpoint_every == 0 or self.finished()):
                    self._save_checkpoint()
        finally:
            bar.close()
            if log is not None:
                log.close()
        return self.finish()

    def _save_checkpoint(self) -> None:
        save_checkpoint(self.checkpoint_path, self.state())

    def evaluate(self) -> dict:
        m = self.model
        return reconstruction_errors(m.decoder, m.sequence_codes.mu.detach(), m.action_codes.mu.detach(),
                                     m.composition, self.packed, self.skeleton)

    def finish(self) -> dict:
        recon = self.evaluate()
        summary = {"preset": self.cfg.preset, "epochs": self.epoch, "train_seconds": round(self.train_seconds, 1),
                   "dataset": {"name": self.dataset.name, "fingerprint": self.dataset.fingerprint(),
                               "content_digest": self.dataset.content_digest(), "num_sequences": self.packed.count},
                   "reconstruction": recon,
                   # what the losses' bits depend on: a rerun repeats them only in this context
                   "determinism": determinism_context()}
        if self.out is not None:
            if self.plot:
                from inrmotion.train.plot import plot_losses

                plot_losses(self.out / "losses.jsonl", self.out / "losses.png")
            atomic_write_json(self.out / "summary.json", summary)
        return summary
