"""docs/architecture.md is the map a newcomer reads first: every module and file it names exists, and every
package of python/inrmotion and every folder of web/src is on it (a new one fails here until it is described)."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOC = (ROOT / "docs" / "architecture.md").read_text()
PACKAGE = ROOT / "python" / "inrmotion"
WEB = ROOT / "web" / "src"
SPANS = re.findall(r"`([^`\n]+)`", DOC)


def _python_paths() -> list[Path]:
    """Every `x.py` / `pkg/x.py` the page names, as a path under python/inrmotion/. A bare `x.py` belongs to the
    package whose paragraph (**`pkg/`**) it is in, or to the top level before the first one."""
    found, package = [], ""
    for line in DOC.split("\n## web/src")[0].splitlines():
        head = re.match(r"\*\*`([a-z_]+)/`\*\*", line)
        if head:
            package = head.group(1)
        for span in re.findall(r"`([a-z_/]+\.py)`", line):
            found.append(PACKAGE / span if "/" in span else PACKAGE / package / span)
    return found


def test_every_python_module_it_names_exists():
    paths = _python_paths()
    assert len(paths) >= 80, f"the page names only {len(paths)} modules"
    missing = [str(p.relative_to(ROOT)) for p in paths if not p.is_file()]
    assert not missing, f"docs/architecture.md names modules that do not exist: {missing}"


def test_every_web_file_and_folder_it_names_exists():
    named = [s for s in SPANS if s.startswith("web/")]
    assert len(named) >= 12
    missing = [s for s in named if not (ROOT / s).exists()]
    assert not missing, f"docs/architecture.md names web paths that do not exist: {missing}"


def test_every_python_package_is_described():
    packages = sorted(p.parent.name for p in PACKAGE.glob("*/__init__.py"))
    assert len(packages) >= 6
    undescribed = [p for p in packages if f"**`{p}/`**" not in DOC]
    assert not undescribed, f"packages of python/inrmotion missing from docs/architecture.md: {undescribed}"


def test_every_web_folder_is_listed():
    folders = sorted(p.name for p in WEB.iterdir() if p.is_dir())
    assert len(folders) >= 10
    unlisted = [f for f in folders if f"`web/src/{f}/`" not in DOC]
    assert not unlisted, f"folders of web/src missing from docs/architecture.md: {unlisted}"


def test_every_top_level_module_is_named():
    top = sorted(p.name for p in PACKAGE.glob("*.py") if p.name != "__init__.py")
    named = {p.name for p in _python_paths() if p.parent == PACKAGE}
    assert set(top) <= named, f"top-level modules missing from docs/architecture.md: {sorted(set(top) - named)}"
