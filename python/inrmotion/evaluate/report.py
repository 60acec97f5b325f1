"""Writing an evaluation: the JSON (everything) and a Markdown table (what people read)."""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from pathlib import Path

FEATURE_COLUMNS = [("fid", "FID ↓", 3), ("accuracy", "Accuracy ↑", 3), ("diversity", "Diversity →", 3),
                   ("multimodality", "Multimodality →", 3), ("mms", "MMS →", 3)]
MOTION_COLUMNS = [("jerk_m_s3", "Jerk (m/s³)", 1), ("foot_skating_m_s", "Foot skating (m/s)", 3),
                  ("contact_fraction", "Contact fraction", 3), ("penetration_m", "Penetration (m)", 4),
                  ("penetrating_frames", "Frames > 1 cm below", 3),
                  ("bone_length_error_max_m", "Bone-length error max (m)", "e")]


def atomic_write_text(path: Path, text: str) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def cell(entry: dict | None, digits) -> str:
    """"mean ± ci" with ``digits`` decimals; digits "e": scientific mean only (values near 0)."""
    if not entry or entry.get("mean") is None:
        return "–"
    mean, ci = entry["mean"], entry.get("ci95", 0.0) or 0.0
    if digits == "e":
        return f"{mean:.1e}"
    return f"{mean:.{digits}f} ± {ci:.{digits}f}" if ci else f"{mean:.{digits}f}"


def table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def quality_bar(result: dict) -> list[tuple[str, str, bool | None]]:
    """The issue's bar for the shipped defaults: (criterion, measured, passed; None where there is no bar)."""
    g, r = result["rows"]["generated"], result["rows"]["real"]
    out = []
    acc, racc = g["accuracy"]["mean"], r["accuracy"]["mean"]
    out.append(("accuracy ≥ 0.95", f"{acc:.3f}", acc >= 0.95))
    out.append(("accuracy within 3% of real", f"{acc:.3f} vs {racc:.3f}", abs(acc - racc) <= 0.03 * racc))
    for m in ("diversity", "multimodality"):
        v, rv = g[m]["mean"], r[m]["mean"]
        out.append((f"{m} within 10% of real", f"{v:.3f} vs {rv:.3f} ({100 * (v - rv) / rv:+.1f}%)",
                    abs(v - rv) <= 0.1 * rv))
    j, rj = result["motion"]["generated"]["jerk_m_s3"]["mean"], result["motion"]["real"]["jerk_m_s3"]["mean"]
    out.append(("jerk ≤ 1.2× real", f"{j:.0f} vs {rj:.0f} ({j / rj:.2f}×)", j <= 1.2 * rj))
    for name, b in result["length_buckets"]["generated"].items():
        if b["mean"] is not None:
            out.append((f"{name} bucket accuracy ≥ 0.9", f"{b['mean']:.3f}", b["mean"] >= 0.9))
    out.append(("FID (no bar: as low as possible)", f"{g['fid']['mean']:.3f} vs real {r['fid']['mean']:.3f}", None))
    return out


RECONSTRUCTED_LABEL = "Reconstructed (training code means, no GMM)"


def _row_labels(result: dict, real: str, generated: str) -> list[tuple[str, str]]:
    """Table rows in order; reports written before the reconstructed row existed have none."""
    rows = [("real", real)]
    if "reconstructed" in result["rows"]:
        rows.append(("reconstructed", RECONSTRUCTED_LABEL))
    return rows + [("generated", generated)]


