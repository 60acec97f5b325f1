"""`inrmotion export`: trained + fitted runs → one browser model folder (docs/artifacts.md), atomically.

Everything that can be checked is checked before the first byte is written (runs load, GMMs exist, match
their run and are positive definite); then the folder is built in a temporary sibling, the ONNX graphs are
checked against torch, the size budget is enforced, and only then is it renamed into place.
"""

from __future__ import annotations

import datetime as _dt
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from inrmotion.errors import UserError
from inrmotion.export.files import file_entry, finite_json, staged_folder, write_json
from inrmotion.export.latent_map import latent_map_dict
from inrmotion.export.onnx_export import check_parity, export_decoder
from inrmotion.export.real_samples import real_samples_dict
from inrmotion.generative.fit import action_file_name, decoder_id
from inrmotion.generative.gmm_json import read_gmm_file

FORMAT_VERSION = 1
MB = 1_000_000


@dataclass
class ExportConfig:
    name: str | None = None  # default: the output folder's name
    real_per_action: int = 2
    budget_bytes: int = 15 * MB  # the whole folder
    gmm_budget_bytes: int = 2 * MB  # each gmm/<action>.json
    enforce_budget: bool = True


def action_label(name: str) -> str:
    return name.replace("_", " ").capitalize()


def _check_gmm(run, run_path: Path, action: str, a: int):
    path = run_path / "gmm" / action_file_name(action)
    if not path.is_file():
        raise UserError(f"{path}: run {run_path} has no fitted GMM for action '{action}'; "
                        f"run `inrmotion fit --run {run_path}` before exporting")
    gmm = read_gmm_file(path)  # validates every field, base64 sizes and positive-definite factors
    problems = []
    if gmm.action != action:
        problems.append(f"action is '{gmm.action}', expected '{action}'")
    if gmm.decoder != decoder_id(run):
        problems.append(f"decoder is '{gmm.decoder}', the run's is '{decoder_id(run)}'")
    if gmm.composition != run.composition:
        problems.append(f"composition is '{gmm.composition}', the run's is '{run.composition}'")
    if (gmm.beta_dim, gmm.alpha_dim) != (run.beta_dim, run.alpha_dim):
        problems.append(f"beta/alpha dims {gmm.beta_dim}/{gmm.alpha_dim} != the run's {run.beta_dim}/{run.alpha_dim}")
    elif not np.allclose(gmm.alpha_mean, run.action_mu[a].double().numpy(), rtol=1e-6, atol=1e-6):
        problems.append("alpha_mean differs from the run's action code (fitted on another checkpoint)")
    if problems:
        raise UserError(f"{path}: {'; '.join(problems)}; re-run `inrmotion fit --run {run_path}`")
    return path, gmm


def _load_runs(run_paths: list[Path]):
    from inrmotion.train.run import load_run

    if not run_paths:
        raise UserError("export: no --run given; pass one or more trained and fitted run folders")
    runs = [load_run(p) for p in run_paths]  # corrupt checkpoints / configs fail here, before any write
    ids = [decoder_id(r) for r in runs]
    if len(set(ids)) != len(ids):
        raise UserError(f"export: decoder ids {ids} repeat; pass at most one run per architecture "
                        "(the browser addresses decoders by 'mlp' / 'transformer')")
    fingerprints = {r.dataset.fingerprint() for r in runs}
    if len(fingerprints) > 1:
        raise UserError(f"export: runs {[str(p) for p in run_paths]} were trained on different datasets; "
                        "a model folder holds decoders of one dataset")
    return runs


def _training_entry(run) -> dict:
    s = run.summary or {}
    return {"preset": run.config.preset, "epochs": s.get("epochs", run.epoch), "train_seconds": s.get("train_seconds"),
            "reconstruction": s.get("reconstruction", {}), "run": run.path.name}


