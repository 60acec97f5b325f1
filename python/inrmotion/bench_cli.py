"""`inrmotion bench cli`: how long the command line takes to answer `--help` and an argument error.

Every measure is a fresh interpreter (what a user's shell pays), run in round-robin so the shared machine's load
meets each the same; figures are medians. `--baseline REV` also times the package as commit REV had it (its
python/inrmotion from `git archive`, first on PYTHONPATH), in the same rounds. `import torch` alone is the
reference for what each command paid when the parser imported torch.
"""

from __future__ import annotations

import datetime as _dt
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from inrmotion.atomic import atomic_write_json

MEASURES = {
    "inrmotion --help": ["-m", "inrmotion", "--help"],
    "inrmotion export --help": ["-m", "inrmotion", "export", "--help"],
    "inrmotion export --rnu x (a misspelt flag)": ["-m", "inrmotion", "export", "--run", "r", "--out", "o", "--rnu", "x"],
    "inrmotion train --set lr=0.01 (an unknown field)": ["-m", "inrmotion", "train", "--set", "lr=0.01"],
    "python -c 'import torch' (reference)": ["-c", "import torch"],
    "python -c 'pass' (interpreter start)": ["-c", "pass"],
}
# The torch-free answers: what the target (< 1 s) is about.
TARGETS = ("inrmotion --help", "inrmotion export --help")


def _time(argv: list[str], env: dict) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, *argv], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   cwd=env.get("INRMOTION_BENCH_CWD"), check=False)
    return time.perf_counter() - t0


def _baseline_tree(rev: str, into: Path) -> Path:
    root = Path(__file__).resolve().parents[2]
    archive = subprocess.run(["git", "-C", str(root), "archive", rev, "python/inrmotion"], check=True,
                             capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(into)], input=archive, check=True)
    return into / "python"


def run_cli_bench(out: Path, rounds: int = 15, baseline: str | None = None, log=print) -> dict:
    env = {**os.environ, "PYTHONHASHSEED": "0", "INRMOTION_BENCH_CWD": tempfile.gettempdir()}
    variants = {"this tree": env}
    with tempfile.TemporaryDirectory() as tmp:
        if baseline:
            src = _baseline_tree(baseline, Path(tmp))
            variants[f"commit {baseline}"] = {**env, "PYTHONPATH": str(src)}
        times: dict = {v: {m: [] for m in MEASURES} for v in variants}
        load_start = os.getloadavg()[0]
        started = _dt.datetime.now(_dt.timezone.utc)
        for _ in range(rounds):
            for v, venv in variants.items():
                for m, argv in MEASURES.items():
                    if v != "this tree" and m.startswith("python -c"):
                        continue  # the references do not depend on the package
                    times[v][m].append(_time(argv, venv))
        load_end = os.getloadavg()[0]
    result = {
        "what": "wall seconds of a fresh `python -m inrmotion …` process, medians of round-robin rounds",
        "started": started.strftime("%Y-%m-%d %H:%M UTC"), "rounds": rounds, "python": platform.python_version(),
        "cpu": platform.processor() or platform.machine(), "cores": os.cpu_count(),
        "load_average": {"start": round(load_start, 2), "end": round(load_end, 2)},
        "targets": {m: "< 1 s" for m in TARGETS},
        "results": {v: {m: {"median_s": round(statistics.median(t), 4), "min_s": round(min(t), 4),
                            "max_s": round(max(t), 4)} for m, t in ms.items() if t} for v, ms in times.items()},
    }
    atomic_write_json(out, result)
    for v, ms in result["results"].items():
        for m, r in ms.items():
            log(f"{v:>18}  {m:<50} median {r['median_s']:.3f} s (min {r['min_s']:.3f}, max {r['max_s']:.3f})")
    log(f"inrmotion bench cli: wrote {out}")
    return result
