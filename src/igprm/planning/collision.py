"""Exact grid collision checks for points and straight segments, plus input checks for
occupancy maps and start/goal points.

Rule (conservative, no corner clipping): every obstacle cell ``(row r, col c)`` is the
*closed* square ``[c, c + 1] x [r, r + 1]`` in pixel coordinates (x, y). A point or closed
segment is free iff it lies on the map (both end points with ``0 <= x < W`` and
``0 <= y < H``; the map is convex, so the whole segment then does) and it meets no closed
obstacle square. Touching an obstacle cell at an edge or only at a corner is a collision;
the area outside the map is not an obstacle, only unreachable.

The segment test is exact up to a tolerance of :data:`GRID_EPS` px: a point closer than that
to a grid line is treated as lying on it (again the conservative side).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from igprm.errors import MapError, PointError
from igprm.grid import Grid

#: Distance (px) below which a coordinate counts as lying on a grid line.
GRID_EPS = 1e-9


# ----------------------------------------------------------------------------- inputs
def as_occupancy(grid_or_occupancy: Grid | np.ndarray) -> np.ndarray:
    """The occupancy of a :class:`Grid` or a 2-D array as a C-contiguous bool (H, W) array.

    Numeric arrays must hold only 0 and 1 (1 = obstacle). Raises :class:`MapError` otherwise.
    """
    if isinstance(grid_or_occupancy, Grid):
        return grid_or_occupancy.occupancy
    try:
        occ = np.asarray(grid_or_occupancy)
    except (TypeError, ValueError) as exc:
        raise MapError(f"occupancy must be a 2-D (H, W) array: {exc}") from exc
    if occ.ndim != 2 or occ.shape[0] < 1 or occ.shape[1] < 1:
        raise MapError(f"occupancy must be a non-empty 2-D (H, W) array, got shape {occ.shape}")
    if occ.dtype == bool:
        return np.ascontiguousarray(occ)
    if not (np.issubdtype(occ.dtype, np.integer) or np.issubdtype(occ.dtype, np.floating)):
        raise MapError(f"occupancy must be bool (True = obstacle) or 0/1 numbers, got dtype {occ.dtype}")
    bad = (occ != 0) & (occ != 1)
    if np.any(bad):
        value = occ[bad].flat[0]
        raise MapError(f"occupancy must be bool (True = obstacle) or hold only 0 and 1, found {value!r}; "
                       "threshold the map first")
    return np.ascontiguousarray(occ != 0)


def nearest_free_point(occupancy: np.ndarray, point: np.ndarray) -> tuple[float, float]:
    """Centre (x, y) of the free cell nearest to ``point`` (clamped onto the map first)."""
    occ = np.asarray(occupancy, dtype=bool)
    if occ.all():
        raise MapError("the map has no free cell")
    h, w = occ.shape
    x = float(np.clip(point[0], 0, w - 1)) if np.isfinite(point[0]) else 0.0
    y = float(np.clip(point[1], 0, h - 1)) if np.isfinite(point[1]) else 0.0
    row, col = int(y), int(x)
    from scipy import ndimage   # only for this message: not at import (planning/raster.py)

    _, (rows, cols) = ndimage.distance_transform_edt(occ, return_indices=True)
    return float(cols[row, col]) + 0.5, float(rows[row, col]) + 0.5


def check_point(occupancy: np.ndarray, point: Any, name: str = "point") -> np.ndarray:
    """Validate one planner point (x, y) in pixels against a bool (H, W) occupancy.

    Returns it as float64 (2,). Raises :class:`PointError` naming the point, the map size
    and the nearest free point when it is not two finite numbers, lies outside the map, in
    an obstacle cell, or on the border of an obstacle cell (a collision under the rule above).
    """
    try:
        pt = np.asarray(point, dtype=np.float64)
    except (TypeError, ValueError):
        raise PointError(f"{name} must be two numbers (x, y), got {point!r}") from None
    if pt.shape != (2,):
        raise PointError(f"{name} must be two numbers (x, y), got {point!r}")
    if not np.all(np.isfinite(pt)):
        raise PointError(f"{name} must be finite, got ({pt[0]}, {pt[1]})")
    h, w = occupancy.shape
    x, y = float(pt[0]), float(pt[1])
    where = f"{name} ({x:g}, {y:g})"
    size = f"the {w}x{h} map (x in [0, {w}), y in [0, {h}))"
    if not (0 <= x < w and 0 <= y < h):
        problem = f"{where} is outside {size}"
    elif occupancy[int(y), int(x)]:
        problem = f"{where} lies in obstacle cell (row {int(y)}, col {int(x)}) of {size}"
    elif _point_touches(occupancy, x, y):
        problem = f"{where} touches the border of an obstacle cell of {size}"
    else:
        return pt
    nx, ny = nearest_free_point(occupancy, pt)
    raise PointError(f"{problem}; nearest free point: ({nx:g}, {ny:g})")


def point_free(occupancy: np.ndarray, point: Any) -> bool:
    """Whether ``point`` (x, y), finite, passes :func:`check_point` on ``occupancy``, without
    the nearest-free-point search its error message needs (a distance transform of the map)."""
    h, w = occupancy.shape
    x, y = float(point[0]), float(point[1])
    return bool(0 <= x < w and 0 <= y < h and not occupancy[int(y), int(x)] and not _point_touches(occupancy, x, y))


def _point_touches(occupancy: np.ndarray, x: float, y: float) -> bool:
    """Whether the point (x, y), on the map, lies in a closed obstacle square."""
    h, w = occupancy.shape
    rows = range(max(int(np.floor(y - GRID_EPS)), 0), min(int(np.floor(y + GRID_EPS)), h - 1) + 1)
    cols = range(max(int(np.floor(x - GRID_EPS)), 0), min(int(np.floor(x + GRID_EPS)), w - 1) + 1)
    return any(occupancy[r, c] for r in rows for c in cols)


def _as_points(points: Any, name: str) -> np.ndarray:
    try:
        pts = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError):
        raise PointError(f"{name} must be an (N, 2) array of (x, y) points") from None
    if pts.ndim == 1 and pts.shape == (2,):
        pts = pts[None]
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise PointError(f"{name} must be an (N, 2) array of (x, y) points, got shape {pts.shape}")
    return pts


# ------------------------------------------------------------------------ collisions
@dataclass(frozen=True)
class CollisionMaps:
    """Look-up tables for fast exact checks on one occupancy (see :func:`collision_maps`).

    Attributes:
        shape: (H, W) of the occupancy.
        pad: bool (H + 2, W + 2), the occupancy with a free one-cell border (index +1).
        vline: bool (H + 2, W + 1); ``vline[r, k]`` = a cell on either side of the vertical
            grid line x = k in padded row r is an obstacle.
        hline: bool (H + 1, W + 2); the same for the horizontal grid line y = k.
        clearance: float64 (H, W), a lower bound (chessboard) of the distance in px from any
            point of a cell's closed square to any obstacle cell's closed square (inf
            without obstacles).
    """

    shape: tuple[int, int]
    pad: np.ndarray
    vline: np.ndarray
    hline: np.ndarray
    clearance: np.ndarray


def collision_maps(occupancy: np.ndarray, *, quick: bool = True) -> CollisionMaps:
    """Build the :class:`CollisionMaps` of a bool (H, W) occupancy (trusted input).

    ``quick=False`` leaves out the clearance table (all zero: no quick accept), which saves
    the distance transform where another table does the quick accept.
    """
    h, w = occupancy.shape
    pad = np.zeros((h + 2, w + 2), dtype=bool)
    pad[1:-1, 1:-1] = occupancy
    if not quick:
        clearance = np.broadcast_to(np.float64(0.0), (h, w))
    elif occupancy.any():
        clearance = blocked_clearance(occupancy)
    else:
        clearance = np.full((h, w), np.inf)
    return CollisionMaps((h, w), pad, pad[:, :-1] | pad[:, 1:], pad[:-1, :] | pad[1:, :], clearance)


def blocked_clearance(blocked: np.ndarray) -> np.ndarray:
    """float64 (H, W): for each cell a lower bound (chessboard, px) of the distance from its
    closed square to the closed square of any True cell of ``blocked`` (bool (H, W), some
    True), for :func:`box_exits`."""
    # Squares at cell offset (di, dj) are sqrt(max(|di|-1, 0)^2 + max(|dj|-1, 0)^2) >=
    # max(|di|-1, |dj|-1, 0) apart: the chessboard distance to the 3x3-dilated cells.
    from igprm.planning.raster import chessboard_distance, dilate3

    return chessboard_distance(dilate3(blocked)).astype(np.float64)


def _rows_cols(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Padded indices of the cells whose closed extent along one axis contains ``v``.

    For ``0 <= v < size`` both lie in [0, size + 1], inside the padded tables.
    """
    lo = np.floor(v - GRID_EPS).astype(np.intp) + 1
    hi = np.floor(v + GRID_EPS).astype(np.intp) + 1
    return lo, hi


