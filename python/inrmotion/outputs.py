"""What an `--out` may replace: the CLI never deletes or overwrites anything that is not its own to replace.

A folder `--out` (export) is written when it does not exist or is empty, and replaced only when it is an exported
model folder (its manifest.json) and `--force` is given — never when it is or holds a run, is the current folder,
one above it or the checkout, contains an input of the same command, or is the shipped model (which needs its own
flag). A file `--out` (generate, data preview, recognizer train, evaluate, ablations) is replaced only with
`--force`, and never when it is a folder. Every check runs before any work, so a refusal costs nothing.

Standard library only: the CLI checks before importing torch.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from inrmotion.errors import UserError

# A run folder is recognised by what `inrmotion train` / `inrmotion pack` write into it (train/artifact.py).
RUN_MARKERS = ("checkpoint.pt", "model.pt")
MANIFEST = "manifest.json"


def repo_root() -> Path | None:
    """The checkout this package runs from (python/inrmotion/ inside it), or None when installed elsewhere."""
    root = Path(__file__).resolve().parents[2]
    return root if (root / "package.json").is_file() and (root / "python" / "inrmotion").is_dir() else None


def shipped_model_folder() -> Path | None:
    root = repo_root()
    return None if root is None else root / "public" / "models" / "default"


def is_run_folder(folder: Path) -> bool:
    folder = Path(folder)
    return any((folder / m).is_file() for m in RUN_MARKERS) or (
        (folder / "config.json").is_file() and (folder / "losses.jsonl").is_file())


def model_manifest(folder: Path) -> dict | None:
    """The parsed manifest.json when ``folder`` is an exported model folder (docs/artifacts.md), else None."""
    path = Path(folder) / MANIFEST
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    ok = isinstance(data, dict) and isinstance(data.get("format_version"), int) and isinstance(data.get("decoders"), list)
    return data if ok else None


def _first_run_inside(folder: Path) -> Path | None:
    for dirpath, _dirs, _files in os.walk(folder):
        if is_run_folder(Path(dirpath)):
            return Path(dirpath)
    return None


def _within(inner: Path, outer: Path) -> bool:
    """inner is outer or lies below it (both resolved)."""
    return inner == outer or outer in inner.parents


def check_model_folder_out(out, inputs=(), force: bool = False, replace_shipped: bool = False) -> Path:
    """Refuse an export --out that would lose something; returns ``out``. ``inputs``: the command's --run
    folders (and --actor-run), which the export must not delete."""
    out = Path(out)
    where = Path(os.path.abspath(out))
    real = out.resolve()
    cwd = Path.cwd().resolve()
    new_folder = "export into a new folder, e.g. --out models/my-model"
    if _within(cwd, real):
        raise UserError(f"--out {out}: is the current folder{'' if real == cwd else ' or one above it'}; replacing "
                        f"it would delete everything in it; {new_folder}")
    root = repo_root()
    if root is not None and _within(root, real):
        raise UserError(f"--out {out}: {'is' if real == root else 'holds'} this checkout ({root}); {new_folder}")
    if (real / ".git").exists():
        raise UserError(f"--out {out}: is a git checkout; {new_folder}")
    for p in inputs:
        inp = Path(p).resolve()
        if _within(inp, real):
            what = "is" if inp == real else "holds"
            raise UserError(f"--out {out}: {what} the input run {p}; exporting there would delete the run; "
                            f"{new_folder}")
    shipped = shipped_model_folder()
    if shipped is not None and real == shipped.resolve() and not replace_shipped:
        raise UserError(f"--out {out}: is the shipped model (tracked in git, what `npm start` serves); export to "
                        "public/models/NAME and open ?model=NAME, or pass --replace-shipped to overwrite it "
                        "(as `npm run train` does)")
    if not real.exists():
        if where.is_symlink():
            raise UserError(f"--out {out}: is a dangling symbolic link; remove it or choose another --out")
        return out
    if not real.is_dir():
        raise UserError(f"--out {out}: is a file, not a folder; nothing was written; choose a folder name")
    if not any(real.iterdir()):
        return out
    if is_run_folder(real):
        raise UserError(f"--out {out}: holds a training run ({', '.join(m for m in RUN_MARKERS if (real / m).is_file()) or 'config.json, losses.jsonl'}); "
                        f"exporting there would delete it; {new_folder}")
    manifest = model_manifest(real)
    if manifest is None:
        raise UserError(f"--out {out}: exists and is not an exported model folder (no inrmotion {MANIFEST}); "
                        f"export replaces only its own folders; nothing was written; {new_folder}")
    run = _first_run_inside(real)
    if run is not None:
        raise UserError(f"--out {out}: holds a training run ({run}); exporting there would delete it; {new_folder}")
    if not force:
        raise UserError(f"--out {out}: already holds an exported model ('{manifest.get('name')}'); pass --force to "
                        "replace it (atomically: the old folder stays until the new one is complete), or choose "
                        "another --out")
    return out


def check_file_out(path, force: bool = False, flag: str = "--out") -> Path:
    """Refuse to replace an existing file without --force, and a folder always; returns ``path``."""
    path = Path(path)
    if path.is_dir():
        raise UserError(f"{flag} {path}: is a folder; give a file name inside it")
    if (path.exists() or path.is_symlink()) and not force:
        raise UserError(f"{flag} {path}: already exists; pass --force to replace it, or choose another file name")
    return path


# What `inrmotion train` writes into a run folder (train/trainer.py, train/plot.py, `fit`'s gmm/), plus the
# temporary siblings of its atomic writes.
RUN_OWN = frozenset({"config.json", "losses.jsonl", "losses.png", "summary.json", "checkpoint.pt", "model.pt", "gmm"})


def check_run_folder_out(out) -> Path:
    """A new run may go into a missing or empty folder, or one holding only a run's own files (the trainer then
    refuses an existing checkpoint itself, naming --resume); never into a folder of other files."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise UserError(f"--out {out}: is a file, not a folder; choose a folder name for the run")
    if not out.is_dir():
        return out
    if model_manifest(out) is not None:
        raise UserError(f"--out {out}: holds an exported model, not a run; train into a new folder, "
                        "e.g. --out runs/my-run")
    foreign = sorted(p.name for p in out.iterdir() if p.name not in RUN_OWN and not p.name.startswith("."))
    if foreign:
        shown = ", ".join(foreign[:3]) + (f" and {len(foreign) - 3} more" if len(foreign) > 3 else "")
        raise UserError(f"--out {out}: holds files that are not a run's ({shown}); nothing was written; train "
                        "into a new or empty folder, e.g. --out runs/my-run")
    return out
