"""The :class:`Grid` type: an occupancy map with optional float layers and its placement
in the world.

Conventions (fixed, see docs/architecture.md):

* arrays are ``(H, W)``, row 0 at the top of the image;
* ``occupancy`` is bool, ``True`` = obstacle;
* pixel points are ``(x, y)`` floats, x along columns in ``[0, W)``, y along rows in
  ``[0, H)``; a point lies in pixel ``(row=floor(y), col=floor(x))``;
* world points are metres in the map frame given by the ROS map_server ``origin``
  ``(x, y, yaw)``: the pose of the lower-left corner of the lower-left pixel, y up.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from igprm.arraycheck import check_plain_array
from igprm.errors import MapError


@dataclass
class Grid:
    """Occupancy grid with named float layers, resolution (m/px) and origin.

    Attributes:
        occupancy: bool array (H, W), True = obstacle.
        resolution: metres per pixel (> 0).
        origin: (x, y, yaw) of the lower-left image corner in the map frame (m, m, rad).
        layers: named float32 arrays (H, W), for example ``"step_height"``.
    """

    occupancy: np.ndarray
    resolution: float = 1.0
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)
    layers: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        occ = np.asarray(self.occupancy)
        check_plain_array(occ.dtype, occ.shape, "occupancy", MapError, ndim=2)
        if occ.dtype != bool:
            if not np.all(np.isfinite(occ)):
                raise MapError("occupancy contains NaN or infinite values")
            occ = occ != 0
        self.occupancy = np.ascontiguousarray(occ, dtype=bool)
        try:
            res = float(self.resolution)
        except (TypeError, ValueError) as exc:
            raise MapError(f"resolution must be a number, got {self.resolution!r}") from exc
        if not np.isfinite(res) or res <= 0:
            raise MapError(f"resolution must be a positive number of m/px, got {self.resolution!r}")
        self.resolution = res
        origin = tuple(self.origin)
        if len(origin) == 2:
            origin = (*origin, 0.0)
        if len(origin) != 3:
            raise MapError(f"origin must be (x, y) or (x, y, yaw), got {self.origin!r}")
        try:
            origin = tuple(float(v) for v in origin)
        except (TypeError, ValueError) as exc:
            raise MapError(f"origin must hold numbers, got {self.origin!r}") from exc
        if not all(np.isfinite(origin)):
            raise MapError(f"origin must be finite, got {self.origin!r}")
        self.origin = origin  # type: ignore[assignment]
        self.layers = {name: self._check_layer(name, arr) for name, arr in dict(self.layers).items()}

    def _check_layer(self, name: str, arr: np.ndarray) -> np.ndarray:
        layer = np.asarray(arr, dtype=np.float32)
        if layer.shape != self.shape:
            raise MapError(f"layer {name!r} has shape {layer.shape}, the occupancy has {self.shape}")
        if not np.all(np.isfinite(layer)):
            raise MapError(f"layer {name!r} contains NaN or infinite values")
        return np.ascontiguousarray(layer)

    @property
    def shape(self) -> tuple[int, int]:
        """(H, W) in pixels."""
        return self.occupancy.shape  # type: ignore[return-value]

    @property
    def height(self) -> int:
        return int(self.occupancy.shape[0])

    @property
    def width(self) -> int:
        return int(self.occupancy.shape[1])

    @property
    def free(self) -> np.ndarray:
        """bool (H, W), True = free cell."""
        return ~self.occupancy

    def with_layers(self, layers: Mapping[str, np.ndarray]) -> "Grid":
        """A copy of this grid with ``layers`` added or replaced."""
        return Grid(self.occupancy.copy(), self.resolution, self.origin, {**self.layers, **layers})

    # ----------------------------------------------------------------- coordinates
    def _rotation(self) -> np.ndarray:
        yaw = self.origin[2]
        c, s = np.cos(yaw), np.sin(yaw)
        return np.array([[c, -s], [s, c]])

    def pixel_to_world(self, points: np.ndarray) -> np.ndarray:
        """Pixel points (N, 2) or (2,) as (x, y) -> world points in metres, same shape."""
        pts = np.asarray(points, dtype=np.float64)
        flat = pts.reshape(-1, 2)
        local = np.stack([flat[:, 0] * self.resolution, (self.height - flat[:, 1]) * self.resolution], axis=1)
        world = local @ self._rotation().T + np.array(self.origin[:2])
        return world.reshape(pts.shape)

    def world_to_pixel(self, points: np.ndarray) -> np.ndarray:
        """World points (N, 2) or (2,) in metres -> pixel points (x, y), same shape."""
        pts = np.asarray(points, dtype=np.float64)
        flat = pts.reshape(-1, 2)
        local = (flat - np.array(self.origin[:2])) @ self._rotation()
        pix = np.stack([local[:, 0] / self.resolution, self.height - local[:, 1] / self.resolution], axis=1)
        return pix.reshape(pts.shape)

    def contains(self, points: np.ndarray) -> np.ndarray:
        """bool (N,): whether each pixel point (x, y) lies on the map."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        return (pts[:, 0] >= 0) & (pts[:, 0] < self.width) & (pts[:, 1] >= 0) & (pts[:, 1] < self.height)

    def is_free(self, points: np.ndarray) -> np.ndarray:
        """bool (N,): whether each pixel point lies on the map in a free cell."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        inside = self.contains(pts)
        out = np.zeros(len(pts), dtype=bool)
        rows = np.floor(pts[inside, 1]).astype(np.intp)
        cols = np.floor(pts[inside, 0]).astype(np.intp)
        out[inside] = ~self.occupancy[rows, cols]
        return out
