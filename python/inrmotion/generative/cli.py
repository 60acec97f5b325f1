"""`inrmotion fit`, `inrmotion generate` and `inrmotion complete`."""

from __future__ import annotations

from pathlib import Path


def cmd_fit(args) -> int:
    from inrmotion.generative.fit import FitConfig, fit_run
    from inrmotion.generative.gmm import GMMConfig

    cfg = FitConfig(samples_per_sequence=args.samples, d_min=args.d_min, min_sequences=args.min_sequences,
                    d_overlap=args.d_overlap, dtype=args.dtype, seed=args.seed,
                    conditioning=args.conditioning, length_weight=args.length_weight,
                    action_bytes=int(args.action_kb * 1000) if args.action_kb > 0 else None,
                    gmm=GMMConfig(max_components=args.max_components, max_attempts=args.max_attempts,
                                  covariance=args.covariance, threads=args.threads,
                                  max_share=args.max_share))
    fit_run(Path(args.run), cfg, actions=args.action)
    return 0


def cmd_generate(args) -> int:
    from inrmotion.errors import UserError
    from inrmotion.generative.generate import generate
    from inrmotion.generative.motion_files import SHEET, motion_sheet, numbered, save_motion
    from inrmotion.train.run import load_run

    if args.count < 1:
        raise UserError(f"--count {args.count}: use a positive number of motions")
    paths = numbered(Path(args.out), args.count)  # a bad extension fails before the run loads
    from inrmotion.outputs import check_file_out

    for path in paths:  # every file of --count before the first is written
        check_file_out(path, force=args.force)
    run = load_run(Path(args.run))
    if paths[0].suffix.lower() == SHEET:
        results = [generate(Path(args.run), args.action, args.length, args.seed + i, run=run) for i in range(args.count)]
        motion_sheet(paths[0], results, run.dataset.skeleton)
        print(f"inrmotion generate: {args.action}, seeds {args.seed}..{args.seed + args.count - 1}, raw and cleaned "
              f"-> {paths[0]}")
        return 0
    for i, path in enumerate(paths):
        result = generate(Path(args.run), args.action, args.length, args.seed + i, run=run)
        save_motion(path, result, run.dataset.skeleton)
        m = result["metadata"]
        # Under length conditioning the "interval" is the action's whole trained range: not worth a mention.
        picked = (f"interval {m['interval']}, component {m['component']}" if m.get("conditioning") != "length"
                  else f"length-conditional GMM, component {m['component']}")
        print(f"inrmotion generate: {m['action']}, {m['length']} frames, seed {m['seed']} -> {picked}; "
              f"joints {tuple(result['joints'].shape)} -> {path}")
    return 0


def cmd_complete(args) -> int:
    from inrmotion.errors import UserError
    from inrmotion.generative.complete import complete, observed_from_bvh, observed_from_dataset
    from inrmotion.generative.motion_files import check_out, save_motion
    from inrmotion.outputs import check_file_out

    if (args.bvh is None) == (args.sequence is None):
        raise UserError("give the observed motion as --bvh CLIP.bvh or --sequence INDEX (one of them)")
    if args.length < 1:
        raise UserError(f"--length {args.length}: use a positive number of frames")
    check_file_out(check_out(Path(args.out)), force=args.force)  # before the run loads
    if args.bvh is not None and not Path(args.bvh).is_file():
        raise UserError(f"--bvh {args.bvh}: file not found")
    from inrmotion.train.run import load_run

    run = load_run(Path(args.run))
    if args.bvh is not None:
        obs = observed_from_bvh(Path(args.bvh), run.dataset.skeleton, run.dataset.fps, args.frames)
    else:
        ds = run.dataset
        if args.dataset_seed is not None and args.dataset_seed != run.config.dataset_seed:
            from inrmotion.evaluate.completion import held_out_sequences

            ds, _ = held_out_sequences(run, args.dataset_seed, 0)
        obs = observed_from_dataset(ds, args.sequence, args.frames)
    result = complete(run, obs, args.length, action=args.action, steps=args.steps, seed=args.seed)
    save_motion(Path(args.out), result, run.dataset.skeleton)
    m = result["metadata"]
    ranked = ", ".join(f"{a} {v:.4g}" for a, v in m["ranking"][:3])
    print(f"inrmotion complete: frames {m['observed'][0]}:{m['observed'][1]} of {m['source']} -> {m['action']} "
          f"(loss {m['loss']:.4g}{'; best: ' + ranked if args.action is None else ''}), {m['length']} frames "
          f"-> {args.out}")
    return 0


