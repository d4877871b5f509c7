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


def _read(source: Any, name: str) -> np.ndarray:
    if isinstance(source, (str, os.PathLike)):
        path = Path(source)
        if not path.is_file():
            raise MapError(f"layer {name!r}: no file {str(path)!r}")
        if path.suffix.lower() == ".npy":
            try:
                return np.load(path, allow_pickle=False)
            except (OSError, ValueError) as exc:
                raise MapError(f"layer {name!r}: {path} is not a readable .npy array ({exc})") from None
        from PIL import Image, UnidentifiedImageError

        try:
            with Image.open(path) as im:
                return np.asarray(im.convert("L"), dtype=np.float32) / 255.0
        except (OSError, UnidentifiedImageError, Image.DecompressionBombError) as exc:
            raise MapError(f"layer {name!r}: {path} is not a readable image ({exc})") from None
    try:
        return np.asarray(source, dtype=np.float32)
    except (TypeError, ValueError):
        raise MapError(f"layer {name!r} must be a float (H, W) array or a file, "
                       f"got {type(source).__name__}") from None


def check_layer(source: Any, name: str, shape: tuple[int, int]) -> np.ndarray:
    """The layer ``name`` as float32 (H, W) checked against the map ``shape``.

    Raises:
        ParameterError: an unknown layer name.
        MapError: unreadable, of another size, non-finite or outside [0, 1].
    """
    if name not in LAYERS:
        raise ParameterError(f"unknown layer {name!r}; known layers: "
                             + ", ".join(f"{k} ({v})" for k, v in LAYERS.items()))
    arr = np.asarray(_read(source, name), dtype=np.float32)
    if arr.ndim != 2 or arr.shape != tuple(shape):
        raise MapError(f"layer {name!r} is {arr.shape[::-1] if arr.ndim == 2 else arr.shape} "
                       f"(W, H), the map is {tuple(shape)[::-1]}")
    if not np.isfinite(arr).all() or arr.min() < 0 or arr.max() > 1:
        raise MapError(f"layer {name!r} must hold values in [0, 1] ({LAYERS[name]}), "
                       f"got {float(np.nanmin(arr)):g}..{float(np.nanmax(arr)):g}")
    return np.ascontiguousarray(arr)


def with_layers(grid: Grid, layers: Mapping[str, Any] | None) -> Grid:
    """``grid`` with ``layers`` (name -> array or file) added (replacing same-named ones)."""
    if not layers:
        return grid
    if not isinstance(layers, Mapping):
        raise ParameterError(f"layers must map layer names to arrays or files, got {type(layers).__name__}")
    added = {name: check_layer(src, name, grid.shape) for name, src in layers.items()}
    return Grid(grid.occupancy, grid.resolution, grid.origin, layers={**grid.layers, **added})
