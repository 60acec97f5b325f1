"""Atomic checkpoints: model, codes, every optimiser state, RNG states and the epoch in one file."""

from __future__ import annotations

from pathlib import Path

import torch

# The atomic writers live in inrmotion.atomic (no torch); re-exported here for the trainer and older callers.
from inrmotion.atomic import atomic_write_bytes, atomic_write_json, atomic_write_text, remove_stale_temps  # noqa: F401
from inrmotion.errors import UserError


def save_checkpoint(path: Path, state: dict) -> None:
    atomic_write_bytes(path, lambda f: torch.save(state, f))


def load_checkpoint(path: Path) -> dict:
    path = Path(path)
    if not path.is_file():
        raise UserError(f"{path}: no checkpoint here; train first (inrmotion train --out {path.parent})")
    try:
        return torch.load(path, map_location="cpu", weights_only=False)
    except Exception as err:  # a truncated or foreign file
        raise UserError(f"{path}: cannot read the checkpoint ({type(err).__name__}: {err}); "
                        "delete the run folder and train again") from None
