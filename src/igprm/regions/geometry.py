"""Polygon geometry of named regions: ring checks (finite, >= 3 points, non-zero area, no
self-intersection), cell-centre masks on a :class:`~igprm.grid.Grid`, and the outline of a
raster mask as polygons.

A *ring* is float64 (N, 2), N >= 3, of (x, y) points, not repeating its first point. A
*part* is ``(exterior, holes)``: one exterior ring and a tuple of hole rings. A region's
geometry is a tuple of parts (one for a plain polygon); a point is inside when it is inside
some part's exterior and none of that part's holes.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from igprm.errors import RegionError
from igprm.grid import Grid

Ring = np.ndarray
Part = tuple[np.ndarray, tuple[np.ndarray, ...]]

#: Segment pairs tested at once by the self-intersection check (memory bound).
_PAIR_CHUNK = 1 << 20


def parse_ring(points: Any, where: str) -> Ring:
    """A checked ring from ``points`` ([[x, y], ...], metres or pixels).

    Drops a closing point equal to the first and consecutive repeated points. Raises
    :class:`RegionError` naming ``where`` for non-numeric or non-finite coordinates, fewer
    than 3 distinct points, zero area or a self-intersecting outline.
    """
    if isinstance(points, (str, bytes)) or not isinstance(points, (Sequence, np.ndarray)):
        raise RegionError(f"{where}: polygon must be a list of [x, y] points, got {type(points).__name__}")
    rows = []
    for i, p in enumerate(points):
        if isinstance(p, (str, bytes)) or not isinstance(p, (Sequence, np.ndarray)) or len(p) != 2:
            raise RegionError(f"{where}: point {i} must be [x, y], got {p!r}")
        if isinstance(p[0], (bool, str)) or isinstance(p[1], (bool, str)):
            raise RegionError(f"{where}: point {i} must hold two numbers, got {p!r}")
        try:
            x, y = float(p[0]), float(p[1])
        except (TypeError, ValueError):
            raise RegionError(f"{where}: point {i} must hold two numbers, got {p!r}") from None
        if not (math.isfinite(x) and math.isfinite(y)):
            raise RegionError(f"{where}: point {i} is not finite: {p!r}")
        rows.append((x, y))
    ring = np.asarray(rows, dtype=np.float64).reshape(-1, 2)
    if len(ring) >= 2 and np.array_equal(ring[0], ring[-1]):
        ring = ring[:-1]
    if len(ring):
        keep = np.ones(len(ring), dtype=bool)
        keep[1:] = np.any(ring[1:] != ring[:-1], axis=1)
        ring = ring[keep]
    if len(ring) < 3:
        raise RegionError(f"{where}: a polygon needs at least 3 distinct points, got {len(ring)}")
    spread = np.linalg.svd(ring - ring.mean(axis=0), compute_uv=False)
    if spread[1] <= 1e-9 * max(float(spread[0]), 1e-300):
        raise RegionError(f"{where}: polygon is degenerate (zero area: its points are collinear)")
    crossing = first_crossing([ring])
    if crossing is not None:
        (_, i), (_, j) = crossing
        raise RegionError(f"{where}: polygon intersects itself (edge {i} meets edge {j})")
    if signed_area(ring) == 0.0:
        raise RegionError(f"{where}: polygon is degenerate (zero area)")
    return ring


def check_part(exterior: Ring, holes: Sequence[Ring], where: str) -> Part:
    """``(exterior, holes)`` once the holes lie inside the exterior, outside each other,
    and no two rings cross or touch; RegionError naming ``where`` otherwise."""
    holes = tuple(holes)
    if holes:
        crossing = first_crossing([exterior, *holes])
        if crossing is not None:
            (a, _), (b, _) = crossing
            label = lambda k: "the outline" if k == 0 else f"hole {k - 1}"  # noqa: E731
            raise RegionError(f"{where}: {label(a)} crosses or touches {label(b)}")
        for k, hole in enumerate(holes):
            if not points_in_ring(exterior, hole[:1])[0]:
                raise RegionError(f"{where}: hole {k} lies outside the polygon")
            for m, other in enumerate(holes):
                if m != k and points_in_ring(other, hole[:1])[0]:
                    raise RegionError(f"{where}: hole {k} lies inside hole {m}")
    return exterior, holes


def signed_area(ring: Ring) -> float:
    """Shoelace area of a ring (positive when counter-clockwise in a y-up frame)."""
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def part_area(part: Part) -> float:
    """Area of a part: |exterior| minus |holes| (units of the coordinates squared)."""
    exterior, holes = part
    return abs(signed_area(exterior)) - sum(abs(signed_area(h)) for h in holes)


def _segments(rings: Sequence[Ring]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Start points, end points (S, 2), ring index and edge index (S,) of every ring edge."""
    starts = np.concatenate([r for r in rings])
    ends = np.concatenate([np.roll(r, -1, axis=0) for r in rings])
    ring_id = np.concatenate([np.full(len(r), k) for k, r in enumerate(rings)])
    edge_id = np.concatenate([np.arange(len(r)) for r in rings])
    return starts, ends, ring_id, edge_id