def _touches(maps: CollisionMaps, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """bool: whether each point (x, y) on the map lies in a closed obstacle square."""
    c0, c1 = _rows_cols(x)
    r0, r1 = _rows_cols(y)
    pad = maps.pad
    return pad[r0, c0] | pad[r0, c1] | pad[r1, c0] | pad[r1, c1]


def _inside(shape: tuple[int, int], pts: np.ndarray) -> np.ndarray:
    h, w = shape
    return (pts[:, 0] >= 0) & (pts[:, 0] < w) & (pts[:, 1] >= 0) & (pts[:, 1] < h)


def _crossings(a0: np.ndarray, a1: np.ndarray, b0: np.ndarray, b1: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where segments cross the grid lines ``a = integer``: (segment index, a, b) arrays.

    Segments parallel to those lines (``a0 == a1``) are skipped: their grid-line points are
    found by the crossings of the other axis and the end points.
    """
    first = np.ceil(np.minimum(a0, a1))
    da = a1 - a0
    count = np.floor(np.maximum(a0, a1)).astype(np.intp) - first.astype(np.intp) + 1
    count[da == 0] = 0
    seg = np.repeat(np.arange(len(a0)), count)
    a = np.repeat(first - np.cumsum(count) + count, count) + np.arange(len(seg))
    # Interpolate by the segment parameter t in [0, 1] (a slope db / da could overflow).
    t = (a - np.repeat(a0, count)) / np.repeat(da, count)
    np.minimum(t, 1.0, out=t)
    np.maximum(t, 0.0, out=t)
    b = np.repeat(b0, count) + t * np.repeat(b1 - b0, count)
    return seg, a.astype(np.intp), b


def box_exits(clearance: np.ndarray, p0: np.ndarray, p1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where segments ``p0[i] -> p1[i]`` leave the blocked-free boxes around their end cells.

    ``clearance``: (H, W), for each cell a lower bound ``r`` (chessboard, px) of the distance
    from its closed square to any blocked cell's closed square (as
    :attr:`CollisionMaps.clearance`). Where ``r >= 1`` the cell is not blocked and the open
    box of the cell widened by ``r`` on every side meets no blocked square (a cell with
    ``r = 0`` may be blocked itself and gets no box). Returns float64 (E,) arrays
    (``t_leave``, ``t_back``): the segment parameter at which a segment leaves its first end
    cell's box, and one minus the parameter at which it enters its second end cell's box
    (0 without a box). The segment lies inside the union of the two boxes, and so meets no
    blocked cell, when ``t_leave + t_back > 1``. Points must be on the map.
    """
    x0, y0, x1, y1 = p0[:, 0], p0[:, 1], p1[:, 0], p1[:, 1]
    fx0, fy0, fx1, fy1 = np.floor(x0), np.floor(y0), np.floor(x1), np.floor(y1)
    r0 = clearance[fy0.astype(np.intp), fx0.astype(np.intp)]
    r1 = clearance[fy1.astype(np.intp), fx1.astype(np.intp)]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        t_leave = _leave(x0 - fx0, x1 - x0, r0)
        np.minimum(t_leave, _leave(y0 - fy0, y1 - y0, r0), out=t_leave)
        t_back = _leave(x1 - fx1, x0 - x1, r1)  # leaving box 1 backwards from p1
        np.minimum(t_back, _leave(y1 - fy1, y0 - y1, r1), out=t_back)
    t_leave[r0 < 1] = 0.0
    t_back[r1 < 1] = 0.0
    return t_leave, t_back


def _leave(frac: np.ndarray, d: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Along one axis, the segment parameter where a segment from a point at ``frac`` in its
    cell, moving ``d`` px, leaves the cell widened by ``r`` (inf when ``d == 0``)."""
    t = np.where(d > 0, 1.0 - frac, frac)
    t += r
    t /= np.abs(d)
    return t


def box_accept(clearance: np.ndarray, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """bool (E,): segments that lie inside the union of the blocked-free boxes around their
    end cells (see :func:`box_exits`), and so certainly meet no blocked cell."""
    t_leave, t_back = box_exits(clearance, p0, p1)
    return t_leave + t_back > 1.0


def middle_parts(p0: np.ndarray, p1: np.ndarray, t_leave: np.ndarray, t_back: np.ndarray,
                 margin: float = 0.25) -> tuple[np.ndarray, np.ndarray]:
    """The part of each segment outside its two end boxes (:func:`box_exits`, for segments
    with ``t_leave + t_back <= 1``), extended ``margin`` px into the boxes on either side.

    Everything a segment meets outside that part lies inside the open boxes, so a test of
    the part decides for the whole segment. Returns (E, 2) start and end points; a part that
    reaches an end point has that exact end point.
    """
    d = p1 - p0
    with np.errstate(divide="ignore"):
        pad = margin / np.hypot(d[:, 0], d[:, 1])
    t_a = np.maximum(t_leave - pad, 0.0)
    t_b = np.maximum(t_back - pad, 0.0)            # measured back from p1
    return p0 + t_a[:, None] * d, p1 - t_b[:, None] * d


def segments_free_fast(maps: CollisionMaps, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """:func:`segments_free` on prepared :class:`CollisionMaps`, without input checks.

    ``p0``, ``p1``: float64 (E, 2) end points, all finite and on the map. Returns bool (E,).
    """
    free = np.ones(len(p0), dtype=bool)
    # Quick accept: segments inside the obstacle-free boxes around their end cells; the
    # others lose those boxes, and then the boxes around the ends of what is left, and are
    # tested exactly on the rest.
    idx = np.arange(len(p0))
    q0, q1 = p0, p1
    for _ in range(2):
        t_leave, t_back = box_exits(maps.clearance, q0, q1)
        left = np.flatnonzero(t_leave + t_back <= 1.0)
        idx = idx[left]
        if len(idx) == 0:
            return free
        q0, q1 = middle_parts(q0[left], q1[left], t_leave[left], t_back[left])
    free[idx] = exact_free(maps, q0, q1)
    return free


def exact_free(maps: CollisionMaps, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """The exact closed-square test of :func:`segments_free_fast`, without the quick accept."""
    x0, y0, x1, y1 = p0[:, 0], p0[:, 1], p1[:, 0], p1[:, 1]
    # Every cell the closed segment touches contains, in its closed square, one of its break
    # points: the end points and the crossings with the grid lines. Testing those is exact.
    m = len(p0)
    hit = _touches(maps, np.concatenate([x0, x1]), np.concatenate([y0, y1]))
    bad = hit[:m] | hit[m:]
    sx, kx, yx = _crossings(x0, x1, y0, y1)   # vertical lines x = kx, at heights yx
    r0, r1 = _rows_cols(yx)
    bad[sx[maps.vline[r0, kx] | maps.vline[r1, kx]]] = True
    sy, ky, xy = _crossings(y0, y1, x0, x1)   # horizontal lines y = ky, at xy
    c0, c1 = _rows_cols(xy)
    bad[sy[maps.hline[ky, c0] | maps.hline[ky, c1]]] = True
    return ~bad


def segments_free(occupancy: Grid | np.ndarray, p0: Any, p1: Any) -> np.ndarray:
    """bool (E,): whether each closed segment ``p0[i] -> p1[i]`` is collision-free.

    ``occupancy``: bool (H, W) or a :class:`Grid`; ``p0``, ``p1``: (E, 2) or (2,) pixel
    points (x, y). Exact under the closed-cell rule of this module (touching an obstacle
    cell, even at a corner, collides; end points off the map collide).
    """
    occ = as_occupancy(occupancy)
    a, b = _as_points(p0, "p0"), _as_points(p1, "p1")
    if a.shape != b.shape:
        raise PointError(f"p0 and p1 must have the same shape, got {a.shape} and {b.shape}")
    out = np.zeros(len(a), dtype=bool)
    ok = np.all(np.isfinite(a), axis=1) & np.all(np.isfinite(b), axis=1)
    ok[ok] = _inside(occ.shape, a[ok]) & _inside(occ.shape, b[ok])
    out[ok] = segments_free_fast(collision_maps(occ), a[ok], b[ok])
    return out


def points_free(occupancy: Grid | np.ndarray, points: Any) -> np.ndarray:
    """bool (N,): whether each pixel point (x, y) is on the map and touches no obstacle cell."""
    occ = as_occupancy(occupancy)
    pts = _as_points(points, "points")
    ok = np.all(np.isfinite(pts), axis=1)
    ok[ok] = _inside(occ.shape, pts[ok])
    out = np.zeros(len(pts), dtype=bool)
    out[ok] = ~_touches(collision_maps(occ), pts[ok, 0], pts[ok, 1])
    return out


def path_free(occupancy: Grid | np.ndarray, path: Any) -> bool:
    """Whether a polyline ``path`` (N, 2) of pixel points is collision-free (N >= 1)."""
    pts = _as_points(path, "path")
    if len(pts) == 0:
        raise PointError("path must hold at least one point")
    if len(pts) == 1:
        return bool(points_free(occupancy, pts)[0])
    return bool(np.all(segments_free(occupancy, pts[:-1], pts[1:])))
