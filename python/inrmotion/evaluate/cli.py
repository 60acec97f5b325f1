"""`inrmotion recognizer train`, `inrmotion evaluate`, `inrmotion ablations`, `inrmotion comparison` and
`inrmotion report`: every evaluation tool, one parser each (the `python -m inrmotion.evaluate.<module>` entries
run these, inrmotion/cli.py's MODULE_COMMANDS)."""

from __future__ import annotations

import time
from pathlib import Path


def _setup(threads: int) -> None:
    import torch

    torch.set_flush_denormal(True)
    # One thread by default: the GRU's small matmuls lose to spin-waiting threads on the shared 2 cores.
    torch.set_num_threads(threads)


def default_recognizer_path(dataset_name: str) -> Path:
    return Path("reports") / f"recognizer-{dataset_name}.pt"


def cmd_recognizer_train(args) -> int:
    from inrmotion.evaluate.recognizer import save_recognizer
    from inrmotion.evaluate.recognizer_train import RecognizerTrainConfig, train_recognizer

    from inrmotion.errors import UserError
    from inrmotion.outputs import check_file_out

    if args.out and Path(args.out).suffix == ".json":
        raise UserError(f"--out {args.out}: the recognizer is a .pt file (its .json description is written beside "
                        "it); give a name ending in .pt")
    if args.out:  # before anything loads; the default name depends on the dataset, checked once it is known
        for path in (Path(args.out), Path(args.out).with_suffix(".json")):
            check_file_out(path, force=args.force)
    _setup(args.threads)
    if args.run:
        from inrmotion.train.run import load_run

        dataset = load_run(args.run).dataset
    else:
        from inrmotion.data import load_dataset

        dataset = load_dataset(args.dataset, args.dataset_path, args.dataset_seed)
    out = Path(args.out) if args.out else default_recognizer_path(dataset.name)
    if not args.out:
        for path in (out, out.with_suffix(".json")):  # before the (minutes-long) training
            check_file_out(path, force=args.force, flag="recognizer")
    cfg = RecognizerTrainConfig(**_given(args, ("epochs", "batch_size", "lr", "seed")))
    rec = train_recognizer(dataset, cfg)
    save_recognizer(rec, out)
    print(f"inrmotion recognizer train: {dataset.name} ({len(dataset)} sequences, fingerprint "
          f"{rec.meta['dataset_fingerprint'][:12]}), training accuracy {rec.meta['train_accuracy']:.4f}, "
          f"{rec.meta['train_seconds']:.0f} s -> {out} (+ {out.with_suffix('.json').name})")
    return 0


def cmd_evaluate(args) -> int:
    from inrmotion.evaluate.motion_sets import check_gmms, load_run_gmms
    from inrmotion.evaluate.protocol import EvalConfig, evaluate
    from inrmotion.evaluate.recognizer import load_recognizer
    from inrmotion.evaluate.report import write_report
    from inrmotion.train.actor_run import is_actor_run, load_any_run
    from inrmotion.outputs import check_file_out

    name = args.name or Path(args.run).name
    for suffix in (".json", ".md"):  # before anything loads: the protocol takes minutes
        check_file_out(Path(args.out) / f"{name}{suffix}", force=args.force, flag="report")
    _setup(args.threads)
    cfg = EvalConfig(**_given(args, ("replications", "seed", "diversity_pairs", "multimodality_pairs"))).validate()
    start = time.perf_counter()
    run = load_any_run(args.run)
    gmms = None  # ACTOR samples its prior N(0, I): no GMMs
    if not is_actor_run(args.run):
        gmms = load_run_gmms(args.run, list(run.dataset.action_names), run.dataset.labels())
        check_gmms(gmms, run)
    rec_path = Path(args.recognizer) if args.recognizer else default_recognizer_path(run.dataset.name)
    if not rec_path.is_file():  # the recognizer must be trained on this run's dataset: --run says which
        from inrmotion.errors import UserError

        raise UserError(f"{rec_path}: recognizer not found; train one on this run's dataset with "
                        f"`inrmotion recognizer train --run {args.run} --out {rec_path}` (minutes on 2 cores), "
                        "or pass --recognizer FILE")
    recognizer = load_recognizer(rec_path)
    recognizer.check_dataset(run.dataset, str(rec_path), args.run)  # fail before any sampling
    result = evaluate(run, gmms, recognizer, cfg)
    js, md = write_report(result, Path(args.out), name, title=args.title)
    for w in result["warnings"]:
        print(f"warning: {w}")
    g, r = result["rows"]["generated"], result["rows"]["real"]
    frac = result["completeness"]["generated"]["fraction_passing"]
    complete = "–" if frac is None else f"{frac:.2f}"
    nov = result["novelty"]["generated"]["summary"].get("ratio")
    ratio = "–" if nov is None else f"{nov['mean']:.2f}"
    print(f"inrmotion evaluate: {args.run}: FID {g['fid']['mean']:.3f} (real {r['fid']['mean']:.3f}), accuracy "
          f"{g['accuracy']['mean']:.3f} (real {r['accuracy']['mean']:.3f}), complete {complete} of cells, "
          f"novelty ratio {ratio} -> {js}, {md} "
          f"({time.perf_counter() - start:.0f} s)")
    return 0


