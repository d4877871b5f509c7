"""Maps at the model's working pixel scale: integer resampling, cost maps back to the
original resolution, and the roadmap size by free area (tiled prediction of a working map
is :mod:`igprm.costs.tiling`).

Working scale
    A model works best on maps whose pixels have the size of its training maps' pixels
    (``CostModel.pixel_scale``, metres per pixel, from the checkpoint's
    ``data.pixel_scale_m`` when ``data.pixel_scale_source`` is ``"manifest"``). A model
    without a recorded scale (the synthetic model: its maps are in pixels, with no metric
    size) runs on the map's own pixels. This is the one working-scale rule: the CLI, the
    Python API, the web page, evaluation and benchmarks all take it from
    :func:`model_scale`.

Resampling (:class:`Resampling`)
    Always by an integer factor, so working pixels and original pixels nest exactly:

    * ``down = round(scale / resolution)`` when the map is finer than the scale: a working
      cell covers ``down x down`` original cells and is an **obstacle when any of them is**
      (the rule the indoor training maps were resized with; thin SLAM walls survive it).
      Rows and columns beyond the map's last full block are padded with obstacle, and the
      working origin moves so that working and original pixels map to the same world points.
    * ``up = round(resolution / scale)`` when the map is coarser: each original cell becomes
      ``up x up`` identical working cells.

    Both are conservative: a point or segment free on the working map is free on the
    original map under the exact closed-cell collision rule (:mod:`igprm.planning.collision`).
    Extra float layers (e.g. ``step_height``) take the block maximum, or are repeated.

Roadmap size (:func:`node_count`)
    ``nodes = clip(round(density * free working pixels), MIN_NODES, MAX_NODES)`` with the
    default density :data:`DEFAULT_NODE_DENSITY` = 0.2 node per free working pixel (the
    paper's 300-400 nodes on 64 x 64 crops about half free are 0.15-0.2; on the Willow
    Garage map it joins 97.5 % of random pairs of connected points, docs/dropin.md). At a
    working scale of 0.25 m/px that is 3.2 nodes per free square metre, and the default is
    capped there: at most :data:`MAX_NODES_PER_M2` = 3.2 nodes per free square metre, which
    binds at finer working scales (the building model's 0.1 m/px: 0.032 per pixel).
    Measured on the Willow map with the building model (20 pairs, wide-passage sentence):
    path cost 2.21 at 0.03 nodes per pixel against 2.13 at 0.2, every pair found, roadmap
    and prediction 345 ms instead of 970 ms; `igprm bench effect` gives the same fractions
    (0.963 / 1.000) at 3.2 and at 20 nodes per square metre.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from igprm.errors import ParameterError
from igprm.grid import Grid

logger = logging.getLogger(__name__)

#: Largest up-sampling factor (a map coarser than the model's scale by more is refused).
MAX_UP = 16
#: Default roadmap density: nodes per free working pixel.
DEFAULT_NODE_DENSITY = 0.2
#: Most nodes per free square metre the default density gives (fine working scales).
MAX_NODES_PER_M2 = 3.2
#: Fewest and most roadmap nodes the density rule gives.
MIN_NODES, MAX_NODES = 300, 20000


@dataclass(frozen=True)
class Resampling:
    """An integer change of pixel size between an original map and its working map.

    Attributes:
        down: original pixels per working pixel along each axis (>= 1).
        up: working pixels per original pixel along each axis (>= 1); one of the two is 1.
    """

    down: int = 1
    up: int = 1

    def __post_init__(self) -> None:
        for name in ("down", "up"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise ParameterError(f"resampling factor {name} must be an integer >= 1, got {v!r}")
        if self.down > 1 and self.up > 1:
            raise ParameterError(f"resampling cannot go both down ({self.down}) and up ({self.up})")

    @property
    def ratio(self) -> float:
        """Working pixels per original pixel (``up / down``)."""
        return self.up / self.down

    @property
    def identity(self) -> bool:
        return self.down == 1 and self.up == 1

    def working_shape(self, shape: tuple[int, int]) -> tuple[int, int]:
        """(H, W) of the working map of an original map of ``shape``."""
        h, w = shape
        return (-(-h // self.down) * self.up, -(-w // self.down) * self.up)

    def working_resolution(self, resolution: float) -> float:
        """Metres per working pixel."""
        return float(resolution) * self.down / self.up

    def to_working(self, points: Any) -> np.ndarray:
        """Original pixel points (x, y) -> working pixel points, float64, same shape."""
        return np.asarray(points, dtype=np.float64) * self.up / self.down

    def to_original(self, points: Any) -> np.ndarray:
        """Working pixel points (x, y) -> original pixel points, float64, same shape."""
        return np.asarray(points, dtype=np.float64) * self.down / self.up


def model_scale(model: Any) -> float | None:
    """Working pixel size (m/px) of ``model``: its recorded training scale, else None (the
    map's own pixels; see the module docstring)."""
    data = getattr(model, "data", {}) or {}
    if data.get("pixel_scale_source") == "manifest":
        scale = float(getattr(model, "pixel_scale", data.get("pixel_scale_m", 0.0)))
        if math.isfinite(scale) and scale > 0:
            return scale
        logger.warning("model records an unusable pixel scale %r; planning on the map's own pixels", scale)
    return None


def choose_resampling(resolution: float, scale: float | None) -> Resampling:
    """The integer :class:`Resampling` that brings ``resolution`` (m/px) closest to
    ``scale`` (m/px); identity when ``scale`` is None.

    Raises:
        ParameterError: ``scale`` not a positive number, or the map coarser than it by more
            than :data:`MAX_UP`.
    """
    if scale is None:
        return Resampling()
    try:
        s = float(scale)
    except (TypeError, ValueError):
        raise ParameterError(f"scale must be a positive number of m/px, got {scale!r}") from None
    if not (math.isfinite(s) and s > 0):
        raise ParameterError(f"scale must be a positive number of m/px, got {scale!r}")
    ratio = s / float(resolution)
    if ratio >= 1.0:
        return Resampling(down=max(1, int(round(ratio))))
    up = max(1, int(round(1.0 / ratio)))
    if up > MAX_UP:
        raise ParameterError(f"the map's {resolution:g} m/px is more than {MAX_UP} times coarser than "
                             f"the working scale {s:g} m/px; resample the map first")
    return Resampling(up=up)


def _pad_blocks(arr: np.ndarray, down: int, value: Any) -> np.ndarray:
    h, w = arr.shape
    ph, pw = (-h) % down, (-w) % down
    if not (ph or pw):
        return arr
    if value is None:
        return np.pad(arr, ((0, ph), (0, pw)), mode="edge")
    return np.pad(arr, ((0, ph), (0, pw)), mode="constant", constant_values=value)


def block_max(arr: np.ndarray, down: int, pad_value: Any = None) -> np.ndarray:
    """Maximum over ``down x down`` blocks of a 2-D array; the last partial blocks are
    padded with ``pad_value`` (None: the edge values)."""
    if down == 1:
        return np.ascontiguousarray(arr)
    a = _pad_blocks(np.asarray(arr), down, pad_value)
    # the maximum of the down^2 strided views, elementwise: the same values as a reshaped
    # .max(axis=(1, 3)) (NaN included), 20-40x faster (numpy's strided multi-axis reduction
    # took 40 ms on Willow's 1.1 Mpx occupancy, once per new sentence)
    out = a[0::down, 0::down].copy()
    for i in range(down):
        for j in range(down):
            if i or j:
                np.maximum(out, a[i::down, j::down], out=out)
    return out


def _repeat(arr: np.ndarray, up: int) -> np.ndarray:
    return np.ascontiguousarray(np.repeat(np.repeat(arr, up, axis=0), up, axis=1)) if up > 1 else arr


def resample_grid(grid: Grid, resampling: Resampling) -> Grid:
    """The working map of ``grid`` (module docstring): occupancy by the any-obstacle rule
    (or repeated), layers by block maximum (or repeated), resolution and origin adjusted so
    that ``working.pixel_to_world(p) == grid.pixel_to_world(resampling.to_original(p))``."""
    rs = resampling
    if rs.identity:
        return grid
    if rs.down > 1:
        occ = block_max(grid.occupancy, rs.down, True)
        layers = {k: block_max(v, rs.down) for k, v in grid.layers.items()}
    else:
        occ = _repeat(grid.occupancy, rs.up)
        layers = {k: _repeat(v, rs.up) for k, v in grid.layers.items()}
    hw = occ.shape[0]
    x0, y0 = grid.pixel_to_world(rs.to_original(np.array([0.0, float(hw)])))
    return Grid(occ, rs.working_resolution(grid.resolution), (float(x0), float(y0), grid.origin[2]), layers)


def cost_to_working(cost: np.ndarray, resampling: Resampling) -> np.ndarray:
    """An original-resolution cost map (H, W) at working resolution: block maximum
    (padding cost 1) or repeated. float32."""
    rs = resampling
    c = np.asarray(cost, dtype=np.float32)
    out = block_max(c, rs.down, np.float32(1.0)) if rs.down > 1 else _repeat(c, rs.up)
    return np.ascontiguousarray(out, dtype=np.float32)


def cost_to_original(cost: np.ndarray, resampling: Resampling, shape: tuple[int, int]) -> np.ndarray:
    """A working cost map back at the original ``shape`` (H, W): each original cell takes
    the cost of its working cell (down) or the mean of its ``up x up`` working cells. float32."""
    rs = resampling
    c = np.asarray(cost, dtype=np.float32)
    h, w = shape
    if rs.down > 1:
        out = np.repeat(np.repeat(c, rs.down, axis=0)[:h], rs.down, axis=1)[:, :w]
    elif rs.up > 1:
        out = c[:h * rs.up, :w * rs.up].reshape(h, rs.up, w, rs.up).mean(axis=(1, 3))
    else:
        out = c
    return np.ascontiguousarray(out, dtype=np.float32)


def node_count(free_pixels: int, density: float | None = None, *, resolution: float | None = None,
               minimum: int = MIN_NODES, maximum: int = MAX_NODES) -> int:
    """Roadmap nodes for ``free_pixels`` free working pixels: ``round(density * free)``
    clipped to [minimum, maximum].

    ``density`` None is the default rule: :data:`DEFAULT_NODE_DENSITY` per free working
    pixel, but at most :data:`MAX_NODES_PER_M2` per free square metre of a working map of
    ``resolution`` m/px (at 0.1 m/px that is 0.032 per pixel; at 0.25 m/px and coarser the
    cap does not bind). A given ``density`` is used as it is."""
    if density is None:
        density = DEFAULT_NODE_DENSITY
        if resolution is not None and math.isfinite(float(resolution)) and resolution > 0:
            density = min(density, MAX_NODES_PER_M2 * float(resolution) ** 2)
    try:
        d = float(density)
    except (TypeError, ValueError):
        raise ParameterError(f"density must be a positive number of nodes per free working px, got {density!r}") from None
    if not (math.isfinite(d) and d > 0):
        raise ParameterError(f"density must be a positive number of nodes per free working px, got {density!r}")
    return int(min(max(round(d * int(free_pixels)), minimum), maximum))