def export_model(run_paths, out: Path, cfg: ExportConfig = ExportConfig(), log=print,
                 actor_run: Path | None = None) -> dict:
    """``actor_run``: also ship an ACTOR run as decoder "actor" (export/actor_bundle.py)."""
    run_paths = [Path(p) for p in run_paths]
    out = Path(out)
    runs = _load_runs(run_paths)
    dataset = runs[0].dataset
    actor = None
    if actor_run is not None:
        from inrmotion.export.actor_bundle import load_actor_for_export, write_actor_decoder

        actor = load_actor_for_export(actor_run, dataset)
    labels = dataset.labels()
    actions = [(a, n) for a, n in enumerate(dataset.action_names) if (labels == a).any()]
    gmms = {decoder_id(r): [_check_gmm(r, p, n, a) for a, n in actions] for r, p in zip(runs, run_paths)}
    name = cfg.name or out.name

    with staged_folder(out) as tmp:
        write_json(tmp / "skeleton.json", dataset.skeleton.to_json(fps=dataset.fps), indent=1)
        write_json(tmp / "real_samples.json", real_samples_dict(dataset, cfg.real_per_action))
        decoders = []
        for run in runs:
            rid = decoder_id(run)
            (tmp / rid / "gmm").mkdir(parents=True)
            onnx_rel = f"{rid}/decoder.onnx"
            opset = export_decoder(run.decoder, tmp / onnx_rel, run.code_dim)
            parity = check_parity(run.decoder, tmp / onnx_rel, run.code_dim)
            log(f"  {rid}: decoder.onnx opset {opset}, max |onnx - torch| "
                + ", ".join(f"T={n}: {d:.1e}" for n, d in parity.items()))
            gmm_entries = {}
            for path, gmm in gmms[rid]:
                rel = f"{rid}/gmm/{path.name}"
                shutil.copyfile(path, tmp / rel)  # byte for byte what `fit` wrote and validated
                gmm_entries[gmm.action] = {**file_entry(tmp, rel), "intervals": len(gmm.intervals),
                                           "components": sum(len(iv["weights"]) for iv in gmm.intervals),
                                           "min_length": min(s for s, _ in gmm.spans),
                                           "max_length": max(e for _, e in gmm.spans)}
            map_rel = f"{rid}/latent_map.json"  # the latent map: PCA of the training codes (docs/sampling.md §7)
            write_json(tmp / map_rel, latent_map_dict(run, {g.action: g for _, g in gmms[rid]}))
            decoders.append({
                "id": rid, "label": {"mlp": "MLP", "transformer": "Transformer"}.get(rid, rid),
                "architecture": run.config.model.architecture, "composition": run.composition,
                "code_dim": run.code_dim, "beta_dim": run.beta_dim, "alpha_dim": run.alpha_dim,
                "num_joints": dataset.skeleton.num_joints, "output_dim": 3 + 6 * dataset.skeleton.num_joints,
                "onnx": {**file_entry(tmp, onnx_rel), "opset": opset, "inputs": ["code", "t"], "outputs": ["motion"],
                         "parity_max_abs": {str(n): d for n, d in parity.items()}},
                "gmm": gmm_entries, "latent_map": file_entry(tmp, map_rel), "training": _training_entry(run)})
        if actor is not None:
            decoders.append(write_actor_decoder(tmp, actor, actions, _training_entry(actor), log))
        ranges = {}
        for d in decoders:
            for act, e in d["gmm"].items():
                lo, hi = ranges.get(act, (e["min_length"], e["max_length"]))
                ranges[act] = (min(lo, e["min_length"]), max(hi, e["max_length"]))
        manifest = {
            "format_version": FORMAT_VERSION, "name": name,
            "created": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
            "dataset": {"name": dataset.name, "fingerprint": dataset.fingerprint(), "fps": float(dataset.fps),
                        "num_sequences": len(dataset.sequences)},
            "skeleton": file_entry(tmp, "skeleton.json"),
            "real_samples": file_entry(tmp, "real_samples.json"),
            "actions": [{"name": n, "label": action_label(n), "min_length": ranges[n][0], "max_length": ranges[n][1]}
                        for _, n in actions],
            "decoders": decoders,
        }
        write_json(tmp / "manifest.json", manifest, indent=1)
        sizes = check_budget(tmp, cfg)
    log(f"inrmotion export: {out} ({len(decoders)} decoder(s), {len(actions)} actions, "
        f"{sizes['total'] / MB:.2f} MB; largest GMM file {sizes['largest_gmm'] / MB:.2f} MB)")
    return finite_json(manifest)


def check_budget(folder: Path, cfg: ExportConfig) -> dict:
    files = [p for p in folder.rglob("*") if p.is_file()]
    total = sum(p.stat().st_size for p in files)
    gmm_files = [p for p in files if p.parent.name == "gmm"]
    largest = max(gmm_files, key=lambda p: p.stat().st_size, default=None)
    largest_bytes = largest.stat().st_size if largest else 0
    if cfg.enforce_budget:
        if largest_bytes > cfg.gmm_budget_bytes:
            raise UserError(f"{largest.relative_to(folder)}: {largest_bytes / MB:.2f} MB exceeds the "
                            f"{cfg.gmm_budget_bytes / MB:.1f} MB per-action budget; refit with fewer components "
                            "(--max-components) or float16 (--dtype float16), or pass --no-budget")
        if total > cfg.budget_bytes:
            raise UserError(f"export: the folder would be {total / MB:.2f} MB, over the {cfg.budget_bytes / MB:.1f} MB "
                            "budget; refit with fewer components or pass --no-budget; nothing was written")
    return {"total": total, "largest_gmm": largest_bytes}
