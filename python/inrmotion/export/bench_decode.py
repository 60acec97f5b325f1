"""Native decode baselines for `npm run bench` (scripts/bench-browser.mjs runs this in the same run as the
browser figures): PyTorch eager through the project's decoder module and native onnxruntime on the very
ONNX files the browser times, 1 thread each, on the same machine.

    inrmotion bench decode --model public/models/default \\
        --run reports/shipped-runs/default-mlp --run reports/shipped-runs/default-transformer [--variants DIR] [--repeats N] --out FILE.json

The decoders are rebuilt from each run's config.json + checkpoint.pt (the weights the shipped ONNX was exported
from; checked: ONNX and torch must agree within the export's 1e-4). --variants DIR also writes the graph
variants the browser benchmark compares (the MLP without its τ table) and times them natively too. All timings
of one decoder and frame count are taken round-robin, so a neighbour's load hits every contender alike.

--serve (instead of --out) keeps the decoders loaded and times one block per request line on stdin
(`{"decoder": "mlp", "frames": 60, "repeats": 20}` → one JSON line of {contender: [ms, …]} on stdout), so the
browser benchmark can alternate native and browser blocks and both meet the same load.
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import torch

from inrmotion.errors import UserError
from inrmotion.export.onnx_export import PARITY_TOLERANCE, export_decoder, onnx_session

FRAMES = (60, 120)
CODE_FILL = 0.1  # the browser benchmark's code (benchDecode): every entry 0.1


def load_decoder(run: Path, num_joints: int) -> torch.nn.Module:
    """The run's decoder with its trained weights, in eval mode (no dataset is rebuilt)."""
    from inrmotion.model.decoders import build_decoder
    from inrmotion.train.artifact import load_trained_state
    from inrmotion.train.config import TrainConfig

    config = Path(run) / "config.json"
    if not config.is_file():
        raise UserError(f"{run}: not a run folder (no config.json); pass the runs the model was exported from")
    cfg = TrainConfig.from_dict(json.loads(config.read_text()), source=str(config))
    decoder = build_decoder(cfg.model, num_joints)
    # runs/<name>/checkpoint.pt, or a packed run's model.pt (reports/shipped-runs/<name>: committed)
    decoder.load_state_dict(load_trained_state(Path(run))["decoder"])
    return decoder.eval().requires_grad_(False)


def _round_robin(contenders: dict, repeats: int, warmup: int = 5) -> dict[str, list[float]]:
    for fn in contenders.values():
        for _ in range(warmup):
            fn()
    times = {name: [] for name in contenders}
    for _ in range(repeats):
        for name, fn in contenders.items():
            t0 = time.perf_counter()
            fn()
            times[name].append((time.perf_counter() - t0) * 1e3)
    return times


def _summary(ms: list[float]) -> dict:
    return {"median": statistics.median(ms), "min": min(ms), "runs": len(ms)}


