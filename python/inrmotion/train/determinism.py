"""What a training run's float results depend on, recorded in its summary (docs/training.md, "Reproducibility").

Two runs of one config on one dataset give the same bits only when all of this is equal: the torch build and
its BLAS (MKL picks its kernels per CPU), the CPU (vendor, model, vector extensions), the ATen kernel set in
use (`ATEN_CPU_CAPABILITY` can lower it), the intra-op thread count (reductions split differently),
denormal flushing and deterministic algorithms. Anything else is a different machine for float purposes.
"""

from __future__ import annotations

import os
import platform
import re
from pathlib import Path

# Environment variables that change which kernels torch, MKL or oneDNN run (or how many threads they use).
KERNEL_ENV = ("ATEN_CPU_CAPABILITY", "MKL_CBWR", "MKL_ENABLE_INSTRUCTIONS", "MKL_NUM_THREADS",
              "OMP_NUM_THREADS", "DNNL_MAX_CPU_ISA", "ONEDNN_MAX_CPU_ISA")
# The x86 vector extensions that select kernels (a generic "Xeon" model name hides the generation).
ISA_FLAGS = ("sse4_2", "avx", "fma", "f16c", "avx2", "avx512f", "avx512dq", "avx512bw", "avx512vl",
             "avx512_vnni", "avx512_bf16", "avx512_fp16", "amx_tile", "amx_bf16")
# Fields that must be equal for a run to repeat bit for bit (python and numpy matter only through the
# dataset's float bytes, which the dataset's content digest already covers).
EXACT_KEYS = ("torch", "torch_git", "blas", "cpu_vendor", "cpu_model", "cpu_isa", "aten_cpu_capability",
              "intra_op_threads", "flush_denormal", "deterministic_algorithms", "kernel_env")


def _cpuinfo(path: Path = Path("/proc/cpuinfo")) -> dict:
    try:
        text = path.read_text()
    except OSError:
        return {"cpu_vendor": None, "cpu_model": platform.processor() or None, "cpu_isa": None}
    first = text.split("\n\n", 1)[0]
    fields = dict((k.strip(), v.strip()) for k, _, v in (line.partition(":") for line in first.splitlines()))
    flags = set(fields.get("flags", "").split())
    return {"cpu_vendor": fields.get("vendor_id"), "cpu_model": fields.get("model name"),
            "cpu_isa": [f for f in ISA_FLAGS if f in flags]}


def _blas() -> str | None:
    """The BLAS line of torch's build description (the MKL version decides the matmul kernels)."""
    import torch

    for line in torch.__config__.show().splitlines():
        if "Math Kernel Library" in line or "OpenBLAS" in line:
            return re.sub(r"^\s*-\s*", "", line).strip()
    return None


def flush_denormal_active() -> bool:
    """Whether denormals are flushed now: torch has no getter, so multiply a denormal by one and look."""
    import torch

    tiny = torch.full((1,), 1e-39, dtype=torch.float32)  # below float32's smallest normal (1.18e-38)
    return bool((tiny * 1.0).item() == 0.0)


def determinism_context() -> dict:
    """This process's determinism context, as a JSON-able dict (the keys of EXACT_KEYS and a few more)."""
    import numpy
    import torch

    return {"torch": torch.__version__, "torch_git": torch.version.git_version, "blas": _blas(),
            **_cpuinfo(), "aten_cpu_capability": torch.backends.cpu.get_cpu_capability(),
            "intra_op_threads": torch.get_num_threads(), "flush_denormal": flush_denormal_active(),
            "deterministic_algorithms": torch.are_deterministic_algorithms_enabled(),
            "kernel_env": {k: os.environ[k] for k in KERNEL_ENV if k in os.environ},
            "numpy": numpy.__version__, "python": platform.python_version()}


def context_differences(recorded: dict, current: dict) -> list[str]:
    """The EXACT_KEYS on which two contexts differ, as 'key: recorded → current' lines (empty: same bits
    expected). A key the recorded context does not know (None or missing) counts as a difference."""
    out = []
    for key in EXACT_KEYS:
        a, b = recorded.get(key), current.get(key)
        if a is None or a != b:
            out.append(f"{key}: {a!r} → {b!r}")
    return out
