"""One resolver for cost models: a bundled name, a checkpoint path or a model object.

Every entry point (the drop-in planner, the CLI, the web page, evaluation, benchmarks)
turns what the caller names into a model here, so they all load the same thing the same
way: runtime ``"auto"`` (the fresh ONNX export beside a checkpoint, without torch, else
torch), one instance per process and source.
"""

from __future__ import annotations

import os
import threading
from pathlib import Path
from typing import Any

from igprm.costs.network import CostNetwork, ModelRef
from igprm.errors import ModelError

#: The model used on map files when none is named (DESIGN.md: the building model).
DEFAULT_MAP_MODEL = "building"

_MODELS: dict[tuple[str, str], Any] = {}
_LOCK = threading.Lock()


def is_model_object(model: Any) -> bool:
    """Whether ``model`` is usable as a cost model (has ``embed`` and ``predict_embedded``)."""
    return hasattr(model, "embed") and hasattr(model, "predict_embedded")


def resolve_model(model: ModelRef = None) -> tuple[CostNetwork, str]:
    """(model, name) for ``model``: None (:data:`DEFAULT_MAP_MODEL`), a bundled name
    ("building", "indoor", "synthetic"), a ``.pt`` checkpoint path, or a model object.
    Loaded models are cached per process.

    Raises:
        ModelError: an unknown name, a missing or corrupt checkpoint, or another object.
    """
    if model is None:
        model = DEFAULT_MAP_MODEL
    if isinstance(model, (str, os.PathLike)):
        from igprm.model.costmodel import CostModel

        text = str(model)
        is_file = text.endswith(".pt") or Path(text).is_file()
        key = ("file", str(Path(text).resolve())) if is_file else ("name", text)
        with _LOCK:
            if key not in _MODELS:
                _MODELS[key] = (CostModel.load(text, runtime="auto") if is_file
                                else CostModel.pretrained(text, runtime="auto"))
            return _MODELS[key], text
    if is_model_object(model):
        return model, str(getattr(model, "source", type(model).__name__))
    raise ModelError(f"model must be a bundled model name, a .pt checkpoint path or a CostModel, "
                     f"got {type(model).__name__}")


def model_identity(model: CostNetwork) -> str | None:
    """The model's fingerprint (:attr:`igprm.CostModel.fingerprint`: SHA-256 of its network
    config and weights, the same for a checkpoint and its ONNX export), or None for model
    objects that have none."""
    own = getattr(model, "fingerprint", None)
    return own if isinstance(own, str) else None
