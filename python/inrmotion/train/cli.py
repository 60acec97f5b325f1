"""`inrmotion train` and `inrmotion bench`."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from inrmotion.errors import UserError


def _process_setup(threads: int) -> None:
    """Thread count and denormal flushing before any tensor work (see NOTES.md: denormals cost 4×)."""
    import torch

    torch.set_flush_denormal(True)
    torch.set_num_threads(threads)


def _coerce(pair: str, key: str, raw: str, annotation: str, current):
    """Parse one --set value as JSON (bare words are strings) and check it against the field's declared
    type; a mismatch is a UserError naming the field, the value and the expected type."""
    try:
        value = json.loads(raw)
    except json.JSONDecodeError:
        value = raw
    kinds = [k.strip() for k in annotation.split("|")]
    optional = "None" in kinds
    if value is None:
        if optional:
            return None
        raise UserError(f"--set '{pair}': field '{key}' cannot be null; expected {annotation}")
    base = next(k for k in kinds if k != "None")
    ok = {"int": lambda v: isinstance(v, int) and not isinstance(v, bool),
          "float": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool),
          "bool": lambda v: isinstance(v, bool),
          "str": lambda v: isinstance(v, str),
          "list[int]": lambda v: isinstance(v, list) and all(isinstance(x, int) and not isinstance(x, bool) for x in v)}
    check = ok.get(base)
    if check is None or not check(value):
        shown = f"{raw!r}" if isinstance(value, str) else json.dumps(value)
        raise UserError(f"--set '{pair}': field '{key}' expects {annotation}, got {shown} "
                        f"({type(value).__name__}); e.g. {key}={json.dumps(current)}")
    return float(value) if base == "float" else value


def settable_fields(cfg, prefix: str = "") -> list[str]:
    """Every field --set can change, dotted into its section: epochs, …, model.hidden, optim.decoder_lr, …"""
    import dataclasses

    names = []
    for f in dataclasses.fields(cfg):
        value = getattr(cfg, f.name)
        if dataclasses.is_dataclass(value):
            names += settable_fields(value, f"{prefix}{f.name}.")
        else:
            names.append(f"{prefix}{f.name}")
    return names


def _unknown_field(pair: str, key: str, cfg, section: str | None = None) -> UserError:
    import difflib

    known = settable_fields(cfg)
    last = key.rsplit(".", 1)[-1]
    near = [n for n in known if last and last in n.rsplit(".", 1)[-1]] or difflib.get_close_matches(key, known, n=3)
    hint = f"did you mean {' or '.join(near[:4])}? " if near else ""
    what = f"section '{section}'" if section else f"field '{key}'"
    return UserError(f"--set '{pair}': config has no {what}; {hint}settable: {', '.join(known)}")


def apply_overrides(cfg, pairs: list[str]):
    """``--set optim.sequence_lr=0.03`` style overrides; values are JSON (bare words are strings), checked
    against the config field's type here and against its range by TrainConfig.validate()."""
    import dataclasses

    for pair in pairs or []:
        if "=" not in pair:
            raise UserError(f"--set '{pair}': expected FIELD=VALUE, e.g. optim.decoder_lr=0.001")
        key, raw = pair.split("=", 1)
        target, parts = cfg, key.split(".")
        for p in parts[:-1]:
            if not dataclasses.is_dataclass(getattr(target, p, None)):
                raise _unknown_field(pair, key, cfg, section=p)
            target = getattr(target, p)
        fields = {f.name: f for f in dataclasses.fields(target)}
        name = parts[-1]
        if name not in fields or dataclasses.is_dataclass(getattr(target, name)):
            raise _unknown_field(pair, key, cfg)
        setattr(target, name, _coerce(pair, key, raw, str(fields[name].type), getattr(target, name)))
    return cfg


