"""Edge cost of straight segments: length (PRM) or length plus the exact cost integral over
every cell the segment passes (IG-PRM).

Cells follow the package's point convention: a point (x, y) lies in cell
(row = floor(y), col = floor(x)), so the cells of a segment are the cells of its points,
exactly the cells :func:`igprm.metrics.path_cells` reports for it (the success check of
the evaluation). With ``len(c)`` the length of the segment inside cell ``c``, ``L`` the
segment's length and ``base`` the lowest value of the cost map::

    w = (floor + base) * L + sum over the segment's cells c of (cost(c) - base) * max(len(c), step)

and ``w = 0`` for a segment of length 0. That is the integral of ``floor + cost`` along the
segment, except that every cell it passes is charged for at least ``step`` px: a segment
that clips the corner of a costly cell by a hair pays ``step * cost`` for it, not almost
nothing. ``floor`` prices length where the cost is at its lowest; a pixel at cost 1 costs
``(1 + floor) / floor`` pixels of cost-0 length (51 at the default 0.02). On a constant cost
map every edge weighs ``(floor + base) * L`` exactly, proportional to its length, so IG-PRM
finds PRM's paths. PRM edges weigh their length.

A segment through a grid corner (k, j) touches the corner's own cell (row j, col k) by the
point convention even where it passes no length in it; that cell is then charged for
``step``. A crossing within ``GRID_EPS`` (1e-9 px) of a corner counts as passing through it,
so that rounding does not pick the corner cell a segment clips by 1e-16 px; with that, the
cells and the weight do not depend on the segment's direction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from igprm.errors import ParameterError
from igprm.planning.collision import GRID_EPS, blocked_clearance, box_accept

#: Default cost per pixel of length where the cost map is at its lowest.
DEFAULT_FLOOR = 0.02
#: Default smallest length (px) charged to every cell a segment passes.
DEFAULT_STEP = 0.5
#: Name of the edge rule, for fingerprints of cached results that depend on it.
EDGE_RULE = "cell-integral-min-step"


def check_floor_step(floor: Any, step: Any) -> tuple[float, float]:
    """Validate ``floor`` (>= 0) and ``step`` (> 0); raise :class:`ParameterError` otherwise."""
    try:
        f, s = float(floor), float(step)
    except (TypeError, ValueError):
        raise ParameterError(f"floor and step must be numbers, got {floor!r} and {step!r}") from None
    if not np.isfinite(f) or f < 0:
        raise ParameterError(f"floor must be a finite number >= 0, got {floor!r}")
    if not np.isfinite(s) or s <= 0:
        raise ParameterError(f"step must be a positive number of pixels, got {step!r}")
    return f, s


# ---------------------------------------------------------------------------- traversal
class Pieces(NamedTuple):
    """Segments split where they change cell, one piece per cell they pass, in travel order.

    Attributes:
        seg: intp (P,) segment of each piece.
        cells: intp (P,) flat cell index ``row * W + col`` (clipped onto the map).
        length: float64 (P,) piece length in px (the pieces of a segment add up to it).
        keep: float64 (P,) 0 for the few zero-length pieces at grid corners that repeat a
            neighbouring piece's cell, else 1; None when there are none.
        seg_length: float64 (E,) segment lengths.
        near_grid: bool (E,) or None (unless asked for): an end point lies within
            :data:`~igprm.planning.collision.GRID_EPS` of a grid line or a crossing within it
            of a grid corner, where a closed-square contact may lie outside ``cells``.
    """

    seg: np.ndarray
    cells: np.ndarray
    length: np.ndarray
    keep: np.ndarray | None
    seg_length: np.ndarray
    near_grid: np.ndarray | None


def _near_integer(v: np.ndarray) -> np.ndarray:
    return np.abs(v - np.rint(v)) < GRID_EPS


def pieces(p0: np.ndarray, p1: np.ndarray, shape: tuple[int, int], *, near_grid: bool = False) -> Pieces:
    """Split the segments ``p0[i] -> p1[i]`` (float64 (E, 2), on the (H, W) map, E >= 1)
    into one piece per cell they pass (see :class:`Pieces`).

    Vectorised cell traversal: the crossings with the vertical grid lines x = k and the
    horizontal lines y = k are generated per segment in travel order and merged without
    sorting; each crossing moves the current cell one column or one row.
    """
    h, w = shape
    e = len(p0)
    x0, y0, x1, y1 = p0[:, 0], p0[:, 1], p1[:, 0], p1[:, 1]
    dx, dy = x1 - x0, y1 - y0
    length = np.hypot(dx, dy)
    fx0, fy0, fx1, fy1 = np.floor(x0), np.floor(y0), np.floor(x1), np.floor(y1)
    sx, sy = np.sign(fx1 - fx0), np.sign(fy1 - fy0)   # direction of the column / row steps
    nxf, nyf = np.abs(fx1 - fx0), np.abs(fy1 - fy0)
    nx, ny = nxf.astype(np.intp), nyf.astype(np.intp)
    npieces = nx + ny + 1
    ends = np.cumsum(npieces)
    first = ends - npieces                       # piece 0 of each segment
    total = int(ends[-1])
    # Vertical lines crossed, in travel order: k = fx0 + (sx > 0) + i * sx for i < nx; the
    # same for the horizontal lines.
    segx = np.repeat(np.arange(e), nx)
    posx = np.arange(len(segx), dtype=np.float64)
    posx -= (np.cumsum(nxf) - nxf)[segx]
    sxx = sx[segx]
    kx = (fx0 + (sx > 0))[segx] + posx * sxx
    tx = (kx - x0[segx]) / dx[segx]
    np.minimum(np.maximum(tx, 0.0, out=tx), 1.0, out=tx)
    yt = y0[segx] + tx * dy[segx]
    # A crossing within GRID_EPS of a grid corner passes through it (rounding of t * dy
    # would otherwise decide, by 1e-16 px, which of two corner cells the segment clips).
    snap = np.rint(yt)
    yt = np.where(np.abs(yt - snap) <= GRID_EPS, snap, yt)
    segy = np.repeat(np.arange(e), ny)
    posy = np.arange(len(segy), dtype=np.float64)
    posy -= (np.cumsum(nyf) - nyf)[segy]
    syy = sy[segy]
    ky = (fy0 + (sy > 0))[segy] + posy * syy
    ty = (ky - y0[segy]) / dy[segy]
    np.minimum(np.maximum(ty, 0.0, out=ty), 1.0, out=ty)
    # Merge each segment's x and y crossings by t without sorting: an x crossing comes after
    # the horizontal lines its point has passed (ties: x first); the y crossings fill the
    # other slots in order, so the merge is a valid interleaving even where rounding errs.
    syx = sy[segx]
    passed = np.where(syx > 0, np.ceil(yt) - 1.0, -np.floor(yt))
    passed -= np.where(sy > 0, fy0, -fy0)[segx]
    passed[syx == 0] = 0.0
    np.minimum(np.maximum(passed, 0.0, out=passed), nyf[segx], out=passed)
    firstx = first[segx]
    slot_x = firstx + 1 + (posx + passed).astype(np.intp)
    free_slot = np.ones(total, dtype=bool)
    free_slot[first] = False
    free_slot[slot_x] = False
    slot_y = np.flatnonzero(free_slot)
    t_start = np.zeros(total)
    t_start[slot_x] = tx
    t_start[slot_y] = ty
    piece_len = np.empty(total)
    piece_len[:-1] = t_start[1:]
    piece_len[ends - 1] = 1.0
    piece_len -= t_start
    seg = np.repeat(np.arange(e), npieces)
    piece_len *= length[seg]
    # The cell after each crossing: an x crossing has moved posx + 1 columns and `passed`
    # rows, a y crossing posy + 1 rows and (its slot - 1 - posy) columns.
    col = np.empty(total)
    row = np.empty(total)
    col[first], row[first] = fx0, fy0
    col[slot_x] = fx0[segx] + sxx * (posx + 1.0)
    row[slot_x] = fy0[segx] + syx * passed
    row[slot_y] = fy0[segy] + syy * (posy + 1.0)
    col[slot_y] = fx0[segy] + sx[segy] * ((slot_y - first[segy] - 1) - posy)
    keep = None
    # Through a grid corner (an x crossing lands exactly on a crossed horizontal line) the
    # zero-length piece between the two crossings lies in the cell the point convention
    # gives the corner.
    on = np.flatnonzero((yt == np.floor(yt)) & (syx != 0))
    if len(on):
        s = segx[on]
        corner_row = yt[on]
        crossed = np.where(syx[on] > 0, (corner_row > fy0[s]) & (corner_row <= fy1[s]),
                           (corner_row <= fy0[s]) & (corner_row > fy1[s]))
        on, corner_row = on[crossed], corner_row[crossed]
        if len(on):
            z = slot_x[on]
            cell = corner_row * w + kx[on]
            repeat = (cell == row[z - 1] * w + col[z - 1]) | (cell == row[z + 1] * w + col[z + 1])
            keep = np.ones(total)
            keep[z[repeat]] = 0.0
            col[z] = kx[on]
            row[z] = corner_row
    np.minimum(np.maximum(col, 0, out=col), w - 1, out=col)
    np.minimum(np.maximum(row, 0, out=row), h - 1, out=row)
    row *= w
    row += col
    flags = None
    if near_grid:
        flags = _near_integer(x0) | _near_integer(y0) | _near_integer(x1) | _near_integer(y1)
        flags[segx[_near_integer(yt)]] = True
        flags[segy[_near_integer(x0[segy] + ty * dx[segy])]] = True
    return Pieces(seg, row.astype(np.intp), piece_len, keep, length, flags)


def segment_cells(p0: Any, p1: Any, shape: tuple[int, int]
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The cells each segment ``p0[i] -> p1[i]`` ((E, 2) pixel points on an (H, W) map) passes.

    Returns (segment index, row, col, length in px inside the cell), one entry per distinct
    (segment, cell), in travel order; the lengths of a segment add up to its length.
    """
    a = np.asarray(p0, dtype=np.float64).reshape(-1, 2)
    b = np.asarray(p1, dtype=np.float64).reshape(-1, 2)
    if len(a) == 0:
        empty = np.zeros(0, dtype=np.intp)
        return empty, empty, empty, np.zeros(0)
    seg, flat, piece_len, keep, _, _ = pieces(a, b, shape)
    if keep is not None:
        mask = keep > 0
        seg, flat, piece_len = seg[mask], flat[mask], piece_len[mask]
    rows, cols = np.divmod(flat, shape[1])
    return seg, rows, cols, piece_len


