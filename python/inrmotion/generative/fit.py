"""`inrmotion fit`: representations → Algorithm 1 intervals → one GMM per (action, interval) → GMM JSON.

Representations (paper Sec. 3.3): K posterior samples β ~ N(μ_i, σ_i²) of every training sequence i, each
carrying that sequence's length. Populations count representations, so p_min = K × min_sequences: the K
draws of one sequence are not independent data, and asking for min_sequences distinct sequences keeps every
GMM fitted to a population of motions rather than to a few posteriors (docs/artifacts.md, "Fitting").

`conditioning="length"` fits, instead of intervals, one GMM per action over (β, standardised length) from all
its representations, sampled conditionally on the requested length (docs/sampling.md §4b).
"""

from __future__ import annotations

import re
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from inrmotion.errors import UserError
from inrmotion.generative.gmm import COVARIANCES, GMMConfig, fit_gmm, fit_length_gmm
from inrmotion.generative.gmm_json import CONDITIONINGS
from inrmotion.generative.gmm_json import DTYPES, factor_size, gmm_file_dict, write_json_atomic
from inrmotion.generative.intervals import fit_intervals


# `inrmotion fit`'s defaults (measured: docs/artifacts.md, "Size budget"). Both decoders' posteriors are wide
# (KL 5e-4), and their codes decode best from up to 15 diagonal components per interval; the byte budget only
# bites for --covariance full, where it allows 6 components per 3-interval action, the model ≤ 15 MB.
SHIPPED_COVARIANCE = "diag"
SHIPPED_ACTION_BYTES = 410_000
# `inrmotion fit`'s default: one (β, length) GMM per action, length weight 8, so that short get-ups stand and
# short backflips complete (the fits compared: docs/history/evaluation.md; the shipped results: reports/).
# FitConfig's own default stays Algorithm 1's intervals (the paper's procedure, which the ablations use).
SHIPPED_CONDITIONING = "length"


@dataclass
class FitConfig:
    samples_per_sequence: int = 50  # K
    d_min: int = 30  # minimum interval size (end - start), frames
    min_sequences: int = 20  # p_min = K × min_sequences representations per interval
    d_overlap: int = 10  # lengths shared by consecutive intervals
    dtype: str = "float16"  # storage of means / Cholesky factors (size budget, docs/artifacts.md)
    # Size budget of one gmm/<action>.json: the starting number of components per interval is lowered to
    # fit it (docs/artifacts.md, "Size budget"). None (the library default, e.g. for ablations) keeps
    # gmm.max_components whatever the size; `inrmotion fit` passes SHIPPED_ACTION_BYTES.
    action_bytes: int | None = None
    seed: int = 0
    # "intervals": Algorithm 1; "length": one (β, length) GMM per action, sampled conditionally (§4b)
    conditioning: str = "intervals"
    # "length": ℓ = (L − mean L) / (std L / length_weight); > 1 makes the length weigh more in the mixture's
    # clustering against the D coordinates of β
    length_weight: float = 8.0
    gmm: GMMConfig = field(default_factory=GMMConfig)

    @property
    def p_min(self) -> int:
        return self.samples_per_sequence * self.min_sequences

    def validate(self) -> "FitConfig":
        def bad(flag, problem):
            raise UserError(f"fit: {flag} {problem}")
        if self.samples_per_sequence < 1:
            bad("--samples", f"is {self.samples_per_sequence}; use at least 1 posterior sample per sequence")
        if self.min_sequences < 1:
            bad("--min-sequences", f"is {self.min_sequences}; use at least 1")
        if self.d_min < 0 or not 0 <= self.d_overlap <= self.d_min:
            bad("--d-overlap", f"({self.d_overlap}) must lie in [0, --d-min ({self.d_min})]")
        if self.dtype not in DTYPES:
            bad("--dtype", f"is {self.dtype!r}; use one of {sorted(DTYPES)}")
        if self.action_bytes is not None and self.action_bytes < 1:
            bad("--action-kb", f"is {self.action_bytes}; use a positive budget or 0 for none")
        if self.gmm.covariance not in COVARIANCES:
            bad("--covariance", f"is {self.gmm.covariance!r}; use one of {list(COVARIANCES)}")
        if self.conditioning not in CONDITIONINGS:
            bad("--conditioning", f"is {self.conditioning!r}; use one of {list(CONDITIONINGS)}")
        if not self.length_weight > 0:
            bad("--length-weight", f"is {self.length_weight}; use a positive number")
        if not 0 < self.gmm.max_share <= 1:
            bad("--max-share", f"is {self.gmm.max_share}; use a share in (0, 1]")
        if self.gmm.max_components < 1 or self.gmm.max_attempts < 1:
            bad("--max-components/--max-attempts", "must be at least 1")
        return self


