"""The training set a config names (dataset, path, seed, optional first-N subset)."""

from __future__ import annotations

import dataclasses

from inrmotion.data import load_dataset


def load_training_dataset(cfg):
    ds = load_dataset(cfg.dataset, cfg.dataset_path, cfg.dataset_seed, options=cfg.dataset_options)
    if cfg.max_sequences is not None and cfg.max_sequences < len(ds.sequences):
        ds = dataclasses.replace(ds, sequences=ds.sequences[: cfg.max_sequences],
                                 provenance={**ds.provenance,
                                             "subset": f"first {cfg.max_sequences} of {len(ds.sequences)} sequences"})
    return ds
