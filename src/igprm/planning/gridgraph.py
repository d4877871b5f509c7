"""Grid-graph helpers on occupancy maps: exact-check tables for a few segments, an
8-connected cell graph, joining a point to the free cells of a coarser working map, and
re-planning one colliding segment with grid A*.

All points are (x, y) float pixel coordinates; cells are (row, col); occupancy is bool
(H, W) with True = obstacle. Depends only on :mod:`igprm.planning` and numpy/scipy.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from igprm.errors import PointError
from igprm.planning.astar import astar
from igprm.planning.collision import CollisionMaps
from igprm.planning.raster import grid_edges as grid_edges  # importable from here too


def exact_maps(occupancy: np.ndarray) -> CollisionMaps:
    """:class:`~igprm.planning.collision.CollisionMaps` for exact segment checks only:
    the grid-line tables as :func:`~igprm.planning.collision.collision_maps` builds them,
    with a zero clearance (no quick accept), which skips the distance transform of the
    whole map (about 1 s at 17 Mpx) for the few segments of one path."""
    h, w = occupancy.shape
    pad = np.zeros((h + 2, w + 2), dtype=bool)
    pad[1:-1, 1:-1] = occupancy
    return CollisionMaps((h, w), pad, pad[:, :-1] | pad[:, 1:], pad[:-1, :] | pad[1:, :],
                         np.broadcast_to(np.float64(0.0), (h, w)))


def dedupe_path(points: np.ndarray) -> np.ndarray:
    """``points`` without consecutive duplicates (float64 (N, 2), a copy)."""
    pts = np.asarray(points, dtype=np.float64)
    if len(pts) < 2:
        return pts.copy()
    keep = np.concatenate([[True], np.any(np.diff(pts, axis=0) != 0, axis=1)])
    return pts[keep].copy()


def grid_graph(free: np.ndarray) -> csr_matrix:
    """8-connected graph over the cells of ``free`` (bool (h, w)): :func:`grid_edges` as a
    sparse (h*w, h*w) matrix."""
    h, w = free.shape
    s, d, ww = grid_edges(free)
    return csr_matrix((ww, (s, d)), shape=(h * w, h * w))


def grid_join(occ: np.ndarray, working_occ: np.ndarray, down: int, up: int, p: np.ndarray,
              radius: int) -> tuple[np.ndarray, tuple[int, int]] | None:
    """Shortest 8-connected path over free original cells within ``radius`` px of ``p``'s
    cell to the nearest cell whose working cell is free.

    Returns ((K, 2) original (row, col) cells from p's cell to that cell, working
    (row, col) of its (first) working cell), or None when no such cell is reachable in
    the window.
    """
    h, w = occ.shape
    r, c = int(p[1]), int(p[0])
    r0, r1, c0, c1 = max(0, r - radius), min(h, r + radius + 1), max(0, c - radius), min(w, c + radius + 1)
    free = ~occ[r0:r1, c0:c1]
    rows = np.arange(r0, r1) * up // down
    cols = np.arange(c0, c1) * up // down
    target = free & ~working_occ[rows[:, None], cols[None, :]]
    ww = c1 - c0
    src = (r - r0) * ww + (c - c0)
    dist, pred = dijkstra(grid_graph(free), directed=False, indices=src, return_predecessors=True)
    dist = np.where(target.ravel(), dist, np.inf)
    best = int(np.argmin(dist))
    if not np.isfinite(dist[best]):
        return None
    chain = [best]
    while chain[-1] != src:
        chain.append(int(pred[chain[-1]]))
    cells = np.array(np.divmod(np.asarray(chain[::-1]), ww)).T + np.array([r0, c0])
    br, bc = cells[-1]
    return cells, (int(br * up // down), int(bc * up // down))


def repair_segment(occ: np.ndarray, cost: np.ndarray | None, a: np.ndarray, b: np.ndarray,
            margin: int) -> np.ndarray | None:
    """Grid A* from ``a`` to ``b`` (original px) on a window around them, then on one four
    times wider; None when both fail."""
    h, w = occ.shape
    for m in (margin, 4 * margin):
        x0 = max(0, int(min(a[0], b[0])) - m)
        x1 = min(w, int(max(a[0], b[0])) + m + 1)
        y0 = max(0, int(min(a[1], b[1])) - m)
        y1 = min(h, int(max(a[1], b[1])) + m + 1)
        off = np.array([x0, y0], dtype=np.float64)
        sub_cost = None if cost is None else cost[y0:y1, x0:x1]
        try:
            res = astar(occ[y0:y1, x0:x1], sub_cost, a - off, b - off,
                        policy="prm" if cost is None else "igprm")
        except PointError:
            return None
        if res.success:
            return res.path + off
    return None

