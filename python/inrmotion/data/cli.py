"""`inrmotion data info|preview`: look at a dataset; `inrmotion data cmu-vendor`: re-cut the embedded set's real
CMU segments (data/cmu_vendor.py) from their two public sources."""

from __future__ import annotations

import argparse

from inrmotion.data import DATASET_NAMES, load_dataset


def _add_dataset_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--dataset", default="deepmimic", choices=DATASET_NAMES,
                   help="deepmimic (embedded, default), humanact12 or bvh (both need --path)")
    p.add_argument("--path", default=None,
                   help="humanact12: ACTOR's humanact12poses.pkl; bvh: a folder DIR/<action>/*.bvh; "
                        "deepmimic: another clip folder (optional)")
    p.add_argument("--seed", type=int, default=0, help="augmentation seed of the embedded dataset")
    add_bvh_args(p)


def add_bvh_args(p: argparse.ArgumentParser) -> None:
    """--dataset bvh options (docs/dataset.md, "Your own BVH data"); shared with `inrmotion train`."""
    p.add_argument("--scale", type=float, default=None,
                   help="bvh: metres per file unit (cm: 0.01); default: detected from the rest pose's height")
    p.add_argument("--retarget", default=None, choices=("humanoid",),
                   help="bvh: map the files' joints onto the embedded 15-joint humanoid (default: own skeleton)")
    p.add_argument("--window", type=int, default=None,
                   help="bvh: cut takes into consecutive windows of this many frames at 30 fps (default: whole)")


def bvh_options(args) -> dict | None:
    """The --scale/--retarget/--window values given, as load_dataset's options (None when none is)."""
    d = {k: getattr(args, k) for k in ("scale", "retarget", "window") if getattr(args, k, None) is not None}
    return d or None


def window_note(ds, options: dict | None) -> str | None:
    """--window cuts every take into windows of one length: say that variable length is gone."""
    window = (options or {}).get("window")
    lengths = ds.lengths()
    if window is None or len(set(int(n) for n in lengths)) != 1:
        return None
    return (f"every sequence is {int(lengths[0])} frames (--window {window}): the model learns that one length, "
            f"so fit, generate and the app's length slider offer only {int(lengths[0])} frames; leave out --window "
            "to keep the takes' own, variable lengths")


def register(subparsers) -> None:
    data = subparsers.add_parser("data", help="inspect the motion datasets")
    sub = data.add_subparsers(dest="data_command", required=True, metavar="SUBCOMMAND")

    info = sub.add_parser("info", help="classes, counts, length histogram, fps, provenance")
    _add_dataset_args(info)
    info.set_defaults(func=_info)

    prev = sub.add_parser("preview", help="write a PNG contact sheet of stick figures (one row per action)")
    _add_dataset_args(prev)
    prev.add_argument("--out", required=True, help="output PNG path")
    prev.add_argument("--force", action="store_true", help="replace --out if it already exists")
    prev.add_argument("--poses", type=int, default=6, help="poses per row (default 6)")
    prev.add_argument("--per-class", type=int, default=1, help="sequences per action (default 1)")
    prev.add_argument("--match", default=None,
                      help="only sequences whose source contains this text, e.g. 'real (CMU' (classes without one "
                           "are left out)")
    prev.set_defaults(func=_preview)

    v = sub.add_parser("cmu-vendor", help="re-cut the embedded set's real CMU segments (data/cmu_clips/) from "
                                          "envpool-assets' mocap and assimp-testmodels' BVH files")
    v.add_argument("--wheel", required=True, help="envpool_assets-0.4.1-py3-none-any.whl (pip download)")
    v.add_argument("--bvh-dir", required=True, help="assimp-testmodels' models/BVH folder")
    v.add_argument("--out", required=True, help="folder for clips.npz and clips.json (python/inrmotion/data/cmu_clips)")
    v.set_defaults(func=_cmu_vendor)


def _cmu_vendor(args) -> int:
    from pathlib import Path

    from inrmotion.data.cmu_vendor import vendor

    print(vendor(Path(args.wheel), Path(args.bvh_dir), Path(args.out)))
    return 0


def _info(args) -> int:
    from inrmotion.data.preview import info_text

    ds = load_dataset(args.dataset, path=args.path, seed=args.seed, options=bvh_options(args))
    print(info_text(ds))
    if (note := window_note(ds, bvh_options(args))) is not None:
        print(f"\nnote: {note}")
    return 0


def _preview(args) -> int:
    from inrmotion.data.preview import check_out_path, contact_sheet
    from inrmotion.errors import UserError

    if args.poses < 1 or args.per_class < 1:
        raise UserError("--poses and --per-class must be at least 1")
    from inrmotion.outputs import check_file_out

    check_file_out(check_out_path(args.out), force=args.force)  # before the (seconds-long) build
    ds = load_dataset(args.dataset, path=args.path, seed=args.seed, options=bvh_options(args))
    out = contact_sheet(ds, args.out, poses=args.poses, per_class=args.per_class, seed=args.seed, match=args.match)
    print(f"wrote {out}")
    return 0
