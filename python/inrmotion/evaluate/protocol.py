"""The evaluation protocol (Action2Motion / ACTOR, paper A.7) over R replications, with the real-data row.

Per replication r:
- real row: two independent random-window passes A, B over the real sequences; FID(A, B), accuracy and
  diversity / multimodality of A, MMS of A against B with a sequence's own window excluded;
- generated row: one motion per real sequence (its action, its length, seed = seed + r·N + i), decoded,
  windowed like the real data; FID(gen, B), accuracy against the intended action, diversity /
  multimodality of gen, MMS of gen against B;
- reconstructed row: the training sequences decoded from their code means (no GMM), windowed like the
  real data, against B: how much of the gap to the real row is the decoder's and how much the GMM's;
- replay row: the training sequences decoded from one draw of their own posteriors (β ~ N(μ_i, σ_i²),
  no GMM): the copying reference, through every measure the generated row goes through;
- motion metrics of the generated motions (full length); the real and reconstructed ones are computed once;
- completeness per length (progress.py) and novelty / data copying (novelty.py) of every row; the GMM
  components dominated by one training sequence, read from the run's gmm/fit_log.json.
Every metric is reported as mean ± 1.96·std/√R.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field

import numpy as np

from inrmotion.errors import UserError
from inrmotion.evaluate import length_bins as LB
from inrmotion.evaluate import metrics as M
from inrmotion.evaluate import detail as DT
from inrmotion.evaluate import motion_metrics as MM
from inrmotion.evaluate import novelty as NV
from inrmotion.evaluate import progress as PG
from inrmotion.evaluate.motion_sets import (MotionSet, cleaned_motion_set, generated_motion_set, real_motion_set,
                                            reconstructed_motion_set, replay_motion_set)
from inrmotion.evaluate.recognizer import Recognizer, windows

FEATURE_METRICS = ("fid", "accuracy", "diversity", "multimodality", "mms")


@dataclass
class EvalConfig:
    replications: int = 20
    diversity_pairs: int = M.DIVERSITY_PAIRS  # S_d
    multimodality_pairs: int = M.MULTIMODALITY_PAIRS  # S_l
    seed: int = 0
    decode_batch: int = 128
    contact_height: float = MM.CONTACT_HEIGHT_M
    slider_seeds: int = 8  # the slider sweep's draws per length (slider_sweep.py); 0 skips it

    def validate(self) -> "EvalConfig":
        if self.replications < 1:
            raise UserError(f"--replications {self.replications}: use at least 1 (the protocol uses 20)")
        if self.diversity_pairs < 1 or self.multimodality_pairs < 1:
            raise UserError("--diversity-pairs / --multimodality-pairs must be positive")
        if self.slider_seeds < 0 or self.slider_seeds == 1:
            raise UserError(f"--slider-seeds {self.slider_seeds}: use 0 (no sweep) or at least 2 (seed pairs)")
        if not 0 <= self.seed <= 0xFFFFFFFF:
            raise UserError(f"--seed {self.seed}: use an integer in [0, 4294967295]")
        return self


def _feature_row(feats, logits, labels, reference, rng, cfg: EvalConfig, exclude=None,
                 mm_per_action: list | None = None, names=None) -> tuple[dict, dict]:
    """One set's feature metrics; with ``mm_per_action`` also appends its per-action multimodality there."""
    div = M.diversity(feats, rng, cfg.diversity_pairs)
    mm, skipped = M.multimodality(feats, labels, rng, cfg.multimodality_pairs)
    if mm_per_action is not None:
        mm_per_action.append({names[c]: v for c, v in mm.per_class.items()})
    row = {"fid": M.fid(feats, reference), "accuracy": M.accuracy(logits, labels), "diversity": div.value,
           "multimodality": mm.value, "mms": M.mms(feats, reference, exclude=exclude)}
    flags = {"diversity_fallback": div.fallback, "multimodality_fallback": mm.fallback,
             "multimodality_skipped_classes": skipped}
    return row, flags


