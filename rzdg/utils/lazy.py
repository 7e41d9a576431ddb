"""Package names that load their module on first use (PEP 562), so importing a package does not
import what only some of its names need (torch, OpenCV)."""
from __future__ import annotations

from importlib import import_module


def lazy_getattr(package: str, homes: dict):
    """A module ``__getattr__`` for ``package`` serving each name of ``homes`` (name ->
    submodule) from that submodule."""
    def __getattr__(name):
        if name not in homes:
            raise AttributeError(f'module {package!r} has no attribute {name!r}')
        return getattr(import_module(f'{package}.{homes[name]}'), name)
    return __getattr__