def _orient(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
    return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0])


def _on_segment(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Whether collinear point r lies within the bounding box of segment p-q."""
    return ((np.minimum(p[..., 0], q[..., 0]) <= r[..., 0]) & (r[..., 0] <= np.maximum(p[..., 0], q[..., 0]))
            & (np.minimum(p[..., 1], q[..., 1]) <= r[..., 1]) & (r[..., 1] <= np.maximum(p[..., 1], q[..., 1])))


def first_crossing(rings: Sequence[Ring]) -> tuple[tuple[int, int], tuple[int, int]] | None:
    """The first pair of edges ``((ring, edge), (ring, edge))`` that intersect or touch,
    ignoring the shared corner of consecutive edges of one ring; None when there is none.
    Vectorised over edge pairs in chunks (exact float orientation tests)."""
    a0, a1, rid, eid = _segments(rings)
    sizes = np.array([len(r) for r in rings])
    n = len(a0)
    lo, hi = np.minimum(a0, a1), np.maximum(a0, a1)
    rows_per_chunk = max(1, _PAIR_CHUNK // max(n, 1))
    for start in range(0, n, rows_per_chunk):
        i = np.arange(start, min(n, start + rows_per_chunk))[:, None]
        j = np.arange(n)[None, :]
        cand = j > i
        same = rid[i] == rid[j]
        size = sizes[rid[i]]
        adjacent = same & (((eid[j] - eid[i]) % size == 1) | ((eid[i] - eid[j]) % size == 1))
        cand &= ~adjacent
        # bounding boxes first: most pairs are far apart
        cand &= ((lo[i, 0] <= hi[j, 0]) & (lo[j, 0] <= hi[i, 0]) & (lo[i, 1] <= hi[j, 1]) & (lo[j, 1] <= hi[i, 1]))
        ii, jj = np.nonzero(cand)
        if not len(ii):
            continue
        ii = ii + start
        p1, q1, p2, q2 = a0[ii], a1[ii], a0[jj], a1[jj]
        o1, o2 = _orient(p1, q1, p2), _orient(p1, q1, q2)
        o3, o4 = _orient(p2, q2, p1), _orient(p2, q2, q1)
        proper = (np.sign(o1) * np.sign(o2) < 0) & (np.sign(o3) * np.sign(o4) < 0)
        touch = (((o1 == 0) & _on_segment(p1, q1, p2)) | ((o2 == 0) & _on_segment(p1, q1, q2))
                 | ((o3 == 0) & _on_segment(p2, q2, p1)) | ((o4 == 0) & _on_segment(p2, q2, q1)))
        hit = np.flatnonzero(proper | touch)
        if len(hit):
            k = hit[0]
            return (int(rid[ii[k]]), int(eid[ii[k]])), (int(rid[jj[k]]), int(eid[jj[k]]))
    return None


def points_in_ring(ring: Ring, points: np.ndarray) -> np.ndarray:
    """bool (N,): whether each point (N, 2) lies inside ``ring`` (even-odd crossing rule,
    vectorised over points; a point exactly on an edge may fall either way)."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    px, py = pts[:, 0][:, None], pts[:, 1][:, None]
    x0, y0 = ring[:, 0][None, :], ring[:, 1][None, :]
    x1, y1 = np.roll(ring[:, 0], -1)[None, :], np.roll(ring[:, 1], -1)[None, :]
    straddle = (y0 > py) != (y1 > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_cross = x0 + (py - y0) * (x1 - x0) / (y1 - y0)
    crosses = straddle & (px < x_cross)
    return (np.count_nonzero(crosses, axis=1) % 2) == 1


#: Scanlines run this far (px) above the cell centres, so that a centre lying exactly on a
#: horizontal edge falls on a fixed side.
_SCAN_OFFSET = 1e-9


def _ring_mask(ring_px: Ring, rows: slice, cols: slice) -> np.ndarray:
    """bool mask of the cell centres of the window (rows, cols) inside a pixel ring, by
    scanlines (even-odd rule): each row's edge crossings, sorted, counted strictly left of
    every centre. Off the outline this equals matplotlib's ``Path.contains_points``
    (tested); a centre exactly on the outline is inside on the region's right and bottom
    edges (larger pixel x / y) and outside on its left and top ones, whatever the vertex
    order. numpy only, so no matplotlib import."""
    ys = np.arange(rows.start, rows.stop) + 0.5 - _SCAN_OFFSET
    xs = np.arange(cols.start, cols.stop) + 0.5
    x0, y0 = ring_px[:, 0], ring_px[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    py = ys[:, None]
    straddle = (y0[None, :] > py) != (y1[None, :] > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        cross = x0[None, :] + (py - y0[None, :]) * ((x1 - x0) / (y1 - y0))[None, :]
    cross = np.sort(np.where(straddle, cross, np.inf), axis=1)
    out = np.zeros((len(ys), len(xs)), dtype=bool)
    for r in np.flatnonzero(straddle.any(axis=1)):
        out[r] = np.searchsorted(cross[r], xs, side="left") % 2 == 1
    return out


def parts_mask(parts: Sequence[Part], grid: Grid) -> np.ndarray:
    """bool (H, W) of ``grid``: True where the cell centre lies inside the geometry
    (world-metre parts). Tests only the cells within each part's bounding box."""
    mask = np.zeros(grid.shape, dtype=bool)
    h, w = grid.shape
    for exterior, holes in parts:
        ext = grid.world_to_pixel(exterior)
        c0, r0 = np.floor(ext.min(axis=0)).astype(int)
        c1, r1 = np.ceil(ext.max(axis=0)).astype(int)
        rows, cols = slice(max(r0, 0), min(r1 + 1, h)), slice(max(c0, 0), min(c1 + 1, w))
        if rows.start >= rows.stop or cols.start >= cols.stop:
            continue
        inside = _ring_mask(ext, rows, cols)
        for hole in holes:
            inside &= ~_ring_mask(grid.world_to_pixel(hole), rows, cols)
        mask[rows, cols] |= inside
    return mask


def _drop_collinear(ring: Ring) -> Ring:
    """The ring without points that lie on the straight line through their neighbours."""
    prev, nxt = np.roll(ring, 1, axis=0), np.roll(ring, -1, axis=0)
    turn = _orient(prev, ring, nxt)
    keep = np.abs(turn) > 1e-9
    return ring[keep] if keep.sum() >= 3 else ring


def mask_outline(mask: np.ndarray) -> list[tuple[np.ndarray, list[np.ndarray]]]:
    """The outline of a bool (H, W) mask as pixel-coordinate parts ``(exterior, [holes])``.

    The outline runs between cell centres (a filled contour of the mask at level 0.4), so
    the centre of every True cell lies inside it and the centre of every False cell outside:
    :func:`parts_mask` of the outline gives back ``mask`` exactly. Diagonal neighbours are
    joined (8-connectivity).
    """
    import contourpy

    m = np.asarray(mask, dtype=bool)
    if not m.any():
        return []
    z = np.pad(m, 1).astype(np.float64)
    gen = contourpy.contour_generator(z=z, fill_type=contourpy.FillType.OuterOffset, name="serial")
    points, offsets = gen.filled(0.4, 1.6)
    out = []
    for pts, offs in zip(points, offsets):
        rings = []
        for a, b in zip(offs[:-1], offs[1:]):
            ring = np.asarray(pts[a:b], dtype=np.float64)
            if len(ring) >= 2 and np.array_equal(ring[0], ring[-1]):
                ring = ring[:-1]
            # padded index j is column j - 1, whose centre is at x = j - 0.5
            rings.append(_drop_collinear(ring - 0.5))
        out.append((rings[0], rings[1:]))
    return out


def mask_depth(mask: np.ndarray) -> np.ndarray:
    """float (H, W): each cell's distance (cells) to the nearest cell outside ``mask`` (the
    map's edge counting as outside), 0 outside; computed on the mask's bounding box only."""
    from scipy import ndimage

    depth = np.zeros(mask.shape, dtype=np.float64)
    if not mask.any():
        return depth
    rows, cols = np.nonzero(mask)
    r0, r1, c0, c1 = rows.min(), rows.max() + 1, cols.min(), cols.max() + 1
    depth[r0:r1, c0:c1] = ndimage.distance_transform_edt(np.pad(mask[r0:r1, c0:c1], 1))[1:-1, 1:-1]
    return depth
