"""Measure how far a fresh run of the shipped default-mlp config drifts from the committed loss log.

    ATEN_CPU_CAPABILITY=avx2 python/.venv/bin/python scripts/reproduction_drift.py --epochs 50 --threads 1 \
        --out /tmp/drift-avx2-t1.json

Writes the determinism context, each epoch's losses and, per epoch, the largest relative difference of any
loss term from reports/shipped-runs/default-mlp/losses.jsonl (docs/training.md, "Reproducibility", derives
the reproduction test's tolerance from these files). --set KEY=VALUE changes a config field (a mutant).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "reports" / "shipped-runs" / "default-mlp"


def relative_drift(got: dict, want: dict) -> dict:
    """Per phase and term, |got − want| / |want| (both passes of one epoch record)."""
    return {phase: {k: abs(got[phase][k] - w) / abs(w) if w else abs(got[phase][k]) for k, w in want[phase].items()}
            for phase in ("code_pass", "decoder_pass")}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--epochs", type=int, default=50)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="dotted config field, JSON value (e.g. optim.decoder_lr=0.0021)")
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args(argv)

    import torch

    torch.set_flush_denormal(True)  # what `inrmotion train` does before any tensor work
    torch.set_num_threads(args.threads)
    from inrmotion.train.config import TrainConfig
    from inrmotion.train.datasets import load_training_dataset
    from inrmotion.train.determinism import determinism_context
    from inrmotion.train.trainer import Trainer

    raw = json.loads((SHIPPED / "config.json").read_text())
    for pair in args.set:
        key, _, value = pair.partition("=")
        node = raw
        *parents, leaf = key.split(".")
        for part in parents:
            node = node[part]
        node[leaf] = json.loads(value)
    cfg = TrainConfig.from_dict(raw)
    want = [json.loads(line) for line in (SHIPPED / "losses.jsonl").read_text().splitlines()[:args.epochs]]
    dataset = load_training_dataset(cfg)
    trainer = Trainer(cfg, dataset, None, progress=False)
    epochs = []
    start = time.perf_counter()
    for w in want:
        got = trainer.train_epoch()
        drift = relative_drift(got, w)
        epochs.append({"epoch": got["epoch"], "seconds": got["seconds"],
                       "max_drift": max(v for d in drift.values() for v in d.values()), "drift": drift,
                       "code_pass": got["code_pass"], "decoder_pass": got["decoder_pass"]})
        print(f"epoch {got['epoch']:3d}  {got['seconds']:.2f} s  max relative drift {epochs[-1]['max_drift']:.3e}",
              file=sys.stderr, flush=True)
    result = {"context": determinism_context(), "set": args.set, "content_digest": dataset.content_digest(),
              "shipped_content_digest": json.loads((SHIPPED / "summary.json").read_text())["dataset"]["content_digest"],
              "seconds": round(time.perf_counter() - start, 1), "epochs": epochs}
    args.out.write_text(json.dumps(result, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
