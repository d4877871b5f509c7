"""Grid A*: the reference planner over free cells, 8-connected, no corner cutting.

Graph: one node per free cell, joined to its 8 neighbours; a diagonal move needs both side
cells free (so the move's segment through the shared corner touches only free cells). A
move between the centres of cells a and b, at distance L (1 or sqrt 2), costs exactly what
the IG-PRM edge rule (:mod:`igprm.planning.edgecost`, ``step`` = its default) charges for
that segment::

    policy "igprm": (floor + base) * L + (c_a - base + c_b - base) * max(L / 2, step)
                    + (c_k - base) * step          (only for moves along the anti-diagonal)
    policy "prm":   L

with ``base`` the lowest cost on the map. A move passes half its length in each cell; a
diagonal move passes through a grid corner, and the point convention puts that corner in a
cell: for moves down-right or up-left that is a or b, for the other two diagonals the side
cell ``k`` (row of the lower cell, column of the right one), which is then charged for
``step`` as every touched cell is. Axis moves cost ``L * (floor + (c_a + c_b) / 2)`` at the
default step. The path runs from the exact start point to its cell centre, through cell
centres, and from the goal cell centre to the exact goal point; the two end pieces lie in
one free cell and are priced by the same rule, so ``PlanResult.cost`` equals
:func:`~igprm.planning.edgecost.edge_weights` summed over the path. Heuristic: octile
distance times ``floor + base`` ("igprm") or 1 ("prm"), admissible and consistent (every
move costs at least that much per px), so the path is a least-cost one.
"""

from __future__ import annotations

import heapq
import math
import time
from typing import Any

import numpy as np

from igprm.grid import Grid
from igprm.planning.collision import as_occupancy, check_point
from igprm.planning.edgecost import DEFAULT_FLOOR, DEFAULT_STEP, check_floor_step, edge_weights
from igprm.planning.result import PlanResult
from igprm.planning.policy import check_policy, policy_cost_map

_SQRT2 = math.sqrt(2.0)
_MOVES = ((-1, 0, 1.0), (1, 0, 1.0), (0, -1, 1.0), (0, 1, 1.0),
          (-1, -1, _SQRT2), (-1, 1, _SQRT2), (1, -1, _SQRT2), (1, 1, _SQRT2))


def astar(occupancy: np.ndarray | Grid, cost: np.ndarray | None, start: Any, goal: Any, *,
          floor: float = DEFAULT_FLOOR, policy: str = "igprm") -> PlanResult:
    """Least-cost 8-connected grid path from ``start`` to ``goal`` (pixel points (x, y)).

    ``occupancy``: bool (H, W) or :class:`Grid`; ``cost``: float (H, W) in [0, 1] (required
    for policy "igprm", ignored by "prm"). ``PlanResult.nodes`` counts expanded cells.
    """
    t0 = time.perf_counter()
    occ, cost_map, floor, s, g, src, dst = _inputs(occupancy, cost, start, goal, floor, policy)
    if src == dst:
        cells = [src]
        expanded = 1
    else:
        cells, expanded = _search(occ, cost_map, src, dst, floor)
    return _result(occ, cost_map, s, g, src, dst, cells, expanded, floor, t0)


def _inputs(occupancy: Any, cost: Any, start: Any, goal: Any, floor: Any, policy: str
            ) -> tuple[np.ndarray, np.ndarray | None, float, np.ndarray, np.ndarray, int, int]:
    """Checked (occupancy, cost map or None, floor, start, goal, start cell, goal cell) of a
    grid search (flat cell indices ``row * W + col``)."""
    occ = as_occupancy(occupancy)
    policy = check_policy(policy)
    floor, _ = check_floor_step(floor, 1.0)
    cost_map = policy_cost_map(policy, cost, occ.shape)
    s = check_point(occ, start, "start")
    g = check_point(occ, goal, "goal")
    w = occ.shape[1]
    return occ, cost_map, floor, s, g, int(s[1]) * w + int(s[0]), int(g[1]) * w + int(g[0])


