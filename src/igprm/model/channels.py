"""The one place that turns a map into the cost network's map channels.

Channels, in order: occupancy (float 0/1, 1 = obstacle), then each layer the model reads
(``layer_names``). Training (:func:`igprm.model.network.map_channels` on dataset arrays),
:meth:`igprm.CostModel.predict` and the ONNX runtime all take their input from here.
Channels derived from occupancy (the building model's clearance) are computed inside the
network (:mod:`igprm.model.network`), so they need nothing from the caller.

Missing layers: ``missing="error"`` (the paper's models: the grid must carry exactly the
model's layers) or ``"zeros"`` (the building model: a floor plan without ``step_height``
reads as flat floor; the missing names are returned so callers can report them).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from igprm.errors import ModelError
from igprm.grid import Grid

MISSING_POLICIES = ("error", "zeros")


def grid_channels(grid: Grid | np.ndarray, layer_names: Sequence[str], *, missing: str = "error"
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
    out = np.zeros((1 + len(names), *grid.shape), dtype=np.float32)
    out[0] = grid.occupancy
    for i, name in enumerate(names):
        if name in grid.layers:
            layer: Any = np.asarray(grid.layers[name], dtype=np.float32)
            if layer.shape != grid.shape or not np.isfinite(layer).all():
                raise ModelError(f"layer {name!r} must be a finite (H, W) = {grid.shape} array, "
                                 f"got shape {layer.shape}")
            out[1 + i] = layer
    return out, absent
