"""`inrmotion export`, the test vectors (`inrmotion vectors`, `inrmotion actor-vectors`) and the native decoder
benchmark (`inrmotion bench decode`, added to the bench command that train/cli.py defines)."""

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

    v = sub.add_parser("vectors", help="write tests/vectors/: PRNG, GMM-format and sampling-edge cases for the "
                                       "TypeScript tests, and with --model the model's own")
    v.add_argument("--model", default=None, help="exported model folder (omit to write the model-free files only)")
    v.add_argument("--out", default="tests/vectors", help="folder (default tests/vectors)")
    v.set_defaults(func=cmd_vectors)

    a = sub.add_parser("actor-vectors", help="write tests/vectors/actor_prior.json: ACTOR's prior draws")
    a.add_argument("--out", default="tests/vectors", help="folder (default tests/vectors)")
    a.set_defaults(func=cmd_actor_vectors)

    _add_bench_decode(sub)


def cmd_vectors(args) -> int:
    from inrmotion.export.vectors import write_vectors

    written = write_vectors(Path(args.out), Path(args.model) if args.model else None)
    print(f"wrote {', '.join(written)} to {args.out}")
    return 0


def cmd_actor_vectors(args) -> int:
    from inrmotion.export.actor_vectors import write_actor_vectors

    print(f"wrote {write_actor_vectors(Path(args.out))}")
    return 0


def _add_bench_decode(sub) -> None:
    """`inrmotion bench decode`: the native onnxruntime timings beside the browser's (export/bench_decode.py),
    as one more `what` of the bench command, with its own flags."""
    bench = sub.choices["bench"]
    bench.add_argument("--model", default="public/models/default", help="decode: the exported model folder")
    bench.add_argument("--run", action="append", default=None,
                       help="decode: run folder a decoder was exported from (repeat)")
    bench.add_argument("--variants", default=None, help="decode: folder for the graph variants (also timed natively)")
    bench.add_argument("--repeats", type=int, default=120, help="decode: timed repeats (default 120)")
    bench.add_argument("--serve", action="store_true", help="decode: time blocks on request (stdin/stdout JSON lines)")
    what = next(a for a in bench._actions if a.dest == "what")
    what.help = (what.help or "") + "; decode (native onnxruntime on an exported model, --run per decoder)"
    others = bench.get_default("func")

    def cmd_bench(args) -> int:
        if args.what != "decode":
            return others(args)
        from inrmotion.errors import UserError

        if not args.run:
            raise UserError("bench decode: pass --run RUN for each decoder of --model (the runs it was exported from)")
        from inrmotion.export.bench_decode import run

        run(Path(args.model), [Path(r) for r in args.run], Path(args.variants) if args.variants else None,
            args.repeats, Path(args.out) if args.out else None, args.serve)
        return 0

    bench.set_defaults(func=cmd_bench)