class NativeDecoders:
    """The runs' decoders in torch and their ONNX files in onnxruntime, checked against each other."""

    def __init__(self, model: Path, runs: list[Path], variants: Path | None):
        manifest = json.loads((Path(model) / "manifest.json").read_text())
        by_id = {d["id"]: d for d in manifest["decoders"]}
        torch.set_num_threads(1)
        self.entries, self._contenders = {}, {}
        for run in runs:
            rid = json.loads((Path(run) / "config.json").read_text())["model"]["architecture"]
            if rid not in by_id:
                raise UserError(f"{run}: its decoder '{rid}' is not in {model}/manifest.json; pass the model's runs")
            info = by_id[rid]
            decoder = load_decoder(run, info["num_joints"])
            files = {"shipped": Path(model) / info["onnx"]["file"]}
            if variants is not None and rid == "mlp":
                files["no_tau_table"] = Path(variants) / f"{rid}-no-tau-table.onnx"
                files["no_tau_table"].parent.mkdir(parents=True, exist_ok=True)
                export_decoder(decoder, files["no_tau_table"], info["code_dim"], tau_table=False)
            sessions = {name: onnx_session(path) for name, path in files.items()}
            entry = {"run": str(run), "files": {k: str(v) for k, v in files.items()}, "parity_max_abs": {}}
            for frames in FRAMES:
                code = np.full((1, info["code_dim"]), CODE_FILL, dtype=np.float32)
                t = np.arange(frames, dtype=np.float32)
                code_t, t_t = torch.from_numpy(code), torch.from_numpy(t)
                with torch.inference_mode():
                    ref = decoder(code_t, t_t).numpy()
                for name, s in sessions.items():
                    gap = float(np.abs(s.run(["motion"], {"code": code, "t": t})[0] - ref).max())
                    if not gap <= PARITY_TOLERANCE:
                        raise UserError(f"{files[name]}: differs from the decoder of {run} by {gap:.2e} at T = {frames}; "
                                        "pass the runs this model was exported from (or re-export it)")
                    entry["parity_max_abs"].setdefault(name, {})[str(frames)] = gap

                def eager(decoder=decoder, code_t=code_t, t_t=t_t):
                    with torch.inference_mode():
                        decoder(code_t, t_t)

                contenders = {"torch_eager": eager}
                for name, s in sessions.items():
                    contenders[f"ort_native_{name}"] = lambda s=s, code=code, t=t: s.run(["motion"], {"code": code, "t": t})
                self._contenders[(rid, frames)] = contenders
            self.entries[rid] = entry

    def time(self, rid: str, frames: int, repeats: int, warmup: int = 5) -> dict[str, list[float]]:
        key = (rid, int(frames))
        if key not in self._contenders:
            raise UserError(f"bench_decode: no decoder '{rid}' at {frames} frames (have {sorted(self._contenders)})")
        return _round_robin(self._contenders[key], repeats, warmup)


def _environment(repeats: int) -> dict:
    return {"threads": 1, "torch": torch.__version__, "repeats": repeats, "cpu": platform.processor() or platform.machine(),
            "load_average_start": os.getloadavg()}


def bench_decoders(model: Path, runs: list[Path], variants: Path | None, repeats: int) -> dict:
    result = _environment(repeats)
    native = NativeDecoders(model, runs, variants)
    result["decoders"] = native.entries
    for (rid, frames) in native._contenders:
        times = native.time(rid, frames, repeats)
        native.entries[rid].setdefault("decode_ms", {})[str(frames)] = {name: _summary(ms) for name, ms in times.items()}
        print(f"[native] {rid} {frames} frames: " + ", ".join(
            f"{name} {statistics.median(ms):.2f} ms" for name, ms in times.items()), file=sys.stderr, flush=True)
    result["load_average_end"] = os.getloadavg()
    return result


def serve(model: Path, runs: list[Path], variants: Path | None, stdin=sys.stdin, stdout=sys.stdout) -> None:
    """One JSON line out per request line in: first {"ready": environment + per-decoder entries}."""
    native = NativeDecoders(model, runs, variants)
    print(json.dumps({"ready": {**_environment(0), "decoders": native.entries}}), file=stdout, flush=True)
    for line in stdin:
        if not line.strip():
            continue
        ask = json.loads(line)
        print(json.dumps({"times": native.time(ask["decoder"], ask["frames"], ask["repeats"], ask.get("warmup", 5)),
                          "load_average": os.getloadavg()}), file=stdout, flush=True)


def run(model: Path, runs: list[Path], variants: Path | None, repeats: int, out: Path | None, serve_: bool) -> None:
    """`inrmotion bench decode`: time the decoders (or serve timings on request) and write the figures."""
    if serve_:
        serve(model, runs, variants)
        return
    if out is None:
        raise UserError("bench decode: pass --out FILE.json (or --serve)")
    result = bench_decoders(model, runs, variants, repeats)
    tmp = out.with_name(f"{out.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(result, indent=1) + "\n")
    tmp.replace(out)


def main(argv=None) -> int:
    """`python -m inrmotion.export.bench_decode` is `inrmotion bench decode` (one parser: inrmotion/cli.py)."""
    from inrmotion.cli import run_module

    return run_module("inrmotion.export.bench_decode", argv)

if __name__ == "__main__":
    sys.exit(main())
