"""Writing an evaluation: the JSON (everything) and a Markdown table (what people read)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from inrmotion.atomic import atomic_write_text  # noqa: F401  (comparison.py and ablations.py import it from here)

FEATURE_COLUMNS = [("fid", "FID ↓", 3), ("accuracy", "Accuracy ↑", 3), ("diversity", "Diversity →", 3),
                   ("multimodality", "Multimodality →", 3), ("mms", "MMS →", 3)]
MOTION_COLUMNS = [("jerk_m_s3", "Jerk (m/s³)", 1), ("foot_skating_m_s", "Foot skating (m/s)", 3),
                  ("contact_fraction", "Contact fraction", 3), ("penetration_m", "Penetration (m)", 4),
                  ("penetrating_frames", "Frames > 1 cm below", 3),
                  ("bone_length_error_max_m", "Bone-length error max (m)", "e")]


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
    nov = (result.get("novelty") or {}).get("generated")
    if nov and "ratio" in nov["summary"]:
        v = nov["summary"]["ratio"]["mean"]
        dec = (nov.get("decoded") or {}).get("summary", {}).get("ratio")
        shown = f"{v:.3f}" + ("" if dec is None else f" / {dec['mean']:.3f} (decoder space)")
        ok = nov["bar"]["ratio_ok"] if nov["bar"]["ratio_ok"] is not None else v >= nov["bar"]["ratio_bar"]
        out.append((f"novelty ratio ≥ {nov['bar']['ratio_bar']}", shown, ok))
        per = nov["ratio_per_action"]
        if per:
            worst = min(per, key=lambda k: per[k]["mean"])
            which = "judgeable action" if "decoded" in nov else "action"
            out.append((f"novelty ratio ≥ {nov['bar']['per_action_bar']} in every {which}",
                        f"min {per[worst]['mean']:.3f} ({worst})", not nov["bar"]["actions_below"]))
    sweep = result.get("slider_sweep")
    if sweep:
        acts = sweep["actions"]
        over = sum(len(a["plausibility_over_bar"]) for a in acts.values())
        total = sum(a["lengths"] for a in acts.values())
        out.append((f"drawn codes ≤ {sweep['plausibility_bar']}× as far from the data as at trained lengths, at "
                    "every slider length", f"{total - over}/{total} lengths", over == 0))
        near = max(acts.items(), key=lambda kv: kv[1]["near_identical_mean"])
        out.append(("near-identical seed pairs ≤ 5 % (every action)",
                    f"max {near[1]['near_identical_mean']:.2f} ({near[0]})", near[1]["near_identical_mean"] <= 0.05))
        judged = [a["completion"] for a in acts.values() if (a.get("completion") or {}).get("judged_lengths")]
        if judged:
            below = sum(len(c["lengths_below_bar"]) for c in judged)
            total = sum(c["judged_lengths"] for c in judged)
            out.append(("samples complete their action in ≥ 90 % of draws at every judged slider length",
                        f"{total - below}/{total} lengths", below == 0))
    comp = (result.get("completeness") or {}).get("generated")
    if comp and comp.get("fraction_passing") is not None:
        out.append(("completeness cells passing (no bar yet)",
                    f"{comp['fraction_passing']:.3f} ({comp['cells_passing']}/{comp['cells_total']})", None))
    out.append(("FID (no bar: as low as possible)", f"{g['fid']['mean']:.3f} vs real {r['fid']['mean']:.3f}", None))
    return out


RECONSTRUCTED_LABEL = "Reconstructed (training code means, no GMM)"
REPLAY_LABEL = "Replay (training posteriors β ~ N(μᵢ, σᵢ²), no GMM)"


def _row_labels(result: dict, real: str, generated: str) -> list[tuple[str, str]]:
    """Table rows in order; reports written before the reconstructed / replay rows existed have none."""
    rows = [("real", real)]
    if "reconstructed" in result["rows"]:
        rows.append(("reconstructed", RECONSTRUCTED_LABEL))
    rows.append(("generated", generated))
    if "replay" in result["rows"]:
        rows.append(("replay", REPLAY_LABEL))
    return rows


COMPLETENESS_MEASURES = [("root_height_change_m", "Root height Δ (m)", 2),
                         ("root_rotation_travelled_deg", "Root rotation travelled (°)", 0),
                         ("heading_change_deg", "Heading Δ (°)", 0), ("root_displacement_m", "Root displacement (m)", 2)]
COMPLETENESS_ROWS = [("reconstructed", "Reconstructed"), ("generated", "Generated"), ("replay", "Replay")]


def _num(v, digits) -> str:
    """``v`` with ``digits`` decimals, "–" for None, and no "-0" for values that round to zero."""
    if v is None:
        return "–"
    text = f"{v:.{digits}f}"
    return text.lstrip("-") if float(text) == 0 else text


def _verdict(v: dict, digits, with_real: bool = True) -> str:
    if v.get("median") is None:
        return "–"
    mark = "✓" if v["pass"] else "**✗**"
    real = (f"{_num(v['real_median'], digits)} [{_num(v['real_q25'], digits)}, {_num(v['real_q75'], digits)}] → "
            if with_real else "")
    return f"{real}{_num(v['median'], digits)} {mark}"


def completeness_markdown(result: dict) -> list[str]:
    comp = result.get("completeness")
    if not comp:
        return []
    out = ["", "## Completeness per length (whole motions)", "",
           "Whole-motion action-progress measures per action × length bucket (each action's real lengths in "
           f"buckets of ≈ {100 * result['completeness_rule']['bucket_width']:.0f} % width with ≥ "
           f"{result['completeness_rule']['bucket_min_sequences']} real sequences): a cell passes when the row's "
           f"median is within {100 * result['completeness_rule']['relative_tolerance']:.0f} % of the real median, "
           "or, where the real median is near zero, inside the real IQR or within the measure's floor "
           "(docs/evaluation.md, \"Completeness per length\"). FID: the row vs the real motions on recognizer "
           "features of the time-normalised whole motion (real vs itself: 0).", ""]
    rows = []
    for key, label in COMPLETENESS_ROWS:
        c = comp.get(key)
        if not c:
            continue
        frac = c["fraction_passing"]
        rows.append([label, f"{_num(frac, 3)} ({c['cells_passing']}/{c['cells_total']})"]
                    + [_num(c["pass_fraction_per_measure"][m], 2) for m, _, _ in COMPLETENESS_MEASURES]
                    + [cell(c.get("fid_pooled"), 3), cell(c.get("fid_bucket_mean"), 3)])
    floor = (comp.get("real") or {}).get("split_half")
    if floor:
        rows.insert(0, [f"Real split-half (the floor: half of a cell's real sequences against the other half, "
                        f"{floor['splits']} halvings)", _num(floor["fraction_passing"], 3)]
                    + [_num(floor["pass_fraction_per_measure"][m], 2) for m, _, _ in COMPLETENESS_MEASURES]
                    + ["–", "–"])
    out.append(table(["", "Cells passing"] + [h for _, h, _ in COMPLETENESS_MEASURES]
                     + ["FID whole motion (pooled)", "FID per bucket (mean)"], rows))
    if floor:
        out += ["", "Real data itself passes only the floor's share of cells: a row above it passes cells by "
                    "reproducing the cell's own sequences (replay, reconstructions), not by completing new "
                    "motions; read the generated row against the floor, not against 1."]
    checks = comp["generated"].get("shortest_bucket", {})
    if checks:
        out += ["", "Shortest bucket of the actions where truncation shows (real median [IQR] → row median):", ""]
        rows = []
        for action, chk in checks.items():
            digits = dict((m, d) for m, _, d in COMPLETENESS_MEASURES)[chk["measure"]]
            label = dict((m, h) for m, h, _ in COMPLETENESS_MEASURES)[chk["measure"]]
            row = [f"{action} {chk['lengths'][0]}–{chk['lengths'][1]} frames", label,
                   f"{_num(chk['real_median'], digits)} [{_num(chk['real_q25'], digits)}, {_num(chk['real_q75'], digits)}]"]
            for key, _ in COMPLETENESS_ROWS:
                other = comp.get(key, {}).get("shortest_bucket", {}).get(action)
                row.append(_verdict(other, digits, with_real=False) if other else "–")
            rows.append(row)
        out.append(table(["Bucket", "Measure", "Real"] + [lab for _, lab in COMPLETENESS_ROWS], rows))
    gen = comp["generated"]
    out += ["", "### Generated vs real per action and length bucket", "",
            "Each cell: real median [q25, q75] → generated median (all replications pooled), ✓ pass / ✗ fail.", ""]
    rows = []
    for c in gen["cells"]:
        rows.append([c["action"], f"{c['lengths'][0]}–{c['lengths'][1]}", str(c["count"])]
                    + [_verdict(c["measures"][m], dg) for m, _, dg in COMPLETENESS_MEASURES]
                    + [cell(c.get("fid"), 2)])
    out.append(table(["Action", "Frames", "n"] + [h for _, h, _ in COMPLETENESS_MEASURES] + ["FID"], rows))
    return out


NOVELTY_COLUMNS = [("median_nn_m", "Median NN distance (cm)"), ("ratio", "Ratio to real LOPO"),
                   ("min_ratio_per_action", "Min ratio per action"), ("c_t", "C_T (z)"),
                   ("normalised_ratio", "Normalised ratio"), ("copied_fraction", "Copied fraction")]
CALIBRATION_LABELS = {"prefix_80": "Prefixes: first 80 % of each training motion",
                      "prefix_60": "Prefixes: first 60 % of each training motion",
                      "code_at_80": "Training code means decoded at 80 % of their lengths",
                      "replay": "Replay of the training posteriors"}


def _novelty_rows(nov: dict, labels, space: str | None) -> list[list[str]]:
    rows = []
    for key, label in labels:
        entry = nov.get(key)
        if entry is None or (space and space not in entry):
            continue
        s = (entry[space] if space else entry)["summary"]
        vals = []
        for m, _ in NOVELTY_COLUMNS:
            e = s.get(m)
            if m == "median_nn_m" and e:
                e = {"mean": 100 * e["mean"], "ci95": 100 * e["ci95"]}
            vals.append(cell(e, 2 if m in ("median_nn_m", "c_t") else 3))
        rows.append([label] + vals)
    return rows


def novelty_markdown(result: dict) -> list[str]:
    nov = result.get("novelty")
    if not nov:
        return []
    lopo = "unjudgeable" in nov.get("real", {})
    out = ["", "## Novelty (data-copying test)", "",
           "Nearest training sequence of the same action per motion: root-relative joints, the smaller of the "
           "best-fitting window of the training sequence at its own frame rate (every prefix included) and the "
           "training sequence resampled to the motion's length; mean per-joint distance. Ratio = median NN "
           "distance / the real sequences' median leave-one-performance-out NN distance (a real sequence's "
           "nearest sequence from another source clip; < 1: closer to the training data than a new performance "
           "is; bar ≥ 0.9 overall, ≥ 0.8 per judgeable action). C_T: Meehan et al.'s Mann–Whitney z-score "
           "against the same reference, weighted over actions (< −3: copying). Copied fraction: nearer to a "
           "training sequence than its own reconstruction error (docs/evaluation.md, \"Novelty\").", ""]
    if not lopo:  # a report written before leave-one-performance-out
        out[4] = out[4].replace("leave-one-performance-out NN distance (a real sequence's nearest sequence "
                                "from another source clip; ", "leave-one-out NN distance (")
    labels = [("real", "Real (leave-one-performance-out)" if lopo else "Real (leave-one-out)"),
              ("reconstructed", RECONSTRUCTED_LABEL), ("generated", "Generated"), ("replay", REPLAY_LABEL)]
    out.append(table([""] + [h for _, h in NOVELTY_COLUMNS], _novelty_rows(nov, labels, None)))
    if any("decoded" in (nov.get(k) or {}) for k, _ in labels):
        out += ["", "Against the training motions' **reconstructions** (decoder space: the same measure with the "
                    "reconstructions from the code means as the training set and as the reference; a training "
                    "code decoded again sits at 0 here, however far the decoder's reconstruction is from the "
                    "motion):", ""]
        out.append(table([""] + [h for _, h in NOVELTY_COLUMNS], _novelty_rows(nov, labels, "decoded")))
    if nov.get("real", {}).get("unjudgeable"):
        out += ["", f"Cannot be judged (one source performance, no held-out performance to compare with): "
                    f"{', '.join(nov['real']['unjudgeable'])}. They are left out of every ratio above."]
    same = nov.get("real", {}).get("summary", {}).get("nn_same_clip_fraction")
    if same:
        out += ["", f"Real sequences whose nearest other sequence (plain leave-one-out) comes from the same source "
                    f"clip: {same['mean']:.3f} — why the reference leaves the whole performance out."]
    cal = nov.get("calibration")
    if cal:
        out += ["", "**Calibration** — rows that are copies by construction; each must be flagged (ratio < "
                    "0.8 or z < −3, in either space) in every judgeable action, or the measure is broken:", ""]
        crow = []
        for key, entry in cal.items():
            v = entry["verdict"]
            crow.append([CALIBRATION_LABELS.get(key, key), cell(entry["summary"].get("ratio"), 3),
                         cell((entry.get("decoded") or {}).get("summary", {}).get("ratio"), 3),
                         "yes" if v["holds"] else f"NO — missed in {', '.join(v['missed_in'])}"])
        out.append(table(["copy row", "ratio (data)", "ratio (decoder space)", "flagged in every judgeable action"],
                         crow))
    per = [(key, label) for key, label in labels[1:] if key in nov and nov[key].get("ratio_per_action")]
    if per:
        names = list(nov[per[0][0]]["ratio_per_action"])
        out += ["", "Ratio per action" + (" (judgeable actions; data / decoder space):" if lopo else ":"), ""]
        out.append(table([""] + names, [[label.split(" (")[0]] + [_pair_cell(nov[key], n) for n in names]
                                        for key, label in per]))
    return out


def _pair_cell(entry: dict, name: str) -> str:
    data = cell(entry["ratio_per_action"].get(name), 2)
    dec = (entry.get("decoded") or {}).get("ratio_per_action", {}).get(name)
    return data if dec is None else f"{data} / {cell(dec, 2)}"


def domination_markdown(result: dict) -> list[str]:
    if "gmm_components" not in result:
        return []
    dom = result["gmm_components"]
    out = ["", "## GMM components dominated by one training sequence", ""]
    if not dom:
        return out + ["No `gmm/fit_log.json` in the run: —."]

    def show(v):
        return "—" if v is None else str(v)

    rows = [[name, str(a["intervals"]), str(a["components"]), show(a["dominated_components"])]
            for name, a in dom["actions"].items()]
    rows.append(["**all**", "", str(dom["components"]), show(dom["dominated_components"])])
    return out + ["From `inrmotion fit`'s log (`dominated_components` per interval; — where the log predates it).",
                  "", table(["Action", "Intervals", "Components", "Dominated by one sequence"], rows)]


def sampled_collapse_markdown(result: dict) -> list[str]:
    sc = result.get("sampled_collapse")
    if not sc:
        return []
    out = ["", "## Collapse tests on the sampled distribution (dominance by performance)", "",
           "The fit's tests above run on the fitted (β, ℓ) mixture and count sequences with a strict > 0.5. These "
           "run on what the sampler draws: at every integer length, a component the sampler picks ≥ 1 % of the "
           "time whose bounded conditional mean lies within the collapse threshold of a training code "
           "(mean-collapsed), and a component whose responsibility for the training codes (at their own lengths) "
           "comes for ≥ 0.5 from one source performance (dominated; actions with one performance cannot be "
           "judged) (evaluate/sampled_collapse.py).", ""]
    rows = []
    for name, a in sc["actions"].items():
        if not a.get("tested"):
            continue
        dom = "cannot be judged (1 performance)" if not a["judgeable"] else str(len(a["dominated_components"]))
        rows.append([name, str(a["components"]), str(a["performances"]), str(len(a["mean_collapsed_components"])), dom])
    rows.append(["**all**", str(sc["components"]), "", str(sc["mean_collapsed_components"]),
                 f"{sc['dominated_components']} of {sc['components_in_judgeable_actions']} (judgeable actions)"])
    return out + [table(["Action", "Components", "Performances", "Mean-collapsed at some length",
                         "Dominated by one performance"], rows)]


def length_bins_markdown(result: dict) -> list[str]:
    """Accuracy and FID per absolute length bin (evaluate/length_bins.py); absent in older reports."""
    bins = result.get("length_bins")
    if not bins:
        return []
    names = list(bins["real"])
    out = ["", "## Accuracy / FID per absolute length (frames; every action pooled)", ""]
    rows = [[label] + [f"{cell(bins[key][n]['accuracy'], 3)} / {cell(bins[key][n]['fid'], 2)}" for n in names]
            for key, label in _row_labels(result, "Real", "Generated")]
    out.append(table([""] + [f"{n} (n={bins['real'][n]['count']})" for n in names], rows))
    return out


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
    out += length_bins_markdown(result)
    per_action = result.get("accuracy_per_action", {}).get("generated")
    if per_action:
        out += ["", "## Generated accuracy per action", ""]
        names = list(per_action)
        acc_rows = [["Generated"] + [cell(per_action[n], 2) for n in names]]
        replay = result["accuracy_per_action"].get("replay")
        if replay:
            acc_rows.append(["Replay"] + [cell(replay.get(n), 2) for n in names])
        out.append(table([""] + names, acc_rows))
    mm = result.get("multimodality_per_action")
    if mm:
        out += ["", "## Multimodality per action (real: two passes' windows; → real)", ""]
        names = list(mm["real"])
        out.append(table([""] + names, [[label] + [cell(mm[key].get(n), 2) for n in names]
                                        for key, label in (("real", "Real"), ("generated", "Generated"),
                                                           ("replay", "Replay")) if mm.get(key)]))
    out += ["", "## Motion metrics (full-length motions)", ""]
    rows = []
    for key, label in _row_labels(result, "Real", "Generated"):
        rows.append([label] + [cell(result["motion"][key].get(m), dg) for m, _, dg in MOTION_COLUMNS])
    out.append(table([""] + [h for _, h, _ in MOTION_COLUMNS], rows))
    out += completeness_markdown(result)
    out += novelty_markdown(result)
    if result.get("slider_sweep"):
        from inrmotion.evaluate.slider_sweep import render_markdown

        out += ["", render_markdown(result["slider_sweep"], "every length the app offers").rstrip()]
    if result.get("close_up"):
        from inrmotion.evaluate.detail import render_markdown as close_up_markdown

        out += ["", close_up_markdown(result["close_up"]).rstrip()]
    out += domination_markdown(result)
    out += sampled_collapse_markdown(result)
    out += ["", "## Quality bar (shipped defaults)", ""]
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


def _complete_cell(res: dict, key: str) -> str:
    c = (res.get("completeness") or {}).get(key)
    if not c or c.get("fraction_passing") is None:
        return "–"
    return f"{c['fraction_passing']:.2f} ({c['cells_passing']}/{c['cells_total']})"


def _novelty_cell(res: dict, key: str) -> str:
    """The data-space ratio, and the decoder-space one after a slash where the report has it."""
    n = (res.get("novelty") or {}).get(key)
    if not n:
        return "–"
    dec = (n.get("decoded") or {}).get("summary", {}).get("ratio")
    return cell(n["summary"].get("ratio"), 2) + ("" if dec is None else f" / {cell(dec, 2)}")


def decoder_label(dec: dict) -> str:
    """A results row's name: the baseline by its own name (docs/evaluation.md, "ACTOR"), ours as INR-Motion."""
    if dec["architecture"] == "actor":
        return f"ACTOR baseline ({dec['preset']})"
    return f"INR-Motion {dec['architecture']} ({dec['preset']})"