# The ablation tables (evaluate/ablations.py's TABLES; tests/python/test_cli_one.py checks they agree):
# listed here so that parsing imports no torch.
ABLATION_TABLES = ("logvar", "gmm", "temporal", "composition")


def cmd_ablations(args) -> int:
    from inrmotion.outputs import check_file_out

    out = Path(args.out)
    if args.from_json:  # only re-render the Markdown: no training, and the JSON is an input, not an output
        check_file_out(out, force=args.force)
        from inrmotion.atomic import atomic_write_text
        from inrmotion.evaluate.ablation_report import ablation_markdown

        atomic_write_text(out, ablation_markdown(_read_json(args.from_json)))
        print(f"inrmotion ablations: {args.from_json} -> {out}")
        return 0
    for path in (out, out.with_suffix(".json")):  # before the (tens of minutes of) training
        check_file_out(path, force=args.force)
    _setup(args.threads)
    from inrmotion.evaluate.ablations import AblationConfig, run_ablations

    run_ablations(AblationConfig(out=out, only=args.only, replications=args.replications,
                                 transformer_rows=args.transformer_rows,
                                 **_given(args, ("gmm_attempts", "per_class"))))
    return 0


def cmd_comparison(args) -> int:
    from inrmotion.outputs import check_file_out

    check_file_out(Path(args.out), force=args.force)
    from inrmotion.atomic import atomic_write_text
    from inrmotion.evaluate.comparison import comparison_markdown

    results = [_read_json(f) for f in args.results]
    atomic_write_text(Path(args.out), comparison_markdown(results, args.results))
    print(f"inrmotion comparison: wrote {args.out}")
    return 0


def cmd_report(args) -> int:
    from inrmotion.outputs import check_file_out

    check_file_out(Path(args.out), force=args.force)
    from inrmotion.atomic import atomic_write_text
    from inrmotion.evaluate.report import summary_markdown

    atomic_write_text(Path(args.out), summary_markdown([_read_json(f) for f in args.results]))
    print(f"inrmotion report: wrote {args.out}")
    return 0


def _read_json(path: str):
    import json

    from inrmotion.errors import UserError

    try:
        return json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise UserError(f"{path}: not found; pass an evaluation JSON (reports/<run>.json)") from None
    except (OSError, UnicodeDecodeError, ValueError) as err:
        raise UserError(f"{path}: not readable JSON ({err}); pass the file `inrmotion evaluate` wrote") from None


def _given(args, names) -> dict:
    """The flags the user gave (None: not given): the config dataclass keeps the one copy of each default."""
    return {n: getattr(args, n) for n in names if getattr(args, n) is not None}


