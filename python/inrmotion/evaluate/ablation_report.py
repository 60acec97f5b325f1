"""Markdown for the ablation results, with the paper's published HumanAct12 values (paper_tables.py) beside ours."""

from __future__ import annotations

from inrmotion.evaluate.report import cell, table

# What the paper chose (its presets, appendix A.1 / B.1): the setting each of its ablation tables supports.
PAPER_CHOICE = {
    "logvar": {"MLP": "MLP, log σ² init 1", "Transformer": "Transformer, log σ² init -10"},
    "gmm": {"MLP": "MLP, 15 components"},  # the starting count; collapse detection may lower it
    "temporal": {"MLP": "MLP, R5", "Transformer": "Transformer, C60"},  # Transformer rows: --transformer-rows
    "composition": {"MLP": "MLP, concat", "Transformer": "Transformer, add"},
}
TITLES = {
    "logvar": "Table 4 — log-variance initialisation of the codes",
    "gmm": "Table 5 — number of GMM components",
    "temporal": "Table 6 — temporal mini-batch (R-N: N random frames, C-N: N consecutive frames)",
    "composition": "Table 7 — composition of sequence and action code",
}
COLS = [("fid", "FID ↓"), ("accuracy", "Acc ↑"), ("diversity", "Div →"), ("multimodality", "MM →"), ("mms", "MMS →")]

PAPER_SETTINGS = ("The settings the paper adopts (its presets, appendix A.1/B.1), which its ablations argue for: "
                  "MLP — log σ² init 1, concat, R5; Transformer — log σ² init −10, add, C60; GMMs start from 15 "
                  "components with collapse detection (A.2). Our numbers are on a 6-action subset of the "
                  "embedded set and are comparable with the published ones in trend only, not in value.")
RERUN = "PYTHONHASHSEED=0 python/.venv/bin/inrmotion ablations"


def _published(value) -> tuple[float, float | None] | None:
    """A published value as (mean, ci95): paper_tables gives (mean, ci); a bare number has no interval."""
    if value is None:
        return None
    return (float(value[0]), float(value[1])) if isinstance(value, (tuple, list)) else (float(value), None)


def _published_cell(value) -> str:
    v = _published(value)
    if v is None:
        return "–"
    return f"{v[0]:.3f}" if v[1] is None else f"{v[0]:.3f} ± {v[1]:.3f}"


def _published_rows(published: list[dict]) -> list[list[str]]:
    """The paper's rows in our table's columns (metrics it does not report, and our extra columns: –)."""
    return [[f"{p['label']} — published (HumanAct12)"] + [_published_cell(p.get(m)) for m, _ in COLS]
            + ["–", "–", "–"] for p in published]


def _trend(ours: list[dict], published: list[dict]) -> list[str]:
    """Per decoder: is the paper's FID ordering of the settings both tables have also ours?"""
    lines = []
    paper = {p["label"]: _published(p["fid"])[0] for p in published if p.get("fid") is not None}
    mine = {r["label"]: r["rows"]["generated"]["fid"]["mean"] for r in ours}
    for arch in dict.fromkeys(label.split(",")[0] for label in paper):
        shared = [label for label in paper if label.split(",")[0] == arch and label in mine]
        if len(shared) < 2:
            continue
        pairs = [(a, b) for i, a in enumerate(shared) for b in shared[i + 1:]]
        alike = sum((paper[a] < paper[b]) == (mine[a] < mine[b]) for a, b in pairs)
        p_best, o_best = min(shared, key=paper.get), min(shared, key=mine.get)
        verdict = "agrees" if p_best == o_best and alike == len(pairs) else \
            "agrees on the best setting" if p_best == o_best else "differs"
        lines.append(f"- {arch}: the paper's FID is lowest with **{p_best}** ({paper[p_best]:.3f}), ours with "
                     f"**{o_best}** ({mine[o_best]:.3f}); {alike} of {len(pairs)} pairs of settings are ordered "
                     f"alike — our trend {verdict}.")
    return lines


def _not_run(name: str, result: dict, labels: set[str]) -> list[str]:
    from inrmotion.evaluate.ablations import TRANSFORMER_ROWS

    lines = [f"- {label}: not run at CPU size (`{RERUN} --only {name} --transformer-rows`)."
             for label in TRANSFORMER_ROWS.get(name, ()) if label not in labels]
    attempts = result["config"].get("gmm_attempts", 3)  # reports before the option fitted with 3
    if name == "gmm" and attempts < 100:
        lines.append(f"- GMM fits with the paper's 100 attempts per component count: not run at CPU size (these "
                     f"fits tried {attempts}; `{RERUN} --only gmm --gmm-attempts 100`).")
    return lines


def _main_comparison() -> list[str]:
    from inrmotion.evaluate.paper_tables import CITATION, MAIN_COMPARISON

    return [f"## The paper's main comparison (HumanAct12, published: {CITATION})", "",
            "Action2Motion recognizer, 60 frames:", "",
            table(["", "FID ↓", "Acc ↑", "Div →", "MM →"], [list(row) for row in MAIN_COMPARISON]),
            "", PAPER_SETTINGS, ""]


def _best(rows: list[dict], metric: str, lower: bool) -> str:
    vals = [(r["rows"]["generated"][metric]["mean"], r["label"]) for r in rows]
    return (min(vals) if lower else max(vals))[1]


