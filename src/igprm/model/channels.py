"""The one place that turns a map into the cost network's map channels.

Channels, in order: occupancy (float 0/1, 1 = obstacle), then each layer the model reads
(``layer_names``). :func:`map_channels` stacks them; training (on dataset arrays) and
:func:`grid_channels` (a :class:`~igprm.grid.Grid`, for :meth:`igprm.CostModel.predict`
with either runtime, torch or ONNX) both build their input with it.
Channels derived from occupancy (the building model's clearance) are computed inside the
network (:mod:`igprm.model.network`), so they need nothing from the caller.

Missing layers, one rule for every model: ``missing="zeros"`` (the default of every
model: a floor plan without ``step_height`` reads as flat floor, layers the model does not
read, such as ``unknown``, are ignored; the missing names are returned so callers can
report them). ``"error"`` (the grid must carry exactly the model's layers) is there for a
checkpoint that records it.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from igprm.errors import ModelError
from igprm.grid import Grid

MISSING_POLICIES = ("error", "zeros")


def map_channels(occupancy: np.ndarray, layers: np.ndarray | None = None) -> np.ndarray:
    """Stack occupancy and extra layers into network map channels.

    Args:
        occupancy: bool or 0/1 array (..., H, W), True = obstacle.
        layers: float array (..., C, H, W) with the same leading shape, or None (C = 0).

    Returns:
        float32 array (..., 1 + C, H, W).
    """
    occ = np.asarray(occupancy).astype(np.float32)[..., None, :, :]
    if layers is None:
        return np.ascontiguousarray(occ)
    extra = np.asarray(layers, dtype=np.float32)
    if extra.shape[:-3] != occ.shape[:-3] or extra.shape[-2:] != occ.shape[-2:]:
        raise ModelError(f"layers of shape {extra.shape} do not fit occupancy of shape {np.shape(occupancy)}")
    return np.ascontiguousarray(np.concatenate([occ, extra], axis=-3))


def grid_channels(grid: Grid | np.ndarray, layer_names: Sequence[str], *, missing: str = "zeros"
                  ) -> tuple[np.ndarray, tuple[str, ...]]:
    """float32 (1 + C, H, W) map channels of ``grid`` and the layer names it lacked.

    Args:
        grid: a :class:`~igprm.grid.Grid` or a bool occupancy array (H, W).
        layer_names: the model's layers after occupancy, in channel order.
        missing: "error" (the grid's layers must equal ``layer_names``) or "zeros"
            (missing layers are zeros, extra layers are ignored).

    Raises:
        ModelError: layers differ under "error", an unknown policy, or a layer of another
            shape or with non-finite values.
    """
    if missing not in MISSING_POLICIES:
        raise ModelError(f"unknown missing-layer policy {missing!r}; expected one of {', '.join(MISSING_POLICIES)}")
    if not isinstance(grid, Grid):
        grid = Grid(np.asarray(grid))
    names = tuple(str(n) for n in layer_names)
    given = tuple(sorted(grid.layers))
    if missing == "error" and set(given) != set(names):
        raise ModelError(f"the model expects map layers {list(names)} ({len(names)}), "
                         f"the grid has {list(given)} ({len(given)})")
    absent = tuple(n for n in names if n not in grid.layers)
    layers = np.zeros((len(names), *grid.shape), dtype=np.float32)
    for i, name in enumerate(names):
        if name in grid.layers:
            layer: Any = np.asarray(grid.layers[name], dtype=np.float32)
            if layer.shape != grid.shape or not np.isfinite(layer).all():
                raise ModelError(f"layer {name!r} must be a finite (H, W) = {grid.shape} array, "
                                 f"got shape {layer.shape}")
            layers[i] = layer
    return map_channels(grid.occupancy, layers if names else None), absent
