"""`inrmotion export`."""

from __future__ import annotations

from pathlib import Path


def cmd_export(args) -> int:
    from inrmotion.outputs import check_model_folder_out

    inputs = [*args.run, *([args.actor_run] if args.actor_run else [])]
    check_model_folder_out(args.out, inputs, force=args.force, replace_shipped=args.replace_shipped)  # before torch
    from inrmotion.export.bundle import MB, ExportConfig, export_model

    cfg = ExportConfig(name=args.name, real_per_action=args.real_per_action,
                       budget_bytes=int(args.budget_mb * MB), enforce_budget=not args.no_budget)
    export_model(args.run, Path(args.out), cfg, actor_run=args.actor_run)
    return 0


def register(sub) -> None:
    p = sub.add_parser("export", help="write a browser model folder: ONNX decoders, GMM JSON, manifest")
    p.add_argument("--run", action="append", required=True, help="fitted run folder (repeat: one per decoder)")
    p.add_argument("--out", required=True,
                   help="new model folder, e.g. public/models/my-model (the app opens it as ?model=my-model)")
    p.add_argument("--force", action="store_true",
                   help="replace --out when it already holds an exported model (never anything else)")
    p.add_argument("--replace-shipped", action="store_true",
                   help="allow --out public/models/default, the shipped model tracked in git (npm run train)")
    p.add_argument("--actor-run", default=None, help="also ship this ACTOR run (the baseline) as decoder 'actor'")
    p.add_argument("--name", default=None, help="model name in manifest.json (default: the folder name)")
    p.add_argument("--real-per-action", type=int, default=2, help="real sequences per action in real_samples.json")
    p.add_argument("--budget-mb", type=float, default=15.0, help="size budget of the whole folder (MB)")
    p.add_argument("--no-budget", action="store_true", help="do not enforce the size budgets")
    p.set_defaults(func=cmd_export)
