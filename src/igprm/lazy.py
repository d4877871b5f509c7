"""Lazy package attributes: a package maps public names to the modules defining them, and
the module is imported on first access (so ``import igprm`` does not import torch)."""

from __future__ import annotations

import importlib
from typing import Any, Callable, Mapping, MutableMapping


def lazy_getattr(package: str, names: Mapping[str, str],
                 namespace: MutableMapping[str, Any]) -> Callable[[str], Any]:
    """A module-level ``__getattr__`` for ``package``: ``names[name]`` is the module that
    defines ``name``; the value is imported once and cached in ``namespace`` (the package's
    ``globals()``)."""

    def __getattr__(name: str) -> Any:
        module = names.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module), name)
        namespace[name] = value
        return value

    return __getattr__