def cmd_train(args) -> int:
    from inrmotion.train.presets import get_preset

    cfg = get_preset(args.preset)
    if args.dataset is not None:
        cfg.dataset = args.dataset
    if args.dataset_path is not None:
        cfg.dataset_path = args.dataset_path
    from inrmotion.data.cli import bvh_options

    if (options := bvh_options(args)) is not None:
        cfg.dataset_options = options
    if args.epochs is not None:
        cfg.epochs = args.epochs
    if args.checkpoint_every is not None:
        cfg.checkpoint_every = args.checkpoint_every
    apply_overrides(cfg, args.set)
    if args.no_time_budget:
        cfg.time_budget_s = None
    cfg.validate()  # bad config -> clear error before loading anything
    out = Path(args.out or f"runs/{cfg.preset}")
    if not args.resume:
        from inrmotion.outputs import check_run_folder_out

        check_run_folder_out(out)
    _process_setup(cfg.threads)
    from inrmotion.train.distributed import world_from_environment

    world = world_from_environment()  # torchrun's processes; one process without it
    started: dict = {}
    try:
        code = _train(cfg, out, args, world, started)
        world.close(wait_for_peers=True)
        return code
    except KeyboardInterrupt:  # Ctrl-C: one line saying where the run stands, not a traceback
        if world.rank == 0:
            print(f"\ninrmotion train: {interrupted_line(started.get('trainer'), cfg, out, args, world)}",
                  file=sys.stderr, flush=True)
        return 130
    finally:
        world.close()


def resume_command(args, world=None) -> str:
    if world is not None and world.distributed:
        return "the same torchrun command plus --resume"
    line = getattr(args, "command_line", None) or "inrmotion train" + (f" --out {args.out}" if args.out else "")
    return f"`{line if ' --resume' in f'{line} ' else line + ' --resume'}`"


def interrupted_line(trainer, cfg, out: Path, args, world=None) -> str:
    """Where an interrupted run stands: the epochs done, the checkpoint on disk (atomic, so whole) and the
    command that continues from it."""
    if trainer is None:
        return f"stopped before training started; nothing was trained; run `{args.command_line}` again" \
            if getattr(args, "command_line", None) else "stopped before training started; nothing was trained"
    done = f"stopped at epoch {trainer.epoch} of {cfg.epochs}"
    path = out / "checkpoint.pt"
    saved = None
    if path.is_file():
        from inrmotion.train.checkpoint import load_checkpoint

        try:
            saved = int(load_checkpoint(path)["epoch"])
        except Exception:  # unreadable: say so below rather than fail while reporting
            saved = None
    if saved is None:
        return (f"{done}; no checkpoint was written yet (one is saved every {cfg.checkpoint_every} epochs); "
                f"start again with `{args.command_line}`" if getattr(args, "command_line", None) else
                f"{done}; no checkpoint was written yet; start again")
    return f"{done}; the last checkpoint is epoch {saved} ({path}); continue with {resume_command(args, world)}"


def dataset_notes(cfg, dataset) -> list[str]:
    """What a user should know about the training set before waiting for the run: a subset preset, and a
    --window that makes every sequence one length."""
    notes = []
    subset = dataset.provenance.get("subset") if cfg.max_sequences is not None else None
    if subset:
        present = sorted({dataset.action_names[int(a)] for a in set(dataset.labels().tolist())})
        total = len(dataset.action_names)
        notes.append(f"the '{cfg.preset}' preset trains on the {subset} (max_sequences={cfg.max_sequences}): "
                     f"{len(present)} of {total} actions ({', '.join(present)})"
                     + ("; fit, generate and the app offer only these" if len(present) < total else "")
                     + "; train on every sequence with --set max_sequences=null")
    from inrmotion.data.cli import window_note

    if (note := window_note(dataset, cfg.dataset_options)) is not None:
        notes.append(note)
    return notes


def _train(cfg, out: Path, args, world, started: dict) -> int:
    from inrmotion.train.datasets import load_training_dataset
    from inrmotion.train.trainer import Trainer

    if cfg.model.architecture == "actor":  # the ACTOR baseline: its own objective and pass (actor_trainer.py)
        if world.distributed:
            raise UserError(f"config ({cfg.preset}): field 'model.architecture' is 'actor', which trains in one "
                            "process only; run it without torchrun")
        from inrmotion.train.actor_trainer import ActorTrainer as Trainer
    start = time.perf_counter()
    dataset = load_training_dataset(cfg)
    if world.distributed:
        from inrmotion.train.sharded import ShardedTrainer, stopped_by_peer

        trainer = ShardedTrainer(cfg, dataset, world, out, resume=args.resume, progress=not args.no_progress)
        run = stopped_by_peer(trainer)
    else:
        trainer = Trainer(cfg, dataset, out, resume=args.resume, progress=not args.no_progress)
        run = trainer.run
    started["trainer"] = trainer
    if world.rank == 0:
        shown = f" with {world.size} processes ({world.backend})" if world.distributed else ""
        print(f"inrmotion train: {cfg.preset} on {dataset.name} ({len(dataset.sequences)} sequences){shown}, "
              f"from epoch {trainer.epoch} -> {out}", flush=True)
        for note in dataset_notes(cfg, dataset):
            print(f"inrmotion train: note: {note}", flush=True)
    summary = run()
    if world.rank != 0:
        return 0
    r = summary["reconstruction"]
    print(f"inrmotion train: done, {summary['epochs']} epochs, {summary['train_seconds']:.0f} s training "
          f"({time.perf_counter() - start:.0f} s wall); MPJPE root-relative {r['mpjpe_root_relative_m'] * 100:.2f} cm, "
          f"global {r['mpjpe_global_m'] * 100:.2f} cm", flush=True)
    return 0