def motion_row(ms: MotionSet, skeleton, fps: float, contact_height: float) -> dict:
    row = {"jerk_m_s3": MM.mean_jerk(ms.joints, fps)}
    if ms.feet is not None:
        row.update(MM.foot_skating(ms.feet, fps, contact_height))
    row.update(MM.ground_penetration(ms.points))
    row.update(MM.bone_length_error(ms.joints, skeleton.parents, skeleton.offsets))
    return row


def _summarise(rows: list[dict]) -> dict:
    out = {}
    for key in rows[0]:
        vals = [r[key] for r in rows if r[key] is not None]
        if vals:
            mean, ci = M.confidence_interval(vals)
            out[key] = {"mean": mean, "ci95": ci}
    return out


def _summarise_buckets(rows: list[dict]) -> dict:
    out = {}
    for name in MM.BUCKETS:
        vals = [r[name]["accuracy"] for r in rows if r[name]["accuracy"] is not None]
        count = rows[0][name]["count"]
        if vals:
            mean, ci = M.confidence_interval(vals)
            out[name] = {"mean": mean, "ci95": ci, "count": count}
        else:
            out[name] = {"mean": None, "ci95": None, "count": count}
    return out


class _WholeMotion:
    """Completeness inputs shared by all rows: the real measures, buckets and time-normalised features."""

    def __init__(self, real: MotionSet, recognizer: Recognizer):
        self.recognizer = recognizer
        self.labels, self.lengths = real.labels, real.lengths
        self.buckets = PG.action_buckets(real.lengths, real.labels)
        self.bidx = PG.bucket_index(real.lengths, real.labels, self.buckets)
        self.measures = PG.set_measures(real)
        self.features = PG.whole_motion_features(recognizer, real.joints)

    def row(self, ms: MotionSet) -> tuple[dict, dict]:
        """(measures, bucket FIDs) of a row index-aligned with the real sequences."""
        feats = PG.whole_motion_features(self.recognizer, ms.joints)
        return PG.set_measures(ms), PG.bucket_fids(feats, self.features, self.bidx, self.labels, self.bidx,
                                                   self.labels)


@dataclass
class _SampledRow:
    """What a row sampled anew in every replication (generated, replay) collects, one entry per replication."""
    rows: list = field(default_factory=list)
    buckets: list = field(default_factory=list)
    per_action: list = field(default_factory=list)
    mm_per_action: list = field(default_factory=list)  # multimodality per action
    motion: list = field(default_factory=list)
    measures: list = field(default_factory=list)  # completeness inputs
    fids: list = field(default_factory=list)
    novelty: list = field(default_factory=list)
    bins: list = field(default_factory=list)  # accuracy / FID per absolute length bin (length_bins.py)
    flags: set = field(default_factory=set)


def _per_action_accuracy(logits, labels, names) -> dict:
    return {names[a]: float((logits.argmax(1)[labels == a] == a).mean()) for a in np.unique(labels)}


def novelty_calibration(run, real: MotionSet, ref, batch: int) -> dict:
    """Novelty's calibration rows, copies by construction (novelty.py): the real training motions' prefixes
    (80 %, 60 % of their frames) and the training code means decoded at 80 % of their lengths — the
    truncation a length-conditional sampler must avoid. Each with its verdict: flagged in every judgeable
    action, or the measure is broken."""
    labels = real.labels
    rows = {f"prefix_{round(100 * f)}": [j[:max(2, int(round(f * j.shape[0])))] for j in real.joints]
            for f in NV.PREFIX_FRACTIONS}
    shorter = np.maximum(2, np.round(NV.SHORTER_CODE_FRACTION * real.lengths)).astype(np.int64)
    rows[f"code_at_{round(100 * NV.SHORTER_CODE_FRACTION)}"] = reconstructed_motion_set(run, batch, shorter).joints
    return {key: ref.summarise([ref.row(joints, labels)]) for key, joints in rows.items()}