def register(sub) -> None:
    from inrmotion.generative.fit import SHIPPED_ACTION_BYTES, SHIPPED_CONDITIONING, SHIPPED_COVARIANCE, FitConfig
    from inrmotion.generative.gmm_json import CONDITIONINGS
    from inrmotion.generative.gmm import COVARIANCES, GMMConfig

    d, g = FitConfig(), GMMConfig()
    p = sub.add_parser("fit", help="fit the length-conditional GMMs of a trained run (writes RUN/gmm/)")
    p.add_argument("--run", required=True, help="run folder, e.g. runs/default-mlp")
    p.add_argument("--samples", type=int, default=d.samples_per_sequence,
                   help=f"K posterior samples per training sequence (default {d.samples_per_sequence})")
    p.add_argument("--d-min", type=int, default=d.d_min, help=f"minimum interval size in frames (default {d.d_min})")
    p.add_argument("--min-sequences", type=int, default=d.min_sequences,
                   help=f"p_min = K × this many sequences per interval (default {d.min_sequences})")
    p.add_argument("--d-overlap", type=int, default=d.d_overlap,
                   help=f"lengths shared by consecutive intervals (default {d.d_overlap})")
    p.add_argument("--max-components", type=int, default=g.max_components,
                   help=f"components to start from (default {g.max_components})")
    p.add_argument("--max-attempts", type=int, default=g.max_attempts,
                   help=f"seeds per component count before reducing it (default {g.max_attempts})")
    p.add_argument("--covariance", choices=COVARIANCES, default=SHIPPED_COVARIANCE,
                   help="component covariances: full (the paper's) or diag (2·beta_dim values per component, so "
                        f"many more components fit the size budget; default {SHIPPED_COVARIANCE})")
    p.add_argument("--conditioning", choices=CONDITIONINGS, default=SHIPPED_CONDITIONING,
                   help="intervals: Algorithm 1 (one GMM per length interval); length: one GMM over (beta, length) "
                        f"per action, sampled conditionally on the length (docs/sampling.md; default {SHIPPED_CONDITIONING})")
    p.add_argument("--length-weight", type=float, default=d.length_weight,
                   help=f"--conditioning length: weight of the standardised length against beta (default {d.length_weight})")
    p.add_argument("--max-share", type=float, default=g.max_share,
                   help="collapse test: largest share of a component's responsibility one training sequence may "
                        f"carry (default {g.max_share})")
    p.add_argument("--dtype", default=d.dtype, help=f"stored dtype, float32 or float16 (default {d.dtype})")
    p.add_argument("--action-kb", type=float, default=SHIPPED_ACTION_BYTES / 1000,
                   help=f"size budget per gmm/<action>.json in kB; lowers the starting components "
                        f"(default {SHIPPED_ACTION_BYTES / 1000:.0f}; 0 = none, always start from --max-components)")
    p.add_argument("--seed", type=int, default=d.seed)
    p.add_argument("--threads", type=int, default=g.threads, help=f"BLAS threads (default {g.threads})")
    p.add_argument("--action", action="append", help="fit only this action (repeatable)")
    p.set_defaults(func=cmd_fit)

    q = sub.add_parser("generate", help="sample one motion from a fitted run (reference sampler)")
    q.add_argument("--run", required=True)
    q.add_argument("--action", required=True)
    q.add_argument("--length", type=int, required=True, help="frames (clamped into the trained range, with a warning)")
    q.add_argument("--seed", type=int, default=0)
    q.add_argument("--out", required=True,
                   help="output file, format from the extension: .npz (joints, rotations, root, motion, fps, "
                        "metadata), .bvh or .glb (animated armature; docs/artifacts.md, 'Motion files'), or .png: a "
                        "contact sheet of all --count motions, each as decoded and cleaned")
    q.add_argument("--force", action="store_true", help="replace --out files that already exist")
    q.add_argument("--count", type=int, default=1,
                   help="motions to write, seeds --seed, --seed+1, …; several get an index suffix: "
                        "motion_000.bvh, motion_001.bvh, … (default 1)")
    q.set_defaults(func=cmd_generate)

    c = sub.add_parser("complete", help="fit a sequence code to observed frames of a clip (decoder frozen) and "
                                        "decode the whole motion at any length")
    c.add_argument("--run", required=True, help="run folder, e.g. reports/shipped-runs/default-mlp")
    c.add_argument("--bvh", help="the observed clip, a BVH on the run's skeleton (any unit and frame rate)")
    c.add_argument("--sequence", type=int, help="instead of --bvh: this sequence of the run's dataset (testing)")
    c.add_argument("--dataset-seed", type=int,
                   help="with --sequence: the run's dataset rebuilt with this seed (other windows, speeds and "
                        "style noise: sequences the run never saw); default the run's own (a training sequence)")
    c.add_argument("--frames", default="0:30",
                   help="observed frames START:END, end exclusive, at the run's fps (default 0:30)")
    c.add_argument("--length", type=int, required=True, help="frames of the completed motion, from frame 0")
    c.add_argument("--action", help="the clip's action; default: fit every action's code and keep the best")
    c.add_argument("--steps", type=int, default=300, help="optimisation steps (default 300)")
    c.add_argument("--seed", type=int, default=0, help="seed of the code noise during the fit (default 0)")
    c.add_argument("--out", required=True, help="output file: .bvh, .glb or .npz (as generate --out)")
    c.add_argument("--force", action="store_true", help="replace --out if it exists")
    c.set_defaults(func=cmd_complete)
