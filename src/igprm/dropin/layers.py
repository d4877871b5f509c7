"""Extra map layers given with a plan (``--layer step_height=steps.png``, ``layers=``):
read, checked and added to the map's :class:`~igprm.grid.Grid`.

Known layers (:data:`LAYERS`): ``step_height``, float in [0, 1] per cell (0 floor, 0.5 low
step, 1 high step, as the paper's IN2D protocol and :mod:`igprm.envs.indoor`). A layer is
a float (H, W) array of the map's size, a ``.npy`` file of one, or a grey image (PNG/PGM)
of the map's size whose pixel values are divided by 255 (row 0 at the top, as the map).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from igprm.errors import MapError, ParameterError
from igprm.grid import Grid

#: Layer name -> what it holds (the names a plan accepts).
LAYERS: dict[str, str] = {"step_height": "0 floor, 0.5 low step, 1 high step"}


def parse_layer_argument(text: str) -> tuple[str, str]:
    """``"NAME=FILE"`` -> (name, file) (the ``--layer`` argument)."""
    name, sep, file = text.partition("=")
    if not sep or not name.strip() or not file.strip():
        raise ParameterError(f"--layer takes NAME=FILE (e.g. step_height=steps.png), got {text!r}")
    return name.strip(), file.strip()


def _read(source: Any, name: str) -> Any:
    """A layer file's values (:func:`igprm.mapio.read_unit_file`), or ``source`` itself."""
    if isinstance(source, (str, os.PathLike)):
        from igprm.mapio import read_unit_file

        return read_unit_file(Path(source), f"layer {name!r} file", MapError)
    return source


def check_layer(source: Any, name: str, shape: tuple[int, int]) -> np.ndarray:
    """The layer ``name`` as float32 (H, W) checked against the map ``shape`` by the rule
    that reads it (:func:`igprm.envs.building.check_step_layer` for ``step_height``).

    Raises:
        ParameterError: an unknown layer name.
        MapError: unreadable, of another size, non-finite or outside [0, 1].
    """
    if name not in LAYERS:
        raise ParameterError(f"unknown layer {name!r}; known layers: "
                             + ", ".join(f"{k} ({v})" for k, v in LAYERS.items()))
    from igprm.envs.building import check_step_layer

    return check_step_layer(_read(source, name), shape)


def with_layers(grid: Grid, layers: Mapping[str, Any] | None) -> Grid:
    """``grid`` with ``layers`` (name -> array or file) added (replacing same-named ones)."""
    if not layers:
        return grid
    if not isinstance(layers, Mapping):
        raise ParameterError(f"layers must map layer names to arrays or files, got {type(layers).__name__}")
    added = {name: check_layer(src, name, grid.shape) for name, src in layers.items()}
    return Grid(grid.occupancy, grid.resolution, grid.origin, layers={**grid.layers, **added})
