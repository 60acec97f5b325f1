"""The INR-vs-ACTOR comparison (docs/evaluation.md, "ACTOR"): one table with the real, INR-MLP,
INR-Transformer and ACTOR rows, and accuracy / FID per absolute length bin, from `inrmotion evaluate` JSONs.

    inrmotion comparison reports/default-mlp.json reports/default-transformer.json \\
        reports/default-actor.json --out reports/actor-comparison.md
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from inrmotion.errors import UserError
from inrmotion.evaluate.report import (_complete_cell, _novelty_cell, cell, dataset_caption,
                                       decoder_label, table)

COLUMNS = [("fid", "FID ↓", 3), ("accuracy", "Accuracy ↑", 3), ("diversity", "Diversity →", 3),
           ("multimodality", "Multimodality →", 3)]


def _check(results: list[dict], files: list[str]) -> None:
    fingerprints = {r["dataset"]["fingerprint"] for r in results}
    if len(fingerprints) > 1:
        raise UserError(f"comparison: {files} were evaluated on different datasets; compare one dataset's runs")
    for r, f in zip(results, files):
        if "length_bins" not in r:
            raise UserError(f"{f}: no 'length_bins' (written before the per-length bins existed); re-run "
                            f"`inrmotion evaluate --run {r['run']}`")


def training_budget(result: dict) -> str:
    """'E epochs, S s' from the evaluated run's summary.json (the run folder the report names), or '–'."""
    path = Path(result["run"]) / "summary.json"
    if not path.is_file():  # a report names its run relative to the checkout it was written in
        path = Path(__file__).resolve().parents[3] / result["run"] / "summary.json"
    try:
        summary = json.loads(path.read_text())
    except (OSError, ValueError):
        return "–"
    return f"{summary.get('epochs')} epochs, {summary.get('train_seconds', 0):.0f} s"


def _short_label(result: dict) -> str:
    return f"{decoder_label(result['decoder'])}, epoch {result['decoder']['epoch']}"


def comparison_markdown(results: list[dict], files: list[str]) -> str:
    _check(results, files)
    first = results[0]
    reps = sorted({r["protocol"]["replications"] for r in results})
    lopo = "unjudgeable" in (first.get("novelty") or {}).get("real", {})
    rows = [[f"Real data (two passes), {first['protocol']['replications']} replications"] + [cell(first["rows"]["real"][m], d) for m, _, d in COLUMNS]
            + ["–", "reference", "1 (LOPO)" if lopo else "1 (LOO)"]]
    for r in results:
        rows.append([f"{decoder_label(r['decoder'])}, epoch {r['decoder']['epoch']}, "
                     f"{r['protocol']['replications']} replications"]
                    + [cell(r["rows"]["generated"][m], d) for m, _, d in COLUMNS]
                    + [training_budget(r), _complete_cell(r, "generated"), _novelty_cell(r, "generated")])
    bins = list(first["length_bins"]["real"])
    counts = {b: first["length_bins"]["real"][b]["count"] for b in bins}
    bin_rows = []
    for label, entry in [("Real data", first["length_bins"]["real"])] + [
            (_short_label(r), r["length_bins"]["generated"]) for r in results]:
        bin_rows.append([label] + [f"{cell(entry[b]['accuracy'], 3)} / {cell(entry[b]['fid'], 2)}" for b in bins])
    recon_rows = [[_short_label(r)] + [f"{cell(r['length_bins']['reconstructed'][b]['accuracy'], 3)} / "
                                                   f"{cell(r['length_bins']['reconstructed'][b]['fid'], 2)}" for b in bins]
                  for r in results]
    text = [
        f"{dataset_caption(first['dataset'])}, our recognizer, "
        f"{'/'.join(map(str, reps))} replications (mean ± 95% CI), one generated motion per real sequence at its "
        "real length (INR: the run's GMMs; ACTOR: z ~ N(0, I) + its action bias, same seeds). Written by "
        "`python -m inrmotion.evaluate.comparison` from " + ", ".join(f"`{f}`" for f in files) + ".", "",
        table(["", *[h for _, h, _ in COLUMNS], "Training budget", "Complete (cells passing) ↑",
               "Novelty ratio (data / decoder space) →1" if lopo else "Novelty ratio →1"], rows), "",
        "Training budget: epochs and training seconds from each run's summary.json (2 shared cores; the INR "
        "presets trained side by side, 1 thread each).", "",
        "### Generated: accuracy / FID per absolute length (frames; all actions pooled)", "",
        "ACTOR trained on 60-frame windows; 45–74 is the bin around that length.", "",
        table(["", *[f"{b} (n={counts[b]})" for b in bins]], bin_rows), "",
        "### Reconstructed (training sequences through each model, no sampling): accuracy / FID per length", "",
        table(["", *[f"{b} (n={counts[b]})" for b in bins]], recon_rows), "",
        "Per-bin FID uses the bin's motions only (94–190 per bin), so it is biased upwards alike for every row; "
        "compare rows within a column.",
    ]
    return "\n".join(text) + "\n"


def main(argv=None) -> int:
    """`python -m inrmotion.evaluate.comparison` is `inrmotion comparison` (one parser: inrmotion/cli.py)."""
    from inrmotion.cli import run_module

    return run_module("inrmotion.evaluate.comparison", argv)

if __name__ == "__main__":
    sys.exit(main())