def _result(occ: np.ndarray, cost_map: np.ndarray | None, s: np.ndarray, g: np.ndarray, src: int, dst: int,
            cells: list[int] | np.ndarray, expanded: int, floor: float, t0: float) -> PlanResult:
    """The :class:`PlanResult` of a cell chain ``cells`` (flat indices from ``src`` to
    ``dst``, empty: not connected) between the exact points ``s`` and ``g``."""
    w = occ.shape[1]
    timings = {"query_ms": (time.perf_counter() - t0) * 1e3}
    if len(cells) == 0:
        rs, cs = divmod(src, w)
        rg, cg = divmod(dst, w)
        return PlanResult.failure(
            "astar", f"no path: start cell (row {rs}, col {cs}) and goal cell (row {rg}, col {cg}) are not "
                     "connected on the 8-connected grid without corner cutting", nodes=expanded, timings=timings)
    rows, cols = np.divmod(np.asarray(cells), w)
    centres = np.stack([cols + 0.5, rows + 0.5], axis=1)
    path = np.concatenate([s[None], centres, g[None]]) if src != dst else np.stack([s, g])
    weights = edge_weights(path[:-1], path[1:], cost_map, floor=floor)
    if cost_map is not None and src != dst:
        # Inner moves by the closed form of the module doc (the edge rule on those segments).
        weights[1:-1] = _move_costs(cost_map, floor, rows, cols)
    seg = np.diff(path, axis=0)
    length = float(np.hypot(seg[:, 0], seg[:, 1]).sum())
    timings = {"query_ms": (time.perf_counter() - t0) * 1e3}
    return PlanResult(True, path, length, float(weights.sum()), "astar", expanded, 0, timings,
                      f"path found: {len(cells)} cells, length {length:.1f} px")


def window_graph(occ: np.ndarray, cost_map: np.ndarray | None, base: float, floor: float,
                 window: tuple[int, int, int, int]) -> Any:
    """The scipy CSR graph of :func:`astar`'s moves between the free cells of the window
    ``(r0, r1, c0, c1)`` of ``occ`` (nodes: flat window indices ``row * (c1 - c0) + col``,
    each move once, for an undirected search), weighted by its cost rule with the map's
    lowest cost ``base`` (lengths without a cost map)."""
    from scipy.sparse import csr_matrix

    from igprm.planning.raster import grid_edges

    r0, r1, c0, c1 = window
    free = ~occ[r0:r1, c0:c1]
    ww = c1 - c0
    u, v, length = grid_edges(free)
    if cost_map is None:
        wt = length
    else:
        excess = cost_map[r0:r1, c0:c1].astype(np.float64).ravel() - base
        diagonal = length > 1.0
        wt = (floor + base) * length + (excess[u] + excess[v]) * np.where(
            diagonal, max(_SQRT2 / 2, DEFAULT_STEP), max(0.5, DEFAULT_STEP))
        anti = np.flatnonzero(diagonal & (v - u == ww - 1))   # down-left: the corner cell right of u
        wt[anti] += excess[u[anti] + ww] * DEFAULT_STEP
    return csr_matrix((wt, (u, v)), shape=(free.size, free.size))


#: Margins (px) around the start-goal box that :func:`window_search` tries before the whole map.
WINDOW_MARGINS = (16, 64)


def window_search(occupancy: np.ndarray | Grid, cost: np.ndarray | None, start: Any, goal: Any, *,
                  floor: float = DEFAULT_FLOOR, policy: str = "igprm",
                  margins: tuple[int, ...] = WINDOW_MARGINS) -> PlanResult:
    """A least-cost grid path under :func:`astar`'s graph and cost rule, found by scipy's
    Dijkstra (compiled) on the window of the start-goal bounding box widened by each of
    ``margins`` px in turn, and at last on the whole map: the first window in which start
    and goal connect answers. On the whole map the path is a least-cost one, as
    :func:`astar`'s (ties may pick another path of the same cost); in a window it is the
    least-cost path that stays in that window. Its cost is never more than a few
    Dijkstra passes over the window's cells, where the pure-Python :func:`astar` expands
    cell by cell (seconds on a large map when its heuristic is weak). ``PlanResult.nodes``
    counts the cells searched."""
    from scipy.sparse.csgraph import dijkstra

    t0 = time.perf_counter()
    occ, cost_map, floor, s, g, src, dst = _inputs(occupancy, cost, start, goal, floor, policy)
    h, w = occ.shape
    if src == dst:
        return _result(occ, cost_map, s, g, src, dst, [src], 1, floor, t0)
    base = float(cost_map.min()) if cost_map is not None else 0.0
    lo_r, hi_r = sorted((int(s[1]), int(g[1])))
    lo_c, hi_c = sorted((int(s[0]), int(g[0])))
    searched = 0
    for m in (*margins, max(h, w)):
        r0, r1, c0, c1 = max(0, lo_r - m), min(h, hi_r + m + 1), max(0, lo_c - m), min(w, hi_c + m + 1)
        graph = window_graph(occ, cost_map, base, floor, (r0, r1, c0, c1))
        n, ww = graph.shape[0], c1 - c0
        a = (int(s[1]) - r0) * ww + int(s[0]) - c0
        b = (int(g[1]) - r0) * ww + int(g[0]) - c0
        dist, pred = dijkstra(graph, directed=False, indices=a, return_predecessors=True)
        searched += n
        if np.isfinite(dist[b]):
            chain = [b]
            while chain[-1] != a:
                chain.append(int(pred[chain[-1]]))
            rows, cols = np.divmod(np.asarray(chain[::-1]), ww)
            return _result(occ, cost_map, s, g, src, dst, (rows + r0) * w + cols + c0, searched, floor, t0)
        if r0 == 0 and c0 == 0 and r1 == h and c1 == w:
            break
    return _result(occ, cost_map, s, g, src, dst, [], searched, floor, t0)


