"""File helpers for the model folder: checksums, strict JSON (no NaN), atomic folder replacement."""

from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

from inrmotion.atomic import new_dir_mode
from inrmotion.errors import UserError


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def file_entry(root: Path, rel: str) -> dict:
    p = root / rel
    return {"file": rel, "bytes": p.stat().st_size, "sha256": sha256_file(p)}


def finite_json(value):
    """Replace NaN/±inf by None: browsers' JSON.parse rejects them."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: finite_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_json(v) for v in value]
    return value


def write_json(path: Path, data, indent: int | None = None) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps(finite_json(data), indent=indent, separators=None if indent else (",", ":"), allow_nan=False)
    path.write_text(text + "\n")


@contextmanager
def staged_folder(out: Path):
    """Yield a temporary sibling of `out` to fill; on success it replaces `out` by renames, on any error it is
    deleted and `out` is left exactly as it was. No hidden `.<name>.export-*` / `.<name>.old-*` folder outlives
    the call, whatever fails. Which `out` may be replaced is the caller's check (inrmotion.outputs)."""
    out = Path(os.path.abspath(out))  # "." or "a/.." get their real name: the siblings are named after it
    if out.parent == out:
        raise UserError(f"{out}: cannot replace the file system's root; choose a folder inside it")
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.export-", dir=out.parent))
    try:
        yield tmp
        os.chmod(tmp, new_dir_mode())  # mkdtemp's folder is 0700
        if not (out.exists() or out.is_symlink()):
            os.replace(tmp, out)
            return
        old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
        try:
            os.replace(out, old / out.name)
        except BaseException:
            old.rmdir()
            raise
        try:
            os.replace(tmp, out)
        except BaseException:
            # Put the previous folder back; should even that fail, it stays in `old` rather than being deleted.
            os.replace(old / out.name, out)
            old.rmdir()
            raise
        shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
