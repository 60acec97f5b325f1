"""The paper's ablations at CPU size → reports/ablations.md (+ .json).

    inrmotion ablations [--only gmm --only logvar ...]   (or `python -m inrmotion.evaluate.ablations`, the same)

Tables (Cervantes et al. 2022): 4 log-variance init 1 / 0 / −10 for MLP and Transformer, 5 number of GMM
components 1 / 3 / 5 / 10 / 15, 6 temporal mini-batch R5 / R10 / C5 / C60, 7 composition concat / add.
Scale (so that the whole script fits ~12 minutes on 2 shared cores): 6 actions × 15 sequences of the
embedded set, small decoders, a fixed number of epochs, 5 replications, a recognizer trained on the subset.
The numbers are ours on another dataset; trends, not values, are comparable with the paper.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from inrmotion.evaluate.ablation_runs import fit_gmms, mean_components, subset_dataset, train_in_memory
from inrmotion.evaluate.protocol import EvalConfig, evaluate
from inrmotion.evaluate.report import atomic_write_text

TABLES = ("logvar", "gmm", "temporal", "composition")
# The paper's Transformer rows of Tables 6 and 7 (it reports both decoders): run with --transformer-rows.
TRANSFORMER_ROWS = {"temporal": ("Transformer, C5", "Transformer, C60"),
                    "composition": ("Transformer, add", "Transformer, concat")}


@dataclass
class AblationConfig:
    out: Path = Path("reports/ablations.md")
    only: list[str] | None = None
    replications: int = 5
    actions: list[str] = field(default_factory=lambda: ["walk", "run", "jump", "kick", "punch", "backflip"])
    per_class: int = 15
    # Calibrated under the team's load (2 shared cores, load average ~7, 1 thread): MLP R5 ~0.16 s/epoch,
    # C60 ~1.3 s/epoch, Transformer C30 ~0.5 s/epoch on 90 sequences.
    mlp_epochs: int = 200
    transformer_epochs: int = 100
    recognizer_epochs: int = 40
    gmm_components: tuple[int, ...] = (1, 3, 5, 10, 15)  # Table 5's rows
    recognizer_batch: int = 16  # 90 sequences: batch 64 gave only 80 steps and 0.88 training accuracy
    transformer_rows: bool = False  # TRANSFORMER_ROWS: not run at CPU size so far
    gmm_attempts: int = 3  # seeds per component count; the paper's procedure tries 100 (GMMConfig.max_attempts)
    seed: int = 0


def mlp_config(cfg: AblationConfig, **model):
    from inrmotion.train.presets import get_preset

    c = get_preset("default-mlp")
    c.preset, c.epochs, c.time_budget_s, c.threads, c.seed = "ablation-mlp", cfg.mlp_epochs, None, 1, cfg.seed
    c.model.beta_dim = c.model.alpha_dim = 64
    c.model.time_dim, c.model.hidden = 128, [512, 256, 256, 128]
    c.optim.decoder_batch = 60
    for k, v in model.items():
        setattr(c.model if hasattr(c.model, k) else c, k, v)
    return c


def transformer_config(cfg: AblationConfig, **model):
    from inrmotion.train.presets import get_preset

    c = get_preset("default-transformer")
    c.preset, c.epochs, c.time_budget_s, c.threads, c.seed = "ablation-transformer", cfg.transformer_epochs, None, 1, cfg.seed
    c.model.beta_dim = c.model.alpha_dim = 64
    c.model.time_dim, c.model.d_model, c.model.layers, c.model.feedforward = 64, 64, 2, 256
    c.optim.decoder_batch = 60
    for k, v in model.items():
        setattr(c.model if hasattr(c.model, k) else c, k, v)
    return c


def fit_config(components: int | None = None, attempts: int = 3):
    from inrmotion.generative.fit import FitConfig
    from inrmotion.generative.gmm import GMMConfig

    # Smaller than `inrmotion fit` (K = 20, 8 sequences per interval) to suit 20 sequences per action.
    g = GMMConfig(max_components=components or 15, max_attempts=attempts)
    return FitConfig(samples_per_sequence=20, d_min=30, min_sequences=8, d_overlap=10, dtype="float32", gmm=g)


class Ablations:
    def __init__(self, cfg: AblationConfig, log=print, dataset=None):
        from inrmotion.data import load_dataset
        from inrmotion.evaluate.motion_sets import real_motion_set
        from inrmotion.evaluate.recognizer_train import RecognizerTrainConfig, train_recognizer

        self.cfg, self.log, self.t0 = cfg, log, time.perf_counter()
        base = dataset if dataset is not None else load_dataset("deepmimic")
        self.dataset = subset_dataset(base, cfg.actions, cfg.per_class)
        self.real = real_motion_set(self.dataset)
        self.recognizer = train_recognizer(self.dataset, RecognizerTrainConfig(epochs=cfg.recognizer_epochs,
                                                                           batch_size=cfg.recognizer_batch,
                                                                           seed=cfg.seed), log=lambda *_: None)
        log(f"ablations: {len(self.dataset)} sequences of {', '.join(cfg.actions)}; recognizer training accuracy "
            f"{self.recognizer.meta['train_accuracy']:.3f} ({time.perf_counter() - self.t0:.0f} s)")
        self.runs: dict[str, tuple] = {}
        self.rows: dict[str, dict] = {}

    def run(self, key: str, train_cfg):
        if key not in self.runs:
            t = time.perf_counter()
            run, summary = train_in_memory(train_cfg, self.dataset)
            self.runs[key] = (run, summary, round(time.perf_counter() - t, 1))
            self.log(f"  trained {key}: {summary['epochs']} epochs, {self.runs[key][2]} s, MPJPE root-relative "
                     f"{summary['reconstruction']['mpjpe_root_relative_m'] * 100:.2f} cm")
        return self.runs[key]

    def row(self, key: str, train_cfg, components: int | None = None) -> dict:
        name = f"{key}|gmm{components or 'auto'}"
        if name in self.rows:
            return self.rows[name]
        run, summary, seconds = self.run(key, train_cfg)
        gmms, info = fit_gmms(run, fit_config(components, self.cfg.gmm_attempts))
        res = evaluate(run, gmms, self.recognizer, EvalConfig(replications=self.cfg.replications, seed=self.cfg.seed),
                       log=lambda *_: None, real_set=self.real)
        self.rows[name] = {"rows": res["rows"], "motion_generated": res["motion"]["generated"],
                           "buckets": res["length_buckets"]["generated"], "epochs": summary["epochs"],
                           "train_seconds": seconds, "mpjpe_root_relative_m":
                               summary["reconstruction"]["mpjpe_root_relative_m"],
                           "gmm_components_mean": mean_components(info), "real": res["rows"]["real"],
                           "real_motion": res["motion"]["real"]}
        g = res["rows"]["generated"]
        self.log(f"  {name}: FID {g['fid']['mean']:.3f}, acc {g['accuracy']['mean']:.3f}, div "
                 f"{g['diversity']['mean']:.3f}, MM {g['multimodality']['mean']:.3f} "
                 f"({time.perf_counter() - self.t0:.0f} s total)")
        return self.rows[name]

    # The four tables: list of (label, row) -------------------------------------------------------------
    def logvar(self):
        out = []
        for arch, make in (("MLP", mlp_config), ("Transformer", transformer_config)):
            for lv in (1.0, 0.0, -10.0):
                key = f"{arch.lower()}-lv{lv:g}-{'concat' if arch == 'MLP' else 'add'}-" \
                      f"{'R5' if arch == 'MLP' else 'C30'}"
                out.append((f"{arch}, log σ² init {lv:g}", self.row(key, make(self.cfg, logvar_init=lv))))
        return out

    def gmm(self):
        return [(f"MLP, {k} component{'s' if k > 1 else ''}",
                 self.row("mlp-lv1-concat-R5", mlp_config(self.cfg, logvar_init=1.0), components=k))
                for k in self.cfg.gmm_components]

    def temporal(self):
        out = []
        for mode, n in (("random", 5), ("random", 10), ("consecutive", 5), ("consecutive", 60)):
            tag = f"{'R' if mode == 'random' else 'C'}{n}"
            key = "mlp-lv1-concat-R5" if tag == "R5" else f"mlp-lv1-concat-{tag}"
            out.append((f"MLP, {tag}", self.row(key, mlp_config(self.cfg, logvar_init=1.0, temporal=mode, frames=n))))
        if self.cfg.transformer_rows:
            for label in TRANSFORMER_ROWS["temporal"]:
                n = int(label.split("C")[-1])
                out.append((label, self.row(f"transformer-lv-10-add-C{n}", transformer_config(
                    self.cfg, logvar_init=-10.0, temporal="consecutive", frames=n))))
        return out

    def composition(self):
        return [(f"MLP, {comp}", self.row("mlp-lv1-concat-R5" if comp == "concat" else "mlp-lv1-add-R5",
                                          mlp_config(self.cfg, logvar_init=1.0, composition=comp)))
                for comp in ("concat", "add")] + [
            (label, self.row("transformer-lv-10-add-C30" if label.endswith("add") else "transformer-lv-10-concat-C30",
                             transformer_config(self.cfg, logvar_init=-10.0, composition=label.split(", ")[1])))
            for label in (TRANSFORMER_ROWS["composition"] if self.cfg.transformer_rows else ())]


def run_ablations(cfg: AblationConfig, log=print, dataset=None) -> dict:
    from inrmotion.evaluate.ablation_report import ablation_markdown

    chosen = cfg.only or list(TABLES)
    bad = [t for t in chosen if t not in TABLES]
    if bad:
        from inrmotion.errors import UserError

        raise UserError(f"--only {bad}: unknown table; choose from {', '.join(TABLES)}")
    ab = Ablations(cfg, log, dataset)
    tables = {}
    for t in TABLES:
        if t in chosen:
            log(f"table: {t}")
            tables[t] = getattr(ab, t)()
    result = {"config": {k: (str(v) if isinstance(v, Path) else v) for k, v in asdict(cfg).items()},
              "dataset": {"name": ab.dataset.name, "num_sequences": len(ab.dataset),
                          "fingerprint": ab.dataset.fingerprint()},
              "recognizer_train_accuracy": ab.recognizer.meta["train_accuracy"],
              "train_configs": {k: r[0].config.to_dict() for k, r in ab.runs.items()},
              "tables": {t: [{"label": label, **row} for label, row in rows] for t, rows in tables.items()},
              "seconds": round(time.perf_counter() - ab.t0, 1)}
    out = Path(cfg.out)
    atomic_write_text(out.with_suffix(".json"), json.dumps(result, indent=2) + "\n")
    atomic_write_text(out, ablation_markdown(result))
    log(f"ablations: wrote {out} and {out.with_suffix('.json')} in {result['seconds']:.0f} s")
    return result


def main(argv=None) -> int:
    """`python -m inrmotion.evaluate.ablations` is `inrmotion ablations` (one parser: inrmotion/cli.py)."""
    from inrmotion.cli import run_module

    return run_module("inrmotion.evaluate.ablations", argv)

if __name__ == "__main__":
    sys.exit(main())