def markdown(result: dict, title: str | None = None) -> str:
    d, p, rec = result["dataset"], result["protocol"], result["recognizer"]
    dec = result["decoder"]
    out = [f"# {title or 'Evaluation: ' + result['run']}", ""]
    out.append(f"Run `{result['run']}` ({dec['architecture']}, {dec['composition']}, preset {dec['preset']}, "
               f"epoch {dec['epoch']}); dataset `{d['name']}` ({d['num_sequences']} sequences, fingerprint "
               f"`{d['fingerprint'][:12]}`); recognizer `{rec.get('file')}` (training accuracy "
               f"{rec.get('train_accuracy') if rec.get('train_accuracy') is None else round(rec['train_accuracy'], 4)}). "
               f"{p['replications']} replications, mean ± 1.96·std/√{p['replications']}; windows of "
               f"{p['window_frames']} frames; S_d = {p['diversity_pairs']}, S_l = {p['multimodality_pairs']}; "
               f"seed {p['seed']}. Protocol and definitions: docs/evaluation.md.")
    out += ["", "## Feature metrics", ""]
    rows = []
    for key, label in _row_labels(result, "Real (two passes)", f"Generated ({dec['architecture']})"):
        rows.append([label] + [cell(result["rows"][key].get(m), dg) for m, _, dg in FEATURE_COLUMNS])
    out.append(table([""] + [h for _, h, _ in FEATURE_COLUMNS], rows))
    out += ["", "## Accuracy per length bucket (thirds of each action's real length range)", ""]
    rows = []
    for key, label in _row_labels(result, "Real", "Generated"):
        b = result["length_buckets"][key]
        rows.append([label] + [cell(b[name], 3) + f" (n={b[name]['count']})" for name in ("short", "medium", "long")])
    out.append(table(["", "Short", "Medium", "Long"], rows))
    per_action = result.get("accuracy_per_action", {}).get("generated")
    if per_action:
        out += ["", "## Generated accuracy per action", ""]
        names = list(per_action)
        out.append(table(names, [[cell(per_action[n], 2) for n in names]]))
    out += ["", "## Motion metrics (full-length motions)", ""]
    rows = []
    for key, label in _row_labels(result, "Real", "Generated"):
        rows.append([label] + [cell(result["motion"][key].get(m), dg) for m, _, dg in MOTION_COLUMNS])
    out.append(table([""] + [h for _, h, _ in MOTION_COLUMNS], rows))
    out += ["", "## Quality bar (issue 5, shipped defaults)", ""]
    out.append(table(["Criterion", "Measured", "Met"],
                     [[c, v, "–" if ok is None else ("yes" if ok else "**no**")]
                      for c, v, ok in quality_bar(result)]))
    if result.get("warnings"):
        out += ["", "## Warnings", ""] + [f"- {w}" for w in result["warnings"]]
    out += ["", f"Evaluation took {result['seconds']} s.", ""]
    return "\n".join(out)


def write_report(result: dict, out_dir: Path, name: str, title: str | None = None) -> tuple[Path, Path]:
    out_dir = Path(out_dir)
    js, md = out_dir / f"{name}.json", out_dir / f"{name}.md"
    atomic_write_text(js, json.dumps(result, indent=2, allow_nan=False) + "\n")
    atomic_write_text(md, markdown(result, title))
    return js, md


PAPER_HUMANACT12 = [("Real data", "0.020", "0.997", "6.85", "2.45"), ("ACTOR", "0.12", "0.955", "6.84", "2.53"),
                    ("INR (paper, Transformer)", "0.088", "0.973", "6.881", "2.569")]


def summary_markdown(results: list[dict]) -> str:
    """The short results table (ours vs the real row; the paper's HumanAct12 numbers labelled as such)."""
    cols = [("fid", 3), ("accuracy", 3), ("diversity", 3), ("multimodality", 3), ("mms", 3)]
    rows = [["Real data (two passes)"] + [cell(results[0]["rows"]["real"][m], d) for m, d in cols]]
    for res in results:
        dec = res["decoder"]
        rows.append([f"INR-Motion {dec['architecture']} ({dec['preset']})"]
                    + [cell(res["rows"]["generated"][m], d) for m, d in cols])
    d = results[0]["dataset"]
    text = [f"Embedded DeepMimic set ({d['num_sequences']} sequences, {len(d['actions'])} actions), our recognizer, "
            f"{results[0]['protocol']['replications']} replications (mean ± 95% CI); details in "
            "reports/<run>.md and docs/evaluation.md.", "",
            table(["", "FID ↓", "Accuracy ↑", "Diversity →", "Multimodality →", "MMS →"], rows), "",
            "For context only — **HumanAct12, a different dataset and recognizer** (published numbers):", "",
            table(["", "FID ↓", "Accuracy ↑", "Diversity →", "Multimodality →"], [list(r) for r in PAPER_HUMANACT12])]
    return "\n".join(text) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m inrmotion.evaluate.report",
                                description="write the short results table from evaluation JSON files")
    p.add_argument("results", nargs="+", help="reports/<run>.json files")
    p.add_argument("--out", required=True, help="Markdown file to write")
    args = p.parse_args(argv)
    results = [json.loads(Path(f).read_text()) for f in args.results]
    atomic_write_text(Path(args.out), summary_markdown(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