def dataset_caption(d: dict) -> str:
    """The results tables' dataset: 'Embedded set (DeepMimic + CMU clips, N sequences, A actions)', or the
    dataset's own name for HumanAct12 / BVH runs."""
    what = "Embedded set (DeepMimic + CMU clips, " if d["name"] == "deepmimic" else f"Dataset {d['name']} ("
    return f"{what}{d['num_sequences']} sequences, {len(d['actions'])} actions)"


def summary_markdown(results: list[dict]) -> str:
    """The short results table (ours vs the real row; the paper's HumanAct12 numbers labelled as such)."""
    cols = [("fid", 3), ("accuracy", 3), ("diversity", 3), ("multimodality", 3), ("mms", 3)]
    has_new = any("novelty" in r for r in results)
    lopo = any("unjudgeable" in (r.get("novelty") or {}).get("real", {}) for r in results)
    real_extra = ["reference", "1 (LOPO)" if lopo else "1 (LOO)"] if has_new else ["–", "–"]
    rows = [["Real data (two passes)"] + [cell(results[0]["rows"]["real"][m], d) for m, d in cols] + real_extra]
    for res in results:
        dec = res["decoder"]
        rows.append([decoder_label(dec)]
                    + [cell(res["rows"]["generated"][m], d) for m, d in cols]
                    + [_complete_cell(res, "generated"), _novelty_cell(res, "generated")])
        if "replay" in res["rows"]:
            rows.append(["↳ replay of its training posteriors"]
                        + [cell(res["rows"]["replay"][m], d) for m, d in cols]
                        + [_complete_cell(res, "replay"), _novelty_cell(res, "replay")])
    novelty_head = "Novelty ratio (data / decoder space) →1" if lopo else "Novelty ratio →1"
    novelty_text = ("median distance to the nearest training sequence (any window of it, or all of it "
                    "resampled) over a real sequence's to the nearest other performance, in judgeable actions; "
                    "then the same against the training reconstructions (< 1: copying)" if lopo else
                    "median distance to the nearest training sequence over the real leave-one-out one "
                    "(< 1: copying)")
    text = [f"{dataset_caption(results[0]['dataset'])}, our recognizer, "
            f"{results[0]['protocol']['replications']} replications (mean ± 95% CI); details in "
            "reports/<run>.md and docs/evaluation.md.", "",
            table(["", "FID ↓", "Accuracy ↑", "Diversity →", "Multimodality →", "MMS →",
                   "Complete (cells passing) ↑", novelty_head], rows), "",
            "Complete: fraction of (action, length bucket, measure) cells whose whole-motion measure matches the "
            "real median; novelty ratio: " + novelty_text + "; replay: training posteriors decoded directly, the "
            "copying reference.", "",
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