# ----------------------------------------------------------------------------- weights
@dataclass(frozen=True)
class EdgeCost:
    """A cost map prepared for the IG-PRM edge rule (see :func:`edge_cost`).

    Attributes:
        flat: (H * W,) the cost map, row-major: float32 for a float32 map, else float64.
        shape: (H, W).
        base: the lowest cost on the map.
        floor, step: the rule's parameters.
        clearance: float64 (H, W) or None; a lower bound (chessboard) of the distance in px
            from a cell's closed square to any cell whose cost exceeds ``base`` or, when
            prepared with an occupancy, that is an obstacle, for
            :func:`~igprm.planning.collision.box_exits` (segments inside the boxes cross only
            free cells at ``base``).
        with_obstacles: whether ``clearance`` counts the obstacles of an occupancy too.
        has_boxes: whether any cell of ``clearance`` has a box (``>= 1``); on a soft cost
            map with no flat region none has, and box tests can be skipped.
    """

    flat: np.ndarray
    shape: tuple[int, int]
    base: float
    floor: float
    step: float
    clearance: np.ndarray | None
    with_obstacles: bool = False
    has_boxes: bool = True

    def extra(self, parts: Pieces) -> np.ndarray:
        """float64 (E,): the cell charges ``sum (cost - base) * max(len, step)`` per segment."""
        charge = self.flat.take(parts.cells).astype(np.float64, copy=False)
        charge -= self.base
        charge *= np.maximum(parts.length, self.step)
        if parts.keep is not None:
            charge *= parts.keep
        extra = np.bincount(parts.seg, weights=charge, minlength=len(parts.seg_length))
        extra[parts.seg_length == 0] = 0.0       # a segment without length moves nowhere
        return extra

    def flat_accept(self, p0: np.ndarray, p1: np.ndarray) -> np.ndarray | None:
        """bool (E,): segments that certainly pass only cells at ``base`` (weight
        ``(floor + base) * L``), or None without a clearance table."""
        return None if self.clearance is None else box_accept(self.clearance, p0, p1)

    def weights(self, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
        """float64 (E,) weights of the segments ``p0[i] -> p1[i]`` ((E, 2) points on the map)."""
        d = p1 - p0
        length = np.hypot(d[:, 0], d[:, 1])
        out = (self.floor + self.base) * length
        if len(p0) == 0:
            return out
        flat = self.flat_accept(p0, p1)
        if flat is None:
            idx = None
        else:
            idx = np.flatnonzero(~flat)
            if len(idx) == 0:
                return out
            p0, p1 = p0[idx], p1[idx]
        extra = self.extra(pieces(p0, p1, self.shape))
        if idx is None:
            out += extra
        else:
            out[idx] += extra
        return out


def edge_cost(cost: np.ndarray, *, floor: float = DEFAULT_FLOOR, step: float = DEFAULT_STEP,
              quick: bool = True, occupancy: np.ndarray | None = None) -> EdgeCost:
    """Prepare the float (H, W) ``cost`` map (trusted: validate with
    :func:`igprm.costmap.check_cost_map` first) for many :meth:`EdgeCost.weights` calls.

    ``quick`` adds the clearance table that lets segments in flat (lowest-cost) regions
    skip the cell traversal; worth it when many segments are weighed on one map. With a
    bool (H, W) ``occupancy`` the table also keeps away from its obstacles, so that it can
    accept segments as collision-free too (:func:`igprm.planning.roadmap.free_and_weights`).
    """
    # float32 maps (every predicted one) are kept as they are: the charges convert what they
    # read, so the sums are those of a float64 copy, without the copy (0.14 GB at 17.6 Mpx)
    flat = np.ascontiguousarray(cost, dtype=np.float32 if cost.dtype == np.float32 else np.float64).ravel()
    h, w = cost.shape
    base = float(flat.min()) if len(flat) else 0.0
    clearance = None
    if quick:
        blocked = flat.reshape(h, w) > base
        if occupancy is not None:
            blocked |= occupancy
        clearance = blocked_clearance(blocked) if blocked.any() else np.full((h, w), np.inf)
    boxes = clearance is not None and bool(clearance.max() >= 1)
    return EdgeCost(flat, (h, w), base, float(floor), float(step), clearance, quick and occupancy is not None, boxes)


def edge_weights(p0: np.ndarray, p1: np.ndarray, cost: np.ndarray | None = None, *,
                 floor: float = DEFAULT_FLOOR, step: float = DEFAULT_STEP) -> np.ndarray:
    """float64 (E,) weights of the segments ``p0[i] -> p1[i]`` ((E, 2) pixel points on the map).

    ``cost`` None: the segment lengths in px. Otherwise the IG-PRM rule of this module on the
    float (H, W) ``cost`` (inputs are trusted: validate with :func:`igprm.costmap.check_cost_map` first).
    """
    p0 = np.asarray(p0, dtype=np.float64).reshape(-1, 2)
    p1 = np.asarray(p1, dtype=np.float64).reshape(-1, 2)
    if cost is None:
        d = p1 - p0
        return np.hypot(d[:, 0], d[:, 1])
    return edge_cost(cost, floor=floor, step=step, quick=False).weights(p0, p1)


def segment_weight(x0: float, y0: float, x1: float, y1: float, cost: np.ndarray, *,
                   floor: float = DEFAULT_FLOOR, step: float = DEFAULT_STEP, base: float | None = None) -> float:
    """The IG-PRM weight of one segment (x0, y0) -> (x1, y1) on the map, as :func:`edge_weights`
    gives it, in plain Python (for callers that weigh one motion at a time, such as OMPL
    objectives, where numpy's per-call overhead would dominate).

    ``cost``: float (H, W); ``base``: its lowest value (computed when None; pass it when
    weighing many segments on one map).
    """
    h, w = cost.shape
    lo = float(cost.min()) if base is None else float(base)
    x0, y0, x1, y1 = float(x0), float(y0), float(x1), float(y1)
    dx, dy = x1 - x0, y1 - y0
    length = math.hypot(dx, dy)
    col, row = math.floor(x0), math.floor(y0)
    nx, ny = abs(math.floor(x1) - col), abs(math.floor(y1) - row)
    sx, sy = int(dx > 0) - int(dx < 0), int(dy > 0) - int(dy < 0)
    kx, ky = col + (sx > 0), row + (sy > 0)       # the next vertical / horizontal grid line
    starts, cells, corners = [0.0], [(row, col)], [None]
    while nx or ny:                               # the merge rule of pieces()
        take_x = False
        if nx:
            tx = min(max((kx - x0) / dx, 0.0), 1.0)
            yt = y0 + tx * dy
            if abs(yt - round(yt)) <= GRID_EPS:  # through a grid corner (as pieces())
                yt = float(round(yt))
            take_x = not ny or not ((sy > 0 and ky < yt) or (sy < 0 and ky > yt))
        if take_x:
            col += sx
            starts.append(tx)
            cells.append((row, col))
            corners.append((ky, kx) if ny and yt == ky else None)
            kx += sx
            nx -= 1
        else:
            row += sy
            starts.append(min(max((ky - y0) / dy, 0.0), 1.0))
            cells.append((row, col))
            corners.append(None)
            ky += sy
            ny -= 1
    if length == 0:
        return 0.0
    ends = starts[1:] + [1.0]
    extra = 0.0
    for i, (r, c) in enumerate(cells):
        corner = corners[i]
        if corner is not None:
            if corner == cells[i - 1] or corner == cells[i + 1]:
                continue
            r, c = corner
        value = float(cost[min(max(r, 0), h - 1), min(max(c, 0), w - 1)])
        extra += (value - lo) * max((ends[i] - starts[i]) * length, step)
    return (floor + lo) * length + extra
