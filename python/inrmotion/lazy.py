"""Lazy re-exports for the stage packages (PEP 562): importing a stage's CLI must not import torch, so that
`inrmotion --help` stays fast; a name is imported from its module the first time it is read."""

from __future__ import annotations

from importlib import import_module


def lazy_getattr(package: str, table: dict[str, str], namespace: dict):
    """A module-level ``__getattr__`` for ``package`` that resolves ``table``'s names (name → module) on first
    use and caches them in the package's ``namespace`` (its globals())."""
    def __getattr__(name: str):
        module = table.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(import_module(module), name)
        namespace[name] = value
        return value
    return __getattr__
