"""Inputs of the drop-in planner and their limits: the map (file, Grid or array) with its
size cap, the coordinate frame of a map kind, checked start/goal points, the seed.

Coordinates: ``pixels=None`` means world metres for map_server YAML files and Grid
objects, pixels for bare images, ``.npy`` files and arrays (they carry no real placement).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from igprm.errors import MapError, ParameterError, PointError
from igprm.grid import Grid
from igprm.maplimits import MAX_MAP_PIXELS_ENV, check_map_size, max_map_pixels  # noqa: F401 (re-exported)

def _header_shape(path: Path, strict: bool = True) -> tuple[int, int] | None:
    """(H, W) of a map file read from its header only (None when it cannot be told); an
    8-bit binary PGM's without Pillow."""
    from igprm.mapio import PGM_HEADER_BYTES, YAML_SUFFIXES, pgm_layout, read_map_yaml

    suffix = path.suffix.lower()
    try:
        if suffix == ".npy":
            arr = np.load(path, mmap_mode="r", allow_pickle=False)
            return (int(arr.shape[0]), int(arr.shape[1])) if arr.ndim == 2 else None
        image = read_map_yaml(path, strict=strict).image if suffix in YAML_SUFFIXES else path
        with open(image, "rb") as fh:
            layout = pgm_layout(fh.read(PGM_HEADER_BYTES))
        if layout is not None:
            return layout[1], layout[0]
        from PIL import Image

        with Image.open(image) as im:
            return int(im.size[1]), int(im.size[0])
    except MapError:
        raise
    except Exception:  # unreadable here: load_map gives the precise message
        return None


def load_planning_map(source: Any, *, strict: bool = True) -> tuple[Grid, str, str]:
    """(grid, kind, label) for a map path, :class:`Grid` or bool/0-1 array.

    ``kind`` is "yaml", "image", "npy", "grid" or "array". Raises :class:`MapError` for
    unreadable maps and maps above the size limit (checked from the file header first).
    """
    from igprm.mapio import YAML_SUFFIXES, load_map

    if isinstance(source, Grid):
        grid, kind, label = source, "grid", "map"
    elif isinstance(source, (str, os.PathLike)):
        path = Path(source)
        if path.is_file():
            shape = _header_shape(path, strict)
            if shape is not None:
                check_map_size(shape, str(path))
        grid = load_map(path, strict=strict)
        suffix = path.suffix.lower()
        kind = "yaml" if suffix in YAML_SUFFIXES else "npy" if suffix == ".npy" else "image"
        label = str(path)
    elif isinstance(source, np.ndarray):
        grid, kind, label = Grid(source), "array", "map array"
    else:
        raise MapError(f"map must be a file path, a Grid or an (H, W) array, got {type(source).__name__}")
    check_map_size(grid.shape, label)
    return grid, kind, label


def default_pixels(kind: str) -> bool:
    """Whether points default to pixels for a map of this kind (images, .npy, arrays)."""
    return kind in ("image", "npy", "array")


def map_point(grid: Grid, point: Any, name: str = "point", *, pixels: bool = False) -> np.ndarray:
    """A caller's point (x, y) -> checked pixel point of ``grid``, float64 (2,).

    ``point`` is in world metres, or in pixels with ``pixels=True``.

    Raises:
        PointError: not two finite numbers, off the map, in or touching an obstacle cell;
            the message names the nearest free point in the caller's coordinates.
    """
    try:
        pt = np.asarray(point, dtype=np.float64)
    except (TypeError, ValueError):
        raise PointError(f"{name} must be two numbers (x, y), got {point!r}") from None
    if pt.shape != (2,) or not np.all(np.isfinite(pt)):
        raise PointError(f"{name} must be two finite numbers (x, y), got {point!r}")
    from igprm.planning.collision import check_point, nearest_free_point

    if pixels:
        return check_point(grid.occupancy, pt, name)
    px = grid.world_to_pixel(pt)
    try:
        return check_point(grid.occupancy, px, name)
    except PointError:
        pass
    if not bool(grid.contains(px)[0]):
        corners = grid.pixel_to_world(np.array([[0, 0], [grid.width, 0], [0, grid.height],
                                                [grid.width, grid.height]], dtype=float))
        lo, hi = corners.min(axis=0), corners.max(axis=0)
        problem = (f"is outside the map (x in [{lo[0]:g}, {hi[0]:g}], y in [{lo[1]:g}, {hi[1]:g}] m"
                   f"{', not axis-aligned' if grid.origin[2] else ''})")
    elif grid.occupancy[int(px[1]), int(px[0])]:
        problem = f"lies in an obstacle cell (row {int(px[1])}, col {int(px[0])})"
    else:
        problem = "touches the border of an obstacle cell"
    near = grid.pixel_to_world(np.asarray(nearest_free_point(grid.occupancy, px)))
    raise PointError(f"{name} ({pt[0]:g}, {pt[1]:g}) m {problem}; "
                     f"nearest free point: ({near[0]:.3f}, {near[1]:.3f}) m")


def check_seed(seed: Any) -> int:
    """``seed`` as an int when it is an integer >= 0, else :class:`ParameterError`."""
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError(f"seed must be an integer >= 0, got {seed!r}")
    return int(seed)