def evaluate(run, gmms: dict | None, recognizer: Recognizer, cfg: EvalConfig | None = None, log=print,
             real_set: MotionSet | None = None, fit_log: dict | None = None) -> dict:
    """The full protocol for one trained run with fitted GMMs (``gmms`` None: an ACTOR run, sampled from its
    prior; inrmotion.train.actor_run). Returns the report dict (see report.py).
    ``fit_log``: `inrmotion fit`'s log (default: read from RUN/gmm/fit_log.json when there is one)."""
    cfg = (cfg or EvalConfig()).validate()
    ds = run.dataset
    warnings_out = list(recognizer.check_dataset(ds, recognizer.meta.get("file", "recognizer"), run.path))
    t0 = time.perf_counter()
    real = real_set or real_motion_set(ds)
    labels, lengths, n = real.labels, real.lengths, len(real.labels)
    ranges = MM.action_length_ranges(lengths, labels)
    if n <= cfg.diversity_pairs:
        warnings_out.append(f"only {n} real sequences for S_d = {cfg.diversity_pairs} diversity pairs: diversity "
                            f"is the exact mean over all {n * (n - 1) // 2} distinct pairs instead (docs/evaluation.md)")
    frames = recognizer.num_frames
    recon = reconstructed_motion_set(run, cfg.decode_batch)
    recon_rows, recon_buckets, recon_bins = [], [], []
    real_rows, real_buckets, real_bins, real_flags, real_mm = [], [], [], set(), []
    sampled = {"generated": _SampledRow(), "replay": _SampledRow()}
    # Completeness and novelty: the real / reconstructed parts once, the sampled rows per replication.
    whole = _WholeMotion(real, recognizer)
    ref = NV.NoveltyJudge(real.joints, labels, recon.joints,
                          [s.source for s in ds.sequences] if len(ds.sequences) == n else None, ds.action_names)
    recon_measures, recon_fids = whole.row(recon)
    recon_nov = ref.row(recon.joints, labels)
    floor = recon_nov[0][0]["ratio"]
    calibration = novelty_calibration(run, real, ref, cfg.decode_batch)
    clamped = 0

    def score(key: str, ms: MotionSet, r: int, window_stream: int, row_stream: int) -> None:
        """Feature row, buckets, per-action accuracy, motion metrics, completeness and novelty of one
        replication's sampled set; ``*_stream``: the replication's random streams for windows and the row."""
        out = sampled[key]
        f, lg = recognizer.features(windows(ms.joints, np.random.default_rng([cfg.seed, r, window_stream]), frames))
        row, flags = _feature_row(f, lg, labels, fb, np.random.default_rng([cfg.seed, r, row_stream]), cfg,
                                  mm_per_action=out.mm_per_action, names=ds.action_names)
        out.rows.append(row)
        out.flags.update(k for k, v in flags.items() if v)
        out.buckets.append(MM.bucket_accuracy(lg.argmax(1) == labels, lengths, labels, ranges))
        out.bins.append(LB.length_bin_row(f, lg, labels, lengths, fb))
        out.per_action.append(_per_action_accuracy(lg, labels, ds.action_names))
        out.motion.append(motion_row(ms, ds.skeleton, ds.fps, cfg.contact_height))
        measures, fids = whole.row(ms)
        out.measures.append(measures)
        out.fids.append(fids)
        out.novelty.append(ref.row(ms.joints, ms.labels, floor_ratio=floor))

    close_up = {"generated": [], "generated_clean": [], "extremes": {}}

    def close_up_replication(gen: MotionSet, r: int, fb) -> None:
        """The raw and feet-locked generated set's close-up measures; the locked set's FID and accuracy on
        the raw set's windows (same random streams), so only the clean-up differs."""
        clean = cleaned_motion_set(gen, ds.skeleton, ds.fps)
        raw_row = sampled["generated"].rows[-1]
        fc, lc = recognizer.features(windows(clean.joints, np.random.default_rng([cfg.seed, r, 3]), frames))
        clean_row, _ = _feature_row(fc, lc, labels, fb, np.random.default_rng([cfg.seed, r, 5]), cfg)
        for key, ms, fr in (("generated", gen, raw_row), ("generated_clean", clean, clean_row)):
            close_up[key].append({**DT.close_up_row(ms, ds.skeleton, ds.fps), "fid": fr["fid"],
                                  "accuracy": fr["accuracy"]})
            if r == 0:
                close_up["extremes"][key] = DT.extremes_per_action(ms, ds.fps, ds.action_names)

    for r in range(cfg.replications):
        t_rep = time.perf_counter()
        win_a = windows(real.joints, np.random.default_rng([cfg.seed, r, 1]), frames)
        win_b = windows(real.joints, np.random.default_rng([cfg.seed, r, 2]), frames)
        fa, la = recognizer.features(win_a)
        fb, _ = recognizer.features(win_b)
        row, flags = _feature_row(fa, la, labels, fb, np.random.default_rng([cfg.seed, r, 4]), cfg,
                                  exclude=np.arange(n), mm_per_action=real_mm, names=ds.action_names)
        real_rows.append(row)
        real_flags.update(k for k, v in flags.items() if v)
        real_buckets.append(MM.bucket_accuracy(la.argmax(1) == labels, lengths, labels, ranges))
        real_bins.append(LB.length_bin_row(fa, la, labels, lengths, fb))

        fr, lr = recognizer.features(windows(recon.joints, np.random.default_rng([cfg.seed, r, 6]), frames))
        row, _ = _feature_row(fr, lr, labels, fb, np.random.default_rng([cfg.seed, r, 7]), cfg)
        recon_rows.append(row)
        recon_buckets.append(MM.bucket_accuracy(lr.argmax(1) == labels, lengths, labels, ranges))
        recon_bins.append(LB.length_bin_row(fr, lr, labels, lengths, fb))

        seeds = (cfg.seed + r * n + np.arange(n, dtype=np.int64)) & 0xFFFFFFFF
        gen = generated_motion_set(run, gmms, labels, lengths, seeds, cfg.decode_batch)
        clamped += int((gen.lengths != lengths).sum())
        score("generated", gen, r, window_stream=3, row_stream=5)
        close_up_replication(gen, r, fb)
        rep = replay_motion_set(run, np.random.default_rng([cfg.seed, r, 8]), cfg.decode_batch)
        score("replay", rep, r, window_stream=9, row_stream=10)
        g = sampled["generated"].rows[-1]
        log(f"replication {r + 1}/{cfg.replications}: generated FID {g['fid']:.3f}, accuracy "
            f"{g['accuracy']:.3f} (real FID {real_rows[-1]['fid']:.3f}); {time.perf_counter() - t_rep:.1f} s")
    if clamped:
        warnings_out.append(f"{clamped} generated motions had a real length outside the GMM intervals and were "
                            "clamped into the trained range")
    flags_seen = {"real": real_flags, **{key: out.flags for key, out in sampled.items()}}
    for kind, flags in flags_seen.items():
        if flags:
            warnings_out.append(f"{kind} row used documented small-set fallbacks: {sorted(flags)}")
    real_motion = motion_row(real, ds.skeleton, ds.fps, cfg.contact_height)
    recon_motion = motion_row(recon, ds.skeleton, ds.fps, cfg.contact_height)
    names = list(ds.action_names)
    completeness = {"real": PG.completeness(whole.measures, [whole.measures], labels, lengths, names),
                    "reconstructed": PG.completeness(whole.measures, [recon_measures], labels, lengths, names,
                                                     [recon_fids])}
    completeness["real"]["reference"] = True  # the real medians against themselves: passes by construction
    completeness["real"]["split_half"] = PG.split_half_floor(whole.measures, labels, lengths, names, seed=cfg.seed)
    novelty = {"real": ref.real(), "reconstructed": ref.summarise([recon_nov])}
    for key, out in sampled.items():
        completeness[key] = PG.completeness(whole.measures, out.measures, labels, lengths, names, out.fids)
        novelty[key] = ref.summarise(out.novelty)
    calibration["replay"] = novelty["replay"]
    novelty["calibration"] = calibration
    gen, rep = sampled["generated"], sampled["replay"]
    sweep = None
    if gmms is not None and cfg.slider_seeds:  # ACTOR has no length-conditional sampler to sweep
        from inrmotion.evaluate.slider_sweep import slider_sweep

        sweep = slider_sweep(run, gmms, recognizer, seeds=cfg.slider_seeds, log=log)
    real_clean, recon_clean = (cleaned_motion_set(m, ds.skeleton, ds.fps) for m in (real, recon))
    real_feature = {k: real_rows and float(np.mean([x[k] for x in real_rows])) for k in ("fid", "accuracy")}
    detail = {"rows": {"real": {**DT.close_up_row(real, ds.skeleton, ds.fps), **real_feature},
                       "real_clean": DT.close_up_row(real_clean, ds.skeleton, ds.fps, reference=real),
                       "reconstructed": DT.close_up_row(recon, ds.skeleton, ds.fps, reference=real),
                       "reconstructed_clean": DT.close_up_row(recon_clean, ds.skeleton, ds.fps, reference=real),
                       "generated": _summarise(close_up["generated"]),
                       "generated_clean": _summarise(close_up["generated_clean"])},
              "extremes_per_action": {"real": DT.extremes_per_action(real, ds.fps, ds.action_names),
                                      **close_up["extremes"]},
              "rotation_travelled": DT.rotation_travelled_table(run, gmms),
              "flight": DT.flight_sweep(run, gmms)}
    sampled_collapse = None
    if gmms is not None:
        from inrmotion.evaluate.sampled_collapse import run_sampled_collapse

        sampled_collapse = run_sampled_collapse(run, gmms)
    if fit_log is None:
        fit_log = NV.read_fit_log(getattr(run, "path", None))
    return {
        "format_version": 1,
        "run": str(run.path),
        "decoder": {"architecture": run.config.model.architecture, "composition": run.composition,
                    "preset": run.config.preset, "epoch": run.epoch},
        "dataset": {"name": ds.name, "fingerprint": ds.fingerprint(), "num_sequences": n, "fps": ds.fps,
                    "actions": list(ds.action_names),
                    "length_ranges": {ds.action_names[a]: list(v) for a, v in ranges.items()}},
        "recognizer": {k: recognizer.meta.get(k) for k in
                       ("file", "source", "architecture", "train_accuracy", "dataset_fingerprint", "num_frames",
                        "created")},
        "protocol": {**asdict(cfg), "window_frames": frames,
                     "generation": "one motion per real sequence: its action and length; seed = seed + r*N + i"
                                   + ("; code z ~ N(0, I) + action bias (ACTOR's prior)" if gmms is None else ""),
                     "replay": "one draw beta ~ N(mu_i, sigma_i^2) per real sequence per replication, rng [seed, r, 8]"},
        "rows": {"real": _summarise(real_rows), "reconstructed": _summarise(recon_rows),
                 "generated": _summarise(gen.rows), "replay": _summarise(rep.rows)},
        "length_buckets": {"real": _summarise_buckets(real_buckets),
                           "reconstructed": _summarise_buckets(recon_buckets),
                           "generated": _summarise_buckets(gen.buckets),
                           "replay": _summarise_buckets(rep.buckets)},
        "length_bins": {"real": LB.summarise_bins(real_bins), "reconstructed": LB.summarise_bins(recon_bins),
                        "generated": LB.summarise_bins(gen.bins), "replay": LB.summarise_bins(rep.bins)},
        "accuracy_per_action": {"generated": _summarise(gen.per_action), "replay": _summarise(rep.per_action)},
        "multimodality_per_action": {"real": _summarise(real_mm), "generated": _summarise(gen.mm_per_action),
                                     "replay": _summarise(rep.mm_per_action)},
        "motion": {"real": {k: {"mean": v, "ci95": 0.0} for k, v in real_motion.items()},
                   "reconstructed": {k: {"mean": v, "ci95": 0.0} for k, v in recon_motion.items()},
                   "generated": _summarise(gen.motion), "replay": _summarise(rep.motion)},
        "completeness": completeness,
        "completeness_rule": {"bucket_width": PG.BUCKET_WIDTH, "bucket_min_sequences": PG.BUCKET_MIN_SEQUENCES,
                              "relative_tolerance": PG.RELATIVE_TOLERANCE, "near_zero_floor": PG.NEAR_ZERO_FLOOR,
                              "features": f"recognizer features of the whole motion resampled to {frames} frames"},
        "novelty": novelty,
        "slider_sweep": sweep,
        "close_up": detail,
        "sampled_collapse": sampled_collapse,
        "gmm_components": NV.gmm_domination(fit_log),
        "warnings": warnings_out,
        "seconds": round(time.perf_counter() - t0, 1),
    }
