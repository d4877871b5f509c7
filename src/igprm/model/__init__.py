"""Instruction-conditioned cost-map networks: backbones, checkpoints, training, ONNX
export and the public :class:`CostModel` (conditioned through :mod:`igprm.costs`).

Names are imported lazily, so that ``import igprm.model.export`` or a :class:`CostModel`
loaded from an ONNX export does not import torch.
"""

from __future__ import annotations

import sys
import types
from typing import Any

from igprm.lazy import lazy_getattr

_LAZY = {
    "DEFAULT_BACKBONE": "igprm.model.backbones",
    "available_backbones": "igprm.model.backbones",
    "create_backbone": "igprm.model.backbones",
    "register_backbone": "igprm.model.backbones",
    "CostModel": "igprm.model.costmodel",
    "CostNet": "igprm.model.network",
    "map_channels": "igprm.model.channels",
    "TrainResult": "igprm.model.train",
    "train": "igprm.model.train",
    "export_onnx": "igprm.model.export",
}

__all__ = sorted(_LAZY)
#: Names that are both a submodule and a function of it (``igprm.model.train``).
_SHADOWED = frozenset(name for name, module in _LAZY.items() if module == f"{__name__}.{name}")


class _Package(types.ModuleType):
    """Keeps ``igprm.model.train`` the function, as the former eager import did: importing
    the submodule ``igprm.model.train`` binds it on the package, and this rebinds the name
    to the function the submodule defines."""

    def __setattr__(self, name: str, value: Any) -> None:
        if name in _SHADOWED and isinstance(value, types.ModuleType) and hasattr(value, name):
            value = getattr(value, name)
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package


__getattr__ = lazy_getattr(__name__, _LAZY, globals())