def _closest(rows: list[dict], metric: str) -> str:
    """The row whose value is closest to the real row's (diversity / multimodality should match real)."""
    return min(rows, key=lambda r: abs(r["rows"]["generated"][metric]["mean"] - r["real"][metric]["mean"]))["label"]


def _separated(a: dict, b: dict, metric: str) -> bool:
    """True when the two rows' 95% intervals for ``metric`` do not overlap."""
    x, y = a["rows"]["generated"][metric], b["rows"]["generated"][metric]
    return abs(x["mean"] - y["mean"]) > x["ci95"] + y["ci95"]


def _agreement(name: str, rows: list[dict]) -> list[str]:
    lines = []
    groups = {}
    for r in rows:
        groups.setdefault(r["label"].split(",")[0], []).append(r)
    for arch, group in groups.items():
        choice = PAPER_CHOICE[name].get(arch)
        if choice is None or len(group) < 2:
            continue
        by_fid, by_acc = _best(group, "fid", True), _best(group, "accuracy", False)
        best_row = next(r for r in group if r["label"] == by_fid)
        choice_row = next((r for r in group if r["label"] == choice), None)
        if by_fid == choice or (choice_row is not None and choice_row["rows"]["generated"]["fid"]["mean"]
                                == best_row["rows"]["generated"]["fid"]["mean"]):
            verdict = "agrees" if by_fid == choice else f"agrees: {choice} gives the same fit and FID"
        elif choice_row is not None and not _separated(best_row, choice_row, "fid"):
            verdict = "differs, but the 95% intervals overlap: not distinguishable at this size"
        else:
            verdict = "does not agree (intervals separated)"
        line = (f"- {arch}: the paper's setting is **{choice}**; ours is best by FID with **{by_fid}** "
                f"({verdict}), by accuracy with **{by_acc}**, diversity closest to real with "
                f"**{_closest(group, 'diversity')}**.")
        weak = [r["label"] for r in group if r["rows"]["generated"]["accuracy"]["mean"] < 0.5]
        if weak:
            line += (f" Caveat: {', '.join(weak)} reach(es) accuracy < 0.5 — undertrained at this CPU budget, "
                     "so this ordering says little about the setting itself.")
        lines.append(line)
    if name == "gmm":
        lines.append("- The count is where the fit *starts*: collapse detection (A.2) lowers it when a component "
                     "memorises a training code, so large requested counts can end at the same fit (see "
                     "'GMM comps (mean)').")
    return lines


def ablation_markdown(result: dict, published: dict | None = None) -> str:
    """``published``: table key -> the paper's rows (default: inrmotion.evaluate.paper_tables.ABLATIONS)."""
    from inrmotion.evaluate.paper_tables import ABLATIONS, CITATION, NOT_QUOTED, TABLE_NUMBERS

    published = ABLATIONS if published is None else published
    cfg = result["config"]
    flags = "".join([" --transformer-rows" if cfg.get("transformer_rows") else "",
                     f" --gmm-attempts {cfg['gmm_attempts']}" if cfg.get("gmm_attempts", 3) != 3 else "",
                     f" --per-class {cfg['per_class']}" if cfg["per_class"] != 15 else ""])
    out = ["# Ablations (paper Tables 4–7) on a CPU-sized subset of the embedded dataset", "",
           f"Produced by `inrmotion ablations{flags}` in {result['seconds']:.0f} s. Data: "
           f"{result['dataset']['num_sequences']} sequences ({cfg['per_class']} per action of "
           f"{', '.join(cfg['actions'])}; fingerprint `{result['dataset']['fingerprint'][:12]}`). Recognizer "
           f"trained on this subset (training accuracy {result['recognizer_train_accuracy']:.3f}). Decoders: small "
           f"MLP ({cfg['mlp_epochs']} epochs) and small Transformer ({cfg['transformer_epochs']} epochs); "
           f"{cfg['replications']} replications (mean ± 1.96·std/√{cfg['replications']}; the full protocol uses "
           "20). The exact training configs are in the JSON beside this file. Nothing was tuned to match "
           "the paper: every variant changes one setting of the same base config.", ""]
    for name, rows in result["tables"].items():
        out += [f"## {TITLES[name]}", ""]
        body = [["Real (two passes)"] + [cell(rows[0]["real"][m], 3) for m, _ in COLS] + ["–", "–", "–"]]
        for r in rows:
            body.append([r["label"]] + [cell(r["rows"]["generated"][m], 3) for m, _ in COLS]
                        + [f"{r['mpjpe_root_relative_m'] * 100:.1f}", f"{r['gmm_components_mean']:.1f}",
                           f"{r['motion_generated']['jerk_m_s3']['mean']:.0f}"])
        paper = published.get(name, [])
        out.append(table([""] + [h for _, h in COLS] + ["Recon. MPJPE (cm)", "GMM comps (mean)", "Jerk (m/s³)"],
                         body + _published_rows(paper)))
        out += ["", "Agreement with the paper's adopted setting (by our FID):", ""] + _agreement(name, rows)
        out += _not_run(name, result, {r["label"] for r in rows}) + [""]
        source = f"Paper Table {TABLE_NUMBERS[name]} (HumanAct12, {CITATION}, appendix)"
        trend = _trend(rows, paper)
        out += ([f"{source}, against our trend:", ""] + trend if trend else
                [f"{source}: published values not quoted — {NOT_QUOTED}." if not paper else
                 f"{source}: no setting both tables have, so no trend to compare."]) + [""]
    out += _main_comparison()
    return "\n".join(out)