def register(sub) -> None:
    # No config import here: EvalConfig and RecognizerTrainConfig live beside torch code, and parsing must not
    # import torch (a fast --help). Their defaults are stated in the help texts, which
    # tests/python/test_cli_messages.py checks against the dataclasses.
    r = sub.add_parser("recognizer", help="the evaluation's motion recognizer (feature extractor)")
    rsub = r.add_subparsers(dest="recognizer_command", required=True, metavar="ACTION")
    t = rsub.add_parser("train", help="train the Action2Motion-style GRU recognizer on a real dataset")
    t.add_argument("--dataset", default="deepmimic", help="dataset name (default deepmimic)")
    t.add_argument("--dataset-path", default=None, help="dataset path (humanact12: ACTOR's pkl)")
    t.add_argument("--dataset-seed", type=int, default=0)
    t.add_argument("--run", default=None, help="train on this run's dataset instead (e.g. a subset run)")
    t.add_argument("--epochs", type=int, default=None, help="training epochs (default 40)")
    t.add_argument("--batch-size", type=int, default=None, help="windows per step (default 64)")
    t.add_argument("--lr", type=float, default=None, help="Adam learning rate (default 0.003)")
    t.add_argument("--seed", type=int, default=None, help="seed (default 0)")
    t.add_argument("--threads", type=int, default=1)
    t.add_argument("--out", default=None, help="artifact path (default reports/recognizer-<dataset>.pt)")
    t.add_argument("--force", action="store_true", help="replace the artifact (and its .json) if it exists")
    t.set_defaults(func=cmd_recognizer_train)

    e = sub.add_parser("evaluate", help="FID / accuracy / diversity / multimodality / MMS + motion metrics of a run")
    e.add_argument("--run", required=True, help="a fitted run folder, e.g. runs/default-mlp")
    e.add_argument("--recognizer", default=None,
                   help="recognizer artifact (default reports/recognizer-<dataset>.pt), or Action2Motion's "
                        "published action_recognition_model_humanact12.tar for HumanAct12")
    e.add_argument("--replications", type=int, default=None, help="protocol replications (default 20)")
    e.add_argument("--diversity-pairs", type=int, default=None, help="S_d (default 200)")
    e.add_argument("--multimodality-pairs", type=int, default=None, help="S_l (default 20)")
    e.add_argument("--seed", type=int, default=None, help="seed (default 0)")
    e.add_argument("--threads", type=int, default=1)
    e.add_argument("--out", default="reports", help="report folder (default reports/)")
    e.add_argument("--force", action="store_true", help="replace the report's .json/.md if they exist")
    e.add_argument("--name", default=None, help="report file name without extension (default: the run's name)")
    e.add_argument("--title", default=None)
    e.set_defaults(func=cmd_evaluate)

    a = sub.add_parser("ablations", help="the paper's ablations (Tables 4-7) at CPU size -> reports/ablations.md")
    a.add_argument("--out", default="reports/ablations.md", help="Markdown file (its .json is written beside it)")
    a.add_argument("--only", action="append", choices=ABLATION_TABLES, help="run only this table (repeat)")
    a.add_argument("--replications", type=int, default=5)
    a.add_argument("--transformer-rows", action="store_true", help="add the paper's Transformer rows of Tables 6, 7")
    a.add_argument("--gmm-attempts", type=int, default=None, help="GMM seeds per component count (default 3; the "
                                                                   "paper: 100)")
    a.add_argument("--per-class", type=int, default=None,
                   help="sequences per action in the subset (default 15; the set has 40)")
    a.add_argument("--from-json", default=None, help="only re-render --out from a previous ablations.json")
    a.add_argument("--force", action="store_true", help="replace --out (and its .json) if they exist")
    a.add_argument("--threads", type=int, default=1)
    a.set_defaults(func=cmd_ablations)

    c = sub.add_parser("comparison", help="the INR-vs-ACTOR table from evaluation JSONs -> reports/actor-comparison.md")
    c.add_argument("results", nargs="+", help="evaluation JSONs (INR runs first, then ACTOR)")
    c.add_argument("--out", required=True, help="Markdown file to write")
    c.add_argument("--force", action="store_true", help="replace --out if it exists")
    c.set_defaults(func=cmd_comparison)

    s = sub.add_parser("report", help="the short results table (README, reports/README.md) from evaluation JSONs")
    s.add_argument("results", nargs="+", help="reports/<run>.json files")
    s.add_argument("--out", required=True, help="Markdown file to write")
    s.add_argument("--force", action="store_true", help="replace --out if it exists")
    s.set_defaults(func=cmd_report)