def _move_costs(cost: np.ndarray, floor: float, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """float64 costs of the moves between consecutive cells (rows[i], cols[i]) (module doc)."""
    c = cost.astype(np.float64)
    base = float(c.min())
    dr, dc = np.diff(rows), np.diff(cols)
    diagonal = (dr != 0) & (dc != 0)
    length = np.where(diagonal, _SQRT2, 1.0)
    half = np.maximum(length / 2, DEFAULT_STEP)
    cells = c[rows, cols] - base
    out = (floor + base) * length + (cells[:-1] + cells[1:]) * half
    anti = np.flatnonzero(dr * dc < 0)
    corner = c[rows[anti] + (dr[anti] > 0), cols[anti] + (dc[anti] > 0)] - base
    out[anti] += corner * DEFAULT_STEP
    return out


def _search(occ: np.ndarray, cost: np.ndarray | None, src: int, dst: int, floor: float
            ) -> tuple[list[int], int]:
    """A* over flat cell indices; returns (cells from src to dst or [], expanded count)."""
    h, w = occ.shape
    blocked = occ.ravel().tolist()
    if cost is not None:
        c = cost.astype(np.float64)
        base = float(c.min())
        excess = (c - base).ravel()
        # Per cell: its charge on an axis move, on a diagonal move, as a touched corner.
        axis = (excess * max(0.5, DEFAULT_STEP)).tolist()
        diag = (excess * max(_SQRT2 / 2, DEFAULT_STEP)).tolist()
        corner = (excess * DEFAULT_STEP).tolist()
        unit = floor + base
    else:
        axis = diag = corner = None
        unit = 1.0
    gr, gc = divmod(dst, w)
    best = [math.inf] * (h * w)
    parent = [-1] * (h * w)
    closed = bytearray(h * w)
    best[src] = 0.0
    heap = [(0.0, 0.0, src)]
    expanded = 0
    while heap:
        _, gu, u = heapq.heappop(heap)
        if closed[u]:
            continue
        closed[u] = 1
        expanded += 1
        if u == dst:
            break
        r, c0 = divmod(u, w)
        for dr, dc, length in _MOVES:
            rr, cc = r + dr, c0 + dc
            if rr < 0 or rr >= h or cc < 0 or cc >= w:
                continue
            v = rr * w + cc
            if blocked[v] or closed[v]:
                continue
            if dr and dc:
                if blocked[r * w + cc] or blocked[rr * w + c0]:
                    continue
                if diag is None:
                    step = length
                else:
                    step = unit * length + diag[u] + diag[v]
                    if dr != dc:  # anti-diagonal: the corner's own cell is touched too
                        step += corner[(r + (dr > 0)) * w + c0 + (dc > 0)]
            else:
                step = length if axis is None else unit + axis[u] + axis[v]
            gv = gu + step
            if gv < best[v]:
                best[v] = gv
                parent[v] = u
                dx, dy = abs(cc - gc), abs(rr - gr)
                hv = unit * (abs(dx - dy) + _SQRT2 * min(dx, dy))
                heapq.heappush(heap, (gv + hv, gv, v))
    if not closed[dst]:
        return [], expanded
    cells = [dst]
    while cells[-1] != src:
        cells.append(parent[cells[-1]])
    return cells[::-1], expanded
