"""Atomic file writes: a temporary sibling, fsync, rename — never a half-written file — with the mode a new file
gets from the umask (0644 under umask 022). mkstemp creates its file 0600, and a rename keeps that private mode:
a motion meant for a colleague would be unreadable to them. Standard library only (the CLI imports it early)."""

from __future__ import annotations

import json
import os
import re
import tempfile
from pathlib import Path


def _umask() -> int:
    try:  # Linux reports it without changing it (os.umask can only be read by setting it)
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def new_file_mode() -> int:
    """What open() gives a new file: 0666 less the umask."""
    return 0o666 & ~_umask()


def new_dir_mode() -> int:
    """What mkdir() gives a new folder: 0777 less the umask (mkdtemp's are 0700)."""
    return 0o777 & ~_umask()


def remove_stale_temps(path: Path) -> list[Path]:
    """Delete the temporary siblings (`.<name>.<8 chars>.tmp`, mkstemp's) of path that a killed writer left:
    SIGKILL runs no cleanup, so the next write of the same file removes them. One writer per file."""
    path = Path(path)
    pattern = re.compile(rf"\.{re.escape(path.name)}\.[A-Za-z0-9_]{{8}}\.tmp")
    stale = [p for p in path.parent.glob(f".{path.name}.*.tmp") if pattern.fullmatch(p.name)]
    for p in stale:
        p.unlink(missing_ok=True)
    return stale


def atomic_write_bytes(path: Path, write) -> None:
    """Call ``write(file)`` on a temporary sibling, fsync, give it the umask's mode, then rename over ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temps(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fchmod(f.fileno(), new_file_mode())
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_text(path: Path, text: str) -> None:
    atomic_write_bytes(path, lambda f: f.write(text.encode("utf-8")))


def atomic_write_json(path: Path, obj) -> None:
    atomic_write_text(path, json.dumps(obj, indent=2) + "\n")
