"""A run's trained state without its optimisers (model.pt): what fit, export and evaluate read.

A checkpoint holds everything needed to resume (Adam moments, RNG states) and is ~3× the model; a packed run
folder keeps only the decoder, the codes (μ, log σ²) and the dataset fingerprint, plus the run's
config.json, summary.json, losses.jsonl and gmm/ — so the shipped runs can be committed (reports/shipped-runs/)
and `inrmotion fit` / `evaluate` / `export` re-derive the shipped model's reports on a fresh clone.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from inrmotion.errors import UserError
from inrmotion.train.checkpoint import load_checkpoint, save_checkpoint

MODEL_FILE = "model.pt"
CHECKPOINT_FILE = "checkpoint.pt"
# Kept by a packed folder: they describe how the state was made and what fit chose
RUN_FILES = ("config.json", "summary.json", "losses.jsonl")
# What fit / export / evaluate need of an INR run's state (an ACTOR run has "model" instead of the codes)
PACKED_KEYS = ("epoch", "train_seconds", "config", "dataset_fingerprint", "decoder", "sequence_codes",
               "action_codes")
TRAINING_ONLY_KEYS = ("optimisers", "optimizer", "rng")  # resume needs them; fit/export/evaluate do not


def state_file(run: Path) -> Path:
    """The file a run folder's trained state is read from: the checkpoint, or a packed folder's model.pt."""
    run = Path(run)
    if (run / CHECKPOINT_FILE).is_file() or not (run / MODEL_FILE).is_file():
        return run / CHECKPOINT_FILE  # load_checkpoint names the missing checkpoint
    return run / MODEL_FILE


def load_trained_state(run: Path, required=PACKED_KEYS) -> dict:
    path = state_file(run)
    state = load_checkpoint(path)
    missing = [k for k in required if k not in state]
    if missing:
        raise UserError(f"{path}: missing {missing}; train again or re-pack (inrmotion pack --run RUN --out DIR)")
    return state


def pack_run(run: Path, out: Path) -> Path:
    """Write ``out``/model.pt (no optimiser or RNG state) and copy the run's record files and gmm/ beside
    it. ``out`` must not hold another run; a failure leaves no partial folder."""
    run, out = Path(run), Path(out)
    state = load_checkpoint(run / CHECKPOINT_FILE)
    missing = [f for f in RUN_FILES if not (run / f).is_file()]
    if missing:
        raise UserError(f"{run}: missing {missing}; pack a finished run (inrmotion train --out {run})")
    if out.exists() and any(out.iterdir()):
        raise UserError(f"{out}: not empty; pack into a new folder (packing never overwrites a run)")
    staging = out.with_name(f".{out.name}.packing")
    shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir(parents=True)
    try:
        save_checkpoint(staging / MODEL_FILE, {k: v for k, v in state.items() if k not in TRAINING_ONLY_KEYS})
        for f in RUN_FILES:
            shutil.copy2(run / f, staging / f)
        if (run / "gmm").is_dir():
            shutil.copytree(run / "gmm", staging / "gmm")
        if out.exists():
            out.rmdir()
        staging.rename(out)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return out / MODEL_FILE