def cmd_bench(args) -> int:
    if args.what == "cli":  # no torch in this process: it times fresh interpreters
        from inrmotion.bench_cli import run_cli_bench

        run_cli_bench(Path(args.out or "python/benchmarks/bench_cli.json"), rounds=3 if args.quick else 15,
                      baseline=args.baseline)
        return 0
    from inrmotion.train.bench import run_bench

    if args.what == "distributed":  # its processes set up their own threads (1 each)
        from inrmotion.train.bench_distributed import run_distributed_bench

        run_distributed_bench(Path(args.out or "python/benchmarks/bench_distributed.json"), quick=args.quick)
        return 0
    _process_setup(args.threads)
    if args.what != "train":
        raise UserError(f"inrmotion bench '{args.what}': unknown benchmark; available: train, distributed, cli")
    run_bench(Path(args.out or "python/benchmarks/bench_train.json"), quick=args.quick)
    return 0


def cmd_pack(args) -> int:
    from inrmotion.train.artifact import pack_run

    model = pack_run(Path(args.run), Path(args.out))
    print(f"inrmotion pack: {args.run} -> {model} ({model.stat().st_size / 1e6:.2f} MB; no optimiser state)")
    return 0


def register(sub) -> None:
    from inrmotion.train.presets import PRESETS

    p = sub.add_parser("train", help="train sequence/action codes and a decoder (alternating scheme)")
    p.add_argument("--preset", default="default-mlp", help=f"one of {', '.join(PRESETS)}")
    from inrmotion.data.cli import add_bvh_args

    p.add_argument("--dataset", default=None, help="dataset name (deepmimic, humanact12, bvh)")
    p.add_argument("--dataset-path", "--path", default=None,
                   help="path for the dataset (humanact12: the .pkl; bvh: a folder DIR/<action>/*.bvh)")
    add_bvh_args(p)
    p.add_argument("--out", default=None, help="run folder (default runs/<preset>)")
    p.add_argument("--resume", action="store_true", help="continue from the run folder's checkpoint")
    p.add_argument("--epochs", type=int, default=None, help="override the preset's epoch count")
    p.add_argument("--checkpoint-every", type=int, default=None, help="epochs between checkpoints")
    p.add_argument("--set", action="append", metavar="FIELD=VALUE",
                   help="override a config field, e.g. max_sequences=null or optim.decoder_lr=0.001 (repeatable; "
                        "a wrong name lists every settable field)")
    p.add_argument("--no-time-budget", action="store_true", help="ignore the preset's time budget")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_train)

    k = sub.add_parser("pack", help="copy a trained run without its optimiser state (model.pt) for fit/export/evaluate")
    k.add_argument("--run", required=True, help="a trained run folder, e.g. runs/default-mlp")
    k.add_argument("--out", required=True, help="new folder, e.g. reports/shipped-runs/default-mlp")
    k.set_defaults(func=cmd_pack)

    b = sub.add_parser("bench", help="benchmarks (inrmotion bench train)")
    b.add_argument("what", help="what to benchmark: train, distributed (1 vs 2 processes, gloo), or cli "
                   "(--help and argument errors)")
    b.add_argument("--out", default=None, help="JSON file for the figures (default "
                   "python/benchmarks/bench_train.json, bench_distributed.json, bench_cli.json)")
    b.add_argument("--baseline", default=None, metavar="REV",
                   help="cli: also time commit REV's python/inrmotion in the same rounds")
    b.add_argument("--quick", action="store_true", help="fewer repetitions (smoke test)")
    b.add_argument("--threads", type=int, default=2)
    b.set_defaults(func=cmd_bench)