def action_file_name(action: str) -> str:
    """A file-system-safe name for gmm/<action>.json (the manifest maps action names to files)."""
    return re.sub(r"[^A-Za-z0-9_.-]", "_", action) + ".json"


def draw_representations(mu: np.ndarray, logvar: np.ndarray, k: int, seed: int) -> np.ndarray:
    """[N, K, D] posterior samples μ + σ ε."""
    rng = np.random.default_rng(seed)
    eps = rng.standard_normal((mu.shape[0], k, mu.shape[1]))
    return mu[:, None, :] + np.exp(0.5 * logvar)[:, None, :] * eps


def decoder_id(run) -> str:
    return run.config.model.architecture


def component_bytes(beta_dim: int, dtype: str, covariance: str = "full") -> int:
    """Bytes one component takes in the JSON: base64 of the mean and of the packed Cholesky factor (full) or
    the standard deviations (diag), plus the keys."""
    return sum(4 * -(-n * DTYPES[dtype].itemsize // 3) for n in (beta_dim, factor_size(covariance, beta_dim))) + 60


def start_components(cfg: FitConfig, intervals: int, beta_dim: int) -> int:
    """The paper's 15, lowered so that intervals × components fit the per-action byte budget."""
    if cfg.action_bytes is None:
        return cfg.gmm.max_components
    fit = cfg.action_bytes // (intervals * component_bytes(beta_dim, cfg.dtype, cfg.gmm.covariance))
    return int(max(1, min(cfg.gmm.max_components, fit)))


def _fit_info(start: int, end: int, sequences: int, m: int, fit, seconds: float) -> dict:
    return {"start": start, "end": end, "sequences": sequences, "population": fit.population,
            "start_components": m, "components": fit.components, "attempts": fit.attempts,
            "collapsed": fit.collapsed, "mean_collapsed_components": fit.mean_collapsed,
            "dominated_components": fit.dominated, "top_share": fit.top_share, "seconds": round(seconds, 2)}


def _log_fit(log, start: int, end: int, sequences: int, fit, seconds: float) -> None:
    log(f"  [{start:4d}, {end:4d}] {sequences:3d} sequences ({fit.population} representations): "
        f"{fit.components} components after {fit.attempts} attempt(s), top sequence share {fit.top_share:.2f}"
        f"{' (COLLAPSED, kept)' if fit.collapsed else ''}, {seconds:.1f} s")


def length_standardisation(lengths: np.ndarray, weight: float) -> dict:
    """ℓ = (L − mean) / scale with scale = std / weight (1 where all lengths are equal)."""
    std = float(np.std(lengths))
    return {"mean": float(np.mean(lengths)), "scale": (std if std > 0 else 1.0) / weight}


def fit_action_length(reps: np.ndarray, lengths: np.ndarray, cfg: FitConfig, seed: int, log=print):
    """One (β, length) GMM for one action. Each representation carries its sequence's length plus a uniform
    jitter of ±0.5 frame (a length L stands for [L − 0.5, L + 0.5)), so a component on few lengths keeps a
    usable length spread. Returns ([(start, end, GMMFit, info)], standardisation)."""
    n, k, d = reps.shape
    st = length_standardisation(lengths, cfg.length_weight)
    rng = np.random.default_rng(seed)
    jittered = np.repeat(lengths.astype(np.float64), k) + rng.uniform(-0.5, 0.5, n * k)
    ell = (jittered - st["mean"]) / st["scale"]
    m = start_components(cfg, 1, d)
    gmm_cfg = replace(cfg.gmm, max_components=m)
    start = time.perf_counter()
    fit = fit_length_gmm(reps.reshape(-1, d), ell, gmm_cfg, seed=seed, sequences=np.repeat(np.arange(n), k))
    seconds = time.perf_counter() - start
    lo, hi = int(lengths.min()), int(lengths.max())
    _log_fit(log, lo, hi, n, fit, seconds)
    return [(lo, hi, fit, _fit_info(lo, hi, n, m, fit, seconds))], st


def fit_action(reps: np.ndarray, lengths: np.ndarray, cfg: FitConfig, seed: int, log=print) -> list[tuple]:
    """Intervals + GMMs for one action. reps [N, K, D], lengths [N]. Returns [(start, end, GMMFit, info)]."""
    k = reps.shape[1]
    intervals = fit_intervals(lengths, cfg.d_min, cfg.p_min, cfg.d_overlap, counts=k)
    m = start_components(cfg, len(intervals), reps.shape[2])
    gmm_cfg = replace(cfg.gmm, max_components=m)
    if m < cfg.gmm.max_components:
        log(f"  {len(intervals)} intervals: starting from {m} components per interval (size budget "
            f"{cfg.action_bytes / 1000:.0f} kB per action, "
            f"{component_bytes(reps.shape[2], cfg.dtype, cfg.gmm.covariance) / 1000:.1f} kB per component, "
            f"{cfg.gmm.covariance} covariance in {cfg.dtype})")
    out = []
    for i, iv in enumerate(intervals):
        inside = (lengths >= iv.start) & (lengths <= iv.end)
        x = reps[inside].reshape(-1, reps.shape[2])
        start = time.perf_counter()
        fit = fit_gmm(x, gmm_cfg, seed=seed + 1000 * i, sequences=np.repeat(np.flatnonzero(inside), k))
        seconds = time.perf_counter() - start
        _log_fit(log, iv.start, iv.end, int(inside.sum()), fit, seconds)
        out.append((iv.start, iv.end, fit, _fit_info(iv.start, iv.end, int(inside.sum()), m, fit, seconds)))
    return out


def fit_run(run_path: Path, cfg: FitConfig, actions: list[str] | None = None, log=print) -> dict:
    """Fit every action of a run; writes <run>/gmm/<action>.json and <run>/gmm/fit_log.json."""
    from inrmotion.train.run import load_run

    cfg.validate()
    run = load_run(run_path)
    ds = run.dataset
    names = list(ds.action_names)
    chosen = names if actions is None else actions
    unknown = [a for a in chosen if a not in names]
    if unknown:
        raise UserError(f"fit --action: {unknown} not in run {run_path}'s actions ({', '.join(names)})")
    lengths, labels = ds.lengths(), ds.labels()
    mu = run.sequence_mu.double().numpy()
    logvar = run.sequence_logvar.double().numpy()
    reps = draw_representations(mu, logvar, cfg.samples_per_sequence, cfg.seed)
    out_dir = Path(run_path) / "gmm"
    out_dir.mkdir(parents=True, exist_ok=True)
    sigma = np.exp(0.5 * logvar)
    shape = (f"one (beta, length) GMM per action, length weight {cfg.length_weight}" if cfg.conditioning == "length"
             else f"d_min {cfg.d_min}, p_min {cfg.p_min} ({cfg.min_sequences} sequences), d_overlap {cfg.d_overlap}")
    log(f"inrmotion fit: {run_path} ({decoder_id(run)}, beta_dim {run.beta_dim}); K = {cfg.samples_per_sequence}, "
        f"{shape}, {cfg.gmm.covariance} covariance, max share {cfg.gmm.max_share}; "
        f"posterior sigma median {np.median(sigma):.3g}, |mu| mean {np.linalg.norm(mu, axis=1).mean():.3g}")
    report = {"run": str(run_path), "epoch": run.epoch, "config": asdict(cfg), "actions": {}}
    start_all = time.perf_counter()
    for a, name in enumerate(names):
        if name not in chosen:
            continue
        mask = labels == a
        if mask.sum() == 0:
            log(f"{name}: no training sequences, skipped")
            continue
        log(f"{name}: {int(mask.sum())} sequences, lengths {lengths[mask].min()}..{lengths[mask].max()}")
        seed = cfg.seed + 100_000 * a
        if cfg.conditioning == "length":
            fits, st = fit_action_length(reps[mask], lengths[mask], cfg, seed=seed, log=log)
        else:
            fits, st = fit_action(reps[mask], lengths[mask], cfg, seed=seed, log=log), None
        path = out_dir / action_file_name(name)
        data = gmm_file_dict(name, decoder_id(run), run.composition, run.action_mu[a].double().numpy(),
                             [(s, e, f) for s, e, f, _ in fits], dtype=cfg.dtype, where=str(path),
                             length_standardisation=st)
        size = write_json_atomic(path, data)
        report["actions"][name] = {"file": path.name, "bytes": size, "intervals": [info for *_, info in fits]}
    report["seconds"] = round(time.perf_counter() - start_all, 1)
    write_json_atomic(out_dir / "fit_log.json", report)
    total = sum(v["bytes"] for v in report["actions"].values())
    log(f"inrmotion fit: wrote {len(report['actions'])} GMM files ({total / 1e6:.2f} MB) and fit_log.json to "
        f"{out_dir} in {report['seconds']:.0f} s")
    return report
