"""Probabilistic roadmaps (PRM and IG-PRM): build once, query many start/goal pairs.

Build: sample ``nodes`` points (:mod:`igprm.planning.sampling`), connect each to its ``k``
nearest neighbours (optionally only those within ``radius`` px; with ``k=None`` to all
within ``radius``) by cKDTree, keep the undirected edges whose straight segment is
collision-free (:mod:`igprm.planning.collision`) and weigh them
(:mod:`igprm.planning.edgecost`); for IG-PRM both come out of one cell traversal
(:func:`free_and_weights`). IG-PRM roadmaps are then repaired (:mod:`igprm.planning.repair`:
components that share a cheap region are bridged, within the node budget). Query: start
and goal join like other nodes (same neighbour rule, plus the direct start-goal segment;
on a repaired roadmap a point that sees none of its neighbours joins along the grid), then
Dijkstra (scipy.sparse.csgraph).

Defaults (``k = 20``, ``uniform_fraction = 0.3``) were chosen by measurement; see
docs/planning.md and benchmarks/planner_defaults.py.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree

from igprm.costmap import check_cost_map
from igprm.errors import CostMapError, ParameterError
from igprm.grid import Grid
from igprm.planning.collision import (CollisionMaps, as_occupancy, box_exits, check_point, collision_maps, exact_free,
                                     middle_parts, segments_free_fast)
from igprm.planning.edgecost import DEFAULT_FLOOR, DEFAULT_STEP, EdgeCost, check_floor_step, edge_cost, pieces
from igprm.planning.policy import check_policy as check_policy  # importable from here too
from igprm.planning.policy import policy_cost_map
from igprm.planning.result import PlanResult
from igprm.planning.raster import point_cells
from igprm.planning.repair import REPAIR_LEVEL, Join, find_bridges, join_by_grid, safe_drops

#: The repair passes of an IG-PRM roadmap (cost levels; None would add a free-space pass):
#: the cheap region only, measured as good as cheap + free space (docs/planning.md).
REPAIR_LEVELS: tuple[float | None, ...] = (REPAIR_LEVEL,)
from igprm.planning.sampling import DEFAULT_EPS, bridge_nodes, sample_nodes

log = logging.getLogger(__name__)

#: Default number of nearest neighbours each node tries to connect to.
DEFAULT_K = 20
#: Default connection radius in px (None: k nearest at any distance).
DEFAULT_RADIUS: float | None = None
#: Default share of IG-PRM nodes drawn uniformly over free space.
DEFAULT_UNIFORM_FRACTION = 0.3
#: Whether IG-PRM roadmaps repair components that share a free region by default
#: (:mod:`igprm.planning.repair`; measured in docs/planning.md).
DEFAULT_REPAIR = True
#: Largest share of the node budget the repair may move into bridges.
REPAIR_SHARE = 0.2
#: Smallest weight handed to Dijkstra (zero-weight edges occur when floor = 0).
_MIN_WEIGHT = 1e-12
#: Rounds of cutting the blocked-free boxes off segment parts before their cell traversal,
#: by number of segments: none below 64 (a handful of query segments: the box tests cost
#: more than they save), a second round from 256 on.
_TRIMS_FROM: tuple[tuple[int, int], ...] = ((256, 2), (64, 1), (0, 0))
#: Most cell pieces traversed at once by free_and_weights (about 100 bytes each in flight).
_CHUNK_PIECES = 1_000_000


def prm_star_k(n: int) -> int:
    """The k-PRM* neighbour count ``ceil(e (1 + 1/d) ln n)`` for d = 2 (Karaman & Frazzoli)."""
    return int(math.ceil(math.e * 1.5 * math.log(max(n, 2))))


def prm_star_radius(n: int, free_area: float) -> float:
    """The PRM* connection radius in px for ``n`` nodes over ``free_area`` px² (d = 2).

    ``r = gamma * sqrt(ln n / n)`` with ``gamma = 2 * sqrt(1.5) * sqrt(free_area / pi)``,
    the lower bound for asymptotic optimality (Karaman & Frazzoli 2011), times 1.001.
    """
    gamma = 1.001 * 2.0 * math.sqrt(1.5) * math.sqrt(free_area / math.pi)
    return gamma * math.sqrt(math.log(max(n, 2)) / max(n, 2))


@dataclass(eq=False)
class Roadmap:
    """An undirected roadmap over a map, with what it needs to join new start/goal points.

    Attributes:
        points: float64 (N, 2) node positions (x, y) in px.
        edges: intp (E, 2) node index pairs ``(i, j)`` with ``i < j``, each once.
        weights: float64 (E,) edge costs (length in px for "prm", the IG-PRM rule for "igprm").
        occupancy: bool (H, W), True = obstacle.
        cost: float32 (H, W) cost map in [0, 1] ("igprm"; ignored by "prm", None from
            :func:`build_roadmap`).
        policy: "igprm" or "prm".
        k: neighbours per node (None: every node within ``radius``).
        radius: connection radius in px (None: unlimited).
        floor: cost per px of length at cost 0 (IG-PRM edge rule).
        step: smallest length in px charged to every cell an edge passes (IG-PRM edge rule).
        build_ms: wall-clock milliseconds the build took.
        repair: whether the roadmap was repaired (:mod:`igprm.planning.repair`); its
            queries then join a point that sees none of its neighbour nodes along the grid.
    """

    points: np.ndarray
    edges: np.ndarray
    weights: np.ndarray
    occupancy: np.ndarray
    cost: np.ndarray | None
    policy: str
    k: int | None
    radius: float | None
    floor: float = DEFAULT_FLOOR
    step: float = DEFAULT_STEP
    build_ms: float = 0.0
    repair: bool = False
    _tree: cKDTree | None = field(default=None, init=False, repr=False)
    _maps: CollisionMaps | None = field(default=None, init=False, repr=False)
    _graph: csr_matrix | None = field(default=None, init=False, repr=False)
    _coster: EdgeCost | None = field(default=None, init=False, repr=False)
    #: float64 (E,) the costliest cell each edge passes ("igprm" builds; None otherwise).
    _peaks: np.ndarray | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        self.occupancy = as_occupancy(self.occupancy)
        self.policy = check_policy(self.policy)
        self.points = np.asarray(self.points, dtype=np.float64)
        self.edges = np.asarray(self.edges, dtype=np.intp).reshape(-1, 2)
        self.weights = np.asarray(self.weights, dtype=np.float64)
        n = len(self.points)
        if self.points.ndim != 2 or self.points.shape[1] != 2 or n < 1:
            raise ParameterError(f"roadmap points must be (N, 2) with N >= 1, got shape {self.points.shape}")
        if self.weights.shape != (len(self.edges),):
            raise ParameterError(f"roadmap has {len(self.edges)} edges but {self.weights.shape} weights")
        if len(self.edges) and (self.edges.min() < 0 or self.edges.max() >= n):
            raise ParameterError(f"roadmap edges must index its {n} points")
        if self.cost is not None:
            self.cost = check_cost_map(self.cost, self.occupancy.shape)
        elif self.policy == "igprm":
            raise CostMapError("an 'igprm' roadmap needs its cost map")
        if self.k is None and self.radius is None:
            raise ParameterError("a roadmap needs k (nearest neighbours) or radius (px) to join new points")

    @property
    def n_nodes(self) -> int:
        return int(len(self.points))

    @property
    def n_edges(self) -> int:
        return int(len(self.edges))

    def _cached(self) -> tuple[cKDTree, CollisionMaps, csr_matrix]:
        if self._tree is None:
            self._tree = _tree(self.points)
        if self._maps is None:
            self._maps = collision_maps(self.occupancy)
        if self._graph is None:
            self._graph = _symmetric_graph(self.n_nodes, self.edges, self.weights)
        return self._tree, self._maps, self._graph

    def _check_and_weigh(self, p0: np.ndarray, p1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(bool (E,) collision-free, float64 (E,) weights) of the segments ``p0 -> p1``."""
        if self.policy != "igprm":  # PRM edges weigh their length
            d = p1 - p0
            return segments_free_fast(self._cached()[1], p0, p1), np.hypot(d[:, 0], d[:, 1])
        if self._coster is None:
            assert self.cost is not None
            self._coster = edge_cost(self.cost, floor=self.floor, step=self.step, occupancy=self.occupancy)
        return free_and_weights(self.occupancy, self._cached()[1], self._coster, p0, p1)

    def _grid_join(self, p: np.ndarray) -> Join | None:
        """:func:`igprm.planning.repair.join_by_grid` of a query point on this roadmap."""
        def check(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            ok, w = self._check_and_weigh(a, b)
            if self.policy == "igprm":
                return ok, w, free_and_weights(self.occupancy, self._cached()[1], self._coster, a, b, peaks=True)[2]
            return ok, w, np.zeros(len(a))

        return join_by_grid(p, self.points, self.occupancy, self.cost if self.policy == "igprm" else None, check)

    def query(self, start: Any, goal: Any) -> PlanResult:
        """Lowest-cost path from ``start`` to ``goal`` (pixel points (x, y)) on this roadmap.

        Raises :class:`igprm.PointError` for a point off the map or touching an obstacle.
        The roadmap itself is not changed, so repeated queries give identical results.
        """
        t0 = time.perf_counter()
        s = check_point(self.occupancy, start, "start")
        g = check_point(self.occupancy, goal, "goal")
        tree, _, graph = self._cached()
        n = self.n_nodes
        # Query edges: start and goal to their neighbours (same rule as the nodes), start-goal.
        ns, ng = _point_neighbours(tree, np.stack([s, g]), n, self.k, self.radius)
        pa = np.concatenate([np.repeat(s[None], len(ns), 0), np.repeat(g[None], len(ng), 0), s[None]])
        pb = np.concatenate([self.points[ns], self.points[ng], g[None]])
        ok, w = self._check_and_weigh(pa, pb)
        w[~ok] = np.inf
        ws, wg, w_direct = w[:len(ns)], w[len(ns):-1], w[-1]
        ns, ws = ns[ok[:len(ns)]], ws[ok[:len(ns)]]
        pre = post = None
        if self.repair and not np.isfinite(w_direct):  # a point that sees no node joins along the grid
            if len(ns) == 0:
                pre = self._grid_join(s)
                if pre is not None:
                    ns, ws = np.array([pre.node], dtype=np.intp), np.array([pre.weight])
            if not np.isfinite(wg).any():
                post = self._grid_join(g)
                if post is not None:
                    ng, wg = np.array([post.node], dtype=np.intp), np.array([post.weight])
        # Dijkstra from the start, appended as row n of the symmetric roadmap graph; the goal
        # is reached through the best of its neighbours (or directly from the start).
        dist, pred = _from_new_node(graph, ns, ws)
        via = dist[ng] + wg
        best = int(np.argmin(via)) if len(via) else -1
        timings = {"build_ms": self.build_ms}
        if best >= 0 and via[best] < w_direct:
            cost = float(via[best])
            order = [int(ng[best])]
            while order[-1] != n:
                order.append(int(pred[order[-1]]))
            path = np.concatenate([s[None], np.zeros((0, 2)) if pre is None else pre.inner,
                                   self.points[order[-2::-1]],
                                   np.zeros((0, 2)) if post is None else post.inner[::-1], g[None]])
        elif np.isfinite(w_direct):
            cost, path = float(w_direct), np.stack([s, g])
        else:
            timings["query_ms"] = (time.perf_counter() - t0) * 1e3
            return PlanResult.failure(
                self.policy, f"no path: start and goal are not connected in the roadmap ({n} nodes)",
                nodes=n, edges=self.n_edges, timings=timings)
        seg = np.diff(path, axis=0)
        length = float(np.hypot(seg[:, 0], seg[:, 1]).sum())
        timings["query_ms"] = (time.perf_counter() - t0) * 1e3
        return PlanResult(True, path, length, cost, self.policy, n, self.n_edges, timings,
                          f"path found through {len(path) - 2} roadmap nodes, length {length:.1f} px")


    def reach(self, point: Any) -> tuple[np.ndarray, Any]:
        """From ``point`` (a checked pixel point), joined as :meth:`query` joins a start: the
        float64 (N,) least costs to every node (inf where not reached) and ``path_to(i)``,
        the float64 (K, 2) path from ``point`` to node ``i`` (a reached one)."""
        p = check_point(self.occupancy, point, "point")
        tree, _, graph = self._cached()
        n = self.n_nodes
        ns = _point_neighbours(tree, p[None], n, self.k, self.radius)[0]
        ok, ws = self._check_and_weigh(np.repeat(p[None], len(ns), 0), self.points[ns])
        ns, ws = ns[ok], ws[ok]
        pre = None
        if self.repair and len(ns) == 0:
            pre = self._grid_join(p)
            if pre is not None:
                ns, ws = np.array([pre.node], dtype=np.intp), np.array([pre.weight])
        dist, pred = _from_new_node(graph, ns, ws)

        def path_to(i: int) -> np.ndarray:
            order = [int(i)]
            while order[-1] != n:
                order.append(int(pred[order[-1]]))
            return np.concatenate([p[None], np.zeros((0, 2)) if pre is None else pre.inner,
                                   self.points[order[-2::-1]]])

        return dist[:n], path_to


def _from_new_node(graph: csr_matrix, ns: np.ndarray, ws: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Dijkstra (dist, pred over N + 1 nodes) from a new node appended as row N of the
    symmetric roadmap graph, joined to nodes ``ns`` by weights ``ws``."""
    n = graph.shape[0]
    aug = csr_matrix((np.concatenate([graph.data, np.maximum(ws, _MIN_WEIGHT)]), np.concatenate([graph.indices, ns]),
                      np.concatenate([graph.indptr, [graph.indptr[-1] + len(ns)]])), shape=(n + 1, n + 1))
    return dijkstra(aug, directed=True, indices=n, return_predecessors=True)


def _tree(points: np.ndarray) -> cKDTree:
    """The k-d tree over roadmap nodes (leaf size 32 measured fastest for these queries)."""
    return cKDTree(points, leafsize=32)


def _point_neighbours(tree: cKDTree, pts: np.ndarray, n: int, k: int | None, radius: float | None
                      ) -> list[np.ndarray]:
    """For each new point of ``pts`` (M, 2), the indices of the roadmap nodes it tries to join."""
    if k is None:
        return [np.asarray(i, dtype=np.intp) for i in tree.query_ball_point(pts, radius)]
    kk = min(k, n)
    _, idx = tree.query(pts, k=kk, distance_upper_bound=np.inf if radius is None else radius)
    idx = np.asarray(idx).reshape(len(pts), kk)
    return [row[row < n].astype(np.intp) for row in idx]


def _symmetric_graph(n: int, edges: np.ndarray, weights: np.ndarray) -> csr_matrix:
    """The (n, n) CSR adjacency of the undirected weighted edges (both directions)."""
    rows = np.concatenate([edges[:, 0], edges[:, 1]])
    # A stable sort of small integers is a radix sort in numpy.
    order = np.argsort(rows.astype(np.int16) if n <= np.iinfo(np.int16).max else rows, kind="stable")
    cols = np.concatenate([edges[:, 1], edges[:, 0]])[order]
    data = np.maximum(np.concatenate([weights, weights]), _MIN_WEIGHT)[order]
    indptr = np.zeros(n + 1, dtype=np.intp)
    np.cumsum(np.bincount(rows, minlength=n), out=indptr[1:])
    return csr_matrix((data, cols, indptr), shape=(n, n))


def free_and_weights(occupancy: np.ndarray, maps: CollisionMaps, coster: EdgeCost, p0: np.ndarray,
                     p1: np.ndarray, *, peaks: bool = False) -> Any:
    """Collision test and IG-PRM weights of segments ``p0[i] -> p1[i]`` in one cell traversal.

    ``coster`` must be prepared with ``occupancy`` (``edge_cost(..., occupancy=occupancy)``):
    its boxes (:func:`~igprm.planning.collision.box_exits`) hold only free cells at the
    lowest cost, so a segment inside the boxes around its end cells is free and weighs
    ``(floor + base) * L``. Every other segment is split into its cells once
    (:func:`~igprm.planning.edgecost.pieces`), on its part outside those boxes
    (:func:`~igprm.planning.collision.middle_parts`; the rest meets nothing, and the boxes
    around the ends of that part are cut off once more): it is blocked
    when one of those cells is an obstacle and is charged their costs. Where an end point or
    crossing of that part lies within ``GRID_EPS`` of a grid line or corner (a contact the
    cells can miss), the exact break-point test decides, so the result equals
    :func:`~igprm.planning.collision.segments_free_fast`. ``maps``: the occupancy's tables
    (their clearance is not used). Returns (bool (E,), float64 (E,)); with ``peaks`` also
    float64 (E,), the highest cost of a cell each segment passes (the cells the edge rule
    charges; ``base`` for segments inside the boxes).
    """
    if not coster.with_obstacles or coster.clearance is None:
        raise ParameterError("free_and_weights needs an EdgeCost prepared with the occupancy "
                             "(edge_cost(cost, occupancy=occupancy))")
    d = p1 - p0
    weights = (coster.floor + coster.base) * np.hypot(d[:, 0], d[:, 1])
    ok = np.ones(len(p0), dtype=bool)
    peak = np.full(len(p0), coster.base) if peaks else None
    idx = np.arange(len(p0))
    q0, q1 = p0, p1
    # No cell with a box (a soft cost map): the trims would leave every segment whole.
    trims = next(rounds for size, rounds in _TRIMS_FROM if len(p0) >= size) if coster.has_boxes else 0
    for _ in range(trims):  # cut the boxes off both ends, then off what is left
        t_leave, t_back = box_exits(coster.clearance, q0, q1)
        left = np.flatnonzero(t_leave + t_back <= 1.0)
        idx = idx[left]
        if len(idx) == 0:
            return (ok, weights, peak) if peaks else (ok, weights)
        q0, q1 = middle_parts(q0[left], q1[left], t_leave[left], t_back[left])
    # Cells per segment, to cut the traversal into chunks of at most _CHUNK_PIECES pieces
    # (each segment is split on its own, so chunks change no result, only the memory).
    spans = (np.abs(np.floor(q1) - np.floor(q0)).sum(axis=1) + 1).cumsum()
    cuts = np.searchsorted(spans, np.arange(_CHUNK_PIECES, spans[-1], _CHUNK_PIECES), side="right")
    for a, b in zip(np.concatenate([[0], cuts]), np.concatenate([cuts, [len(idx)]])):
        if a == b:
            continue
        c0, c1, at = q0[a:b], q1[a:b], idx[a:b]
        parts = pieces(c0, c1, maps.shape, near_grid=True)
        free = np.bincount(parts.seg, weights=occupancy.ravel()[parts.cells], minlength=len(at)) == 0
        exact = np.flatnonzero(parts.near_grid)
        if len(exact):
            free[exact] = exact_free(maps, c0[exact], c1[exact])
        ok[at] = free
        weights[at] += coster.extra(parts)
        if peaks:
            vals = coster.flat.take(parts.cells)
            if parts.keep is not None:
                vals[parts.keep == 0] = -np.inf
            starts = np.searchsorted(parts.seg, np.arange(len(at)))
            peak[at] = np.maximum(np.maximum.reduceat(vals, starts), coster.base)
    return (ok, weights, peak) if peaks else (ok, weights)


def neighbour_pairs(points: np.ndarray, k: int | None, radius: float | None,
                    tree: cKDTree | None = None) -> np.ndarray:
    """intp (P, 2) unique pairs ``i < j``: j among the k nearest of i (or i of j), within radius."""
    n = len(points)
    tree = _tree(points) if tree is None else tree
    if k is None:
        return tree.query_pairs(radius, output_type="ndarray").astype(np.intp).reshape(-1, 2)
    kk = min(k + 1, n)
    _, idx = tree.query(points, k=kk, distance_upper_bound=np.inf if radius is None else radius)
    idx = idx.reshape(n, kk)
    i = np.repeat(np.arange(n), kk)
    j = idx.ravel()
    keep = (j < n) & (j != i)
    i, j = i[keep], j[keep]
    key = np.sort(np.minimum(i, j) * n + np.maximum(i, j))
    key = key[np.concatenate([[True], key[1:] != key[:-1]])]
    return np.stack(np.divmod(key, n), axis=1).astype(np.intp)


def _repair(occ: np.ndarray, cost: np.ndarray | None, maps: CollisionMaps, coster: EdgeCost, points: np.ndarray,
            edges: np.ndarray, weights: np.ndarray, peaks: np.ndarray, k: int | None, radius: float | None,
            nodes: int, tree: cKDTree) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, cKDTree]:
    """The roadmap after :mod:`igprm.planning.repair` (the levels of :data:`REPAIR_LEVELS`;
    PRM: free space), with as many original nodes dropped as bridge nodes were added
    (:func:`~igprm.planning.repair.safe_drops`; same node count).
    ``cost`` None: a PRM roadmap (``coster`` prepared on a zero cost, weights are lengths).
    Returns (points, edges, weights, peaks, k-d tree)."""
    n = len(points)
    budget = int(REPAIR_SHARE * nodes)

    def check(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        ok, w, pk = free_and_weights(occ, maps, coster, a, b, peaks=True)
        if cost is None:
            d = b - a
            w = np.hypot(d[:, 0], d[:, 1])
        return ok, w, pk

    added = 0
    protected: list[np.ndarray] = []
    for level in (REPAIR_LEVELS if cost is not None else (None,)):
        if added >= budget:
            break
        bridges = find_bridges(points, edges, peaks, occ, cost, level, budget - added, check)
        if not bridges.joined:
            continue
        points = np.concatenate([points, bridges.points])
        edges = np.concatenate([edges, bridges.edges])
        weights = np.concatenate([weights, bridges.weights])
        peaks = np.concatenate([peaks, bridges.peaks])
        protected.append(bridges.edges.ravel())
        added += len(bridges.points)
    if not protected:
        return points, edges, weights, peaks, tree
    tree = _tree(points)
    if added:  # the new nodes join their neighbours like any node
        new = np.arange(n, len(points))
        near = _point_neighbours(tree, points[new], len(points), None if k is None else k + 1, radius)
        a = np.concatenate([np.full(len(row), i) for i, row in zip(new, near)])
        b = np.concatenate(near)
        key = np.unique(np.minimum(a, b) * len(points) + np.maximum(a, b))
        key = key[(key // len(points)) != (key % len(points))]
        have = np.sort(edges[:, 0] * len(points) + edges[:, 1])
        at = np.minimum(np.searchsorted(have, key), len(have) - 1)
        key = key[have[at] != key] if len(have) else key
        if len(key):
            cand = np.stack(np.divmod(key, len(points)), axis=1).astype(np.intp)
            ok, w, pk = check(points[cand[:, 0]], points[cand[:, 1]])
            edges = np.concatenate([edges, cand[ok]])
            weights = np.concatenate([weights, w[ok]])
            peaks = np.concatenate([peaks, pk[ok]])
        # Drop as many original nodes (not on a bridge) as were added: those deepest in open,
        # flat space (largest clearance to obstacles and costlier cells), then busiest, and
        # only where that splits no component (safe_drops).
        deg = np.bincount(edges.ravel(), minlength=len(points)).astype(np.float64)
        cells = point_cells(points[:n], occ.shape[1])
        depth = np.minimum(np.asarray(coster.clearance, dtype=np.float64).ravel()[cells], 1e6)
        bridged = np.concatenate(protected)
        depth[bridged[bridged < n]] = -1.0
        order = np.lexsort((-deg[:n], -depth))
        order = order[depth[order] >= 0]
        cheap = None
        if cost is not None:
            inside = (cost.ravel() < REPAIR_LEVEL)[point_cells(points, occ.shape[1])]
            cheap = (peaks < REPAIR_LEVEL) & inside[edges[:, 0]] & inside[edges[:, 1]]
        drop = safe_drops(len(points), edges, cheap, order, added)
        keep = np.ones(len(points), dtype=bool)
        keep[drop] = False
        remap = np.cumsum(keep) - 1
        good = keep[edges[:, 0]] & keep[edges[:, 1]]
        edges = remap[edges[good]]
        weights = weights[good]
        peaks = peaks[good]
        points = points[keep]
        edges = np.sort(edges, axis=1)
        tree = _tree(points)
    log.info("repair: %d bridge node(s) added in place of as many open-space nodes", added)
    return points, edges, weights, peaks, tree


def _check_int(name: str, value: Any, minimum: int) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ParameterError(f"{name} must be an integer >= {minimum}, got {value!r}")
    if value < minimum:
        raise ParameterError(f"{name} must be an integer >= {minimum}, got {value}")
    return int(value)


def make_rng(seed: Any) -> np.random.Generator:
    """A Generator from an int seed >= 0 or a Generator (returned as is)."""
    if isinstance(seed, np.random.Generator):
        return seed
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError(f"seed must be an integer >= 0 or a numpy Generator, got {seed!r}")
    return np.random.default_rng(int(seed))


def build_roadmap(occupancy: np.ndarray | Grid, cost: np.ndarray | None = None, *, nodes: int = 300,
                  policy: str = "igprm", seed: int | np.random.Generator = 0, k: int | None = DEFAULT_K,
                  radius: float | None = DEFAULT_RADIUS, uniform_fraction: float = DEFAULT_UNIFORM_FRACTION,
                  floor: float = DEFAULT_FLOOR, step: float = DEFAULT_STEP, eps: float = DEFAULT_EPS,
                  repair: bool | None = None, bridge_fraction: float = 0.0) -> Roadmap:
    """Build a PRM ("prm": uniform nodes, length weights; ``cost`` ignored) or an IG-PRM
    ("igprm": cost-biased nodes, cost edge weights; ``cost`` required) roadmap.

    ``occupancy``: bool (H, W) or :class:`Grid`; ``cost``: float (H, W) in [0, 1], 1 = avoid;
    ``nodes``: number of sampled nodes (>= 2); ``k``/``radius``: neighbour rule (see module
    doc; at least one must be set); ``uniform_fraction``: weight of the uniform density in
    the IG-PRM sampling mixture; ``floor``, ``step``: edge-cost rule
    (:mod:`igprm.planning.edgecost`); ``eps``: sampling weight 1 / (cost + eps);
    ``repair``: bridge roadmap components that share a free region
    (:mod:`igprm.planning.repair`, within the node budget); None: on for "igprm", off for
    "prm" (the paper's uniform baseline); ``bridge_fraction``: share of the nodes placed by
    the bridge test (:func:`igprm.planning.sampling.bridge_nodes`, narrow passages; the
    rest, and any the test does not find, by the policy's sampling).
    """
    t0 = time.perf_counter()
    occ = as_occupancy(occupancy)
    policy = check_policy(policy)
    nodes = _check_int("nodes", nodes, 2)
    if k is not None:
        k = _check_int("k", k, 1)
    if radius is not None:
        try:
            radius = float(radius)
        except (TypeError, ValueError):
            raise ParameterError(f"radius must be a positive number of px or None, got {radius!r}") from None
        if not (np.isfinite(radius) and radius > 0):
            raise ParameterError(f"radius must be a positive number of px or None, got {radius!r}")
    if k is None and radius is None:
        raise ParameterError("set k (nearest neighbours) or radius (px), or both; both are None")
    floor, step = check_floor_step(floor, step)
    if not isinstance(uniform_fraction, (int, float, np.number)) or not 0 <= uniform_fraction <= 1:
        raise ParameterError(f"uniform_fraction must lie in [0, 1], got {uniform_fraction!r}")
    cost_map = policy_cost_map(policy, cost, occ.shape)
    if repair is None:
        repair = policy == "igprm" and DEFAULT_REPAIR
    elif not isinstance(repair, (bool, np.bool_)):
        raise ParameterError(f"repair must be True, False or None, got {repair!r}")
    rng = make_rng(seed)

    if not isinstance(bridge_fraction, (int, float, np.number)) or not 0 <= bridge_fraction <= 1:
        raise ParameterError(f"bridge_fraction must lie in [0, 1], got {bridge_fraction!r}")
    n_bridge = int(round(float(bridge_fraction) * nodes))
    bridges = bridge_nodes(occ, n_bridge, rng) if n_bridge else np.zeros((0, 2))
    points = sample_nodes(occ, nodes - len(bridges), rng, cost_map, uniform_fraction=float(uniform_fraction),
                          eps=eps)
    if len(bridges):
        points = np.concatenate([points, bridges])
    tree = _tree(points)
    pairs = neighbour_pairs(points, k, radius, tree)
    p0, p1 = points[pairs[:, 0]], points[pairs[:, 1]]
    coster = None
    if cost_map is None:
        maps = collision_maps(occ)
        ok = segments_free_fast(maps, p0, p1)
        d = p1[ok] - p0[ok]
        weights = np.hypot(d[:, 0], d[:, 1])
    else:  # one table accepts segments as free and flat: no obstacle clearance needed
        maps = collision_maps(occ, quick=False)
        coster = edge_cost(cost_map, floor=floor, step=step, occupancy=occ)
        ok, weights, peaks = free_and_weights(occ, maps, coster, p0, p1, peaks=True)
        weights, peaks = weights[ok], peaks[ok]
    edges = pairs[ok]
    if repair:
        if cost_map is None:
            coster = edge_cost(np.zeros(occ.shape, dtype=np.float32), floor=floor, step=step, occupancy=occ)
            peaks = np.zeros(len(edges))
        points, edges, weights, peaks, tree = _repair(occ, cost_map, maps, coster, points, edges, weights, peaks,
                                                      k, radius, nodes, tree)
        if cost_map is None:
            coster = None
    build_ms = (time.perf_counter() - t0) * 1e3
    log.info("%s roadmap: %d nodes, %d of %d candidate edges free, %.2f ms",
             policy, nodes, len(edges), len(pairs), build_ms)
    roadmap = Roadmap(points, edges, weights, occ, cost_map, policy, k, radius, floor, step, build_ms, bool(repair))
    roadmap._tree, roadmap._maps, roadmap._coster = tree, maps, coster
    if cost_map is not None:
        roadmap._peaks = peaks
    return roadmap


def derive_roadmap(base: Roadmap, occupancy: np.ndarray, cost: np.ndarray) -> Roadmap:
    """The IG-PRM roadmap ``base`` carried over to a map with more obstacles and another cost
    (places blocked, careful zones costlier): its nodes in cells still free, its edges
    unchanged where they pass no changed cell, every other edge checked and weighed again
    under the new map (:func:`free_and_weights`), then repaired as a build repairs
    (:mod:`igprm.planning.repair`, same node budget). Much cheaper than a new build when the
    change is local: only the edges near it are traversed again.

    ``occupancy``: bool (H, W), ``base.occupancy`` plus new obstacles; ``cost``: float (H, W)
    in [0, 1]. The result depends only on ``base`` and the new map (deterministic).

    Raises:
        ParameterError: ``base`` is not an IG-PRM roadmap, or the new map removes obstacles
            or has another shape.
    """
    t0 = time.perf_counter()
    if base.policy != "igprm" or base.cost is None:
        raise ParameterError("derive_roadmap needs an 'igprm' roadmap")
    occ = as_occupancy(occupancy)
    if occ.shape != base.occupancy.shape:
        raise ParameterError(f"derive_roadmap: map shape {occ.shape} differs from the roadmap's "
                             f"{base.occupancy.shape}")
    if np.any(base.occupancy & ~occ):
        raise ParameterError("derive_roadmap: the new map frees obstacle cells of the roadmap's map")
    cost_map = check_cost_map(cost, occ.shape)
    changed = (occ != base.occupancy) | (cost_map != base.cost)
    if not changed.any():
        return base
    maps = collision_maps(occ, quick=False)
    coster = edge_cost(cost_map, floor=base.floor, step=base.step, occupancy=occ)
    points, edges = base.points, base.edges
    peaks = base._peaks
    if peaks is None or coster.base != float(base.cost.min()):   # every weight changes with the base
        again = np.ones(len(edges), dtype=bool)
        peaks = np.zeros(len(edges)) if peaks is None else peaks
    else:
        again = _passes_any(changed, points[edges[:, 0]], points[edges[:, 1]])
    weights, peaks = base.weights.copy(), peaks.copy()
    ok = np.ones(len(edges), dtype=bool)
    if again.any():
        a = np.flatnonzero(again)
        ok[a], weights[a], peaks[a] = free_and_weights(occ, maps, coster, points[edges[a, 0]], points[edges[a, 1]],
                                                       peaks=True)
    alive = ~occ.ravel()[point_cells(points, occ.shape[1])]
    ok &= alive[edges[:, 0]] & alive[edges[:, 1]]
    remap = np.cumsum(alive) - 1
    points, edges, weights, peaks = points[alive], remap[edges[ok]], weights[ok], peaks[ok]
    tree = _tree(points)
    if base.repair:
        points, edges, weights, peaks, tree = _repair(occ, cost_map, maps, coster, points, edges, weights, peaks,
                                                      base.k, base.radius, len(points), tree)
    build_ms = (time.perf_counter() - t0) * 1e3
    log.info("igprm roadmap carried over: %d of %d nodes kept, %d edges checked again, %.2f ms",
             int(alive.sum()), base.n_nodes, int(again.sum()), build_ms)
    roadmap = Roadmap(points, edges, weights, occ, cost_map, "igprm", base.k, base.radius, base.floor, base.step,
                      build_ms, base.repair)
    roadmap._tree, roadmap._maps, roadmap._coster, roadmap._peaks = tree, maps, coster, peaks
    return roadmap


def _passes_any(mask: np.ndarray, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """bool (E,): a superset of the segments ``p0[i] -> p1[i]`` that pass or touch a True
    cell of ``mask`` (bool (H, W)): those whose bounding box, grown by one cell, holds one
    (from a summed-area table)."""
    h, w = mask.shape
    table = np.zeros((h + 1, w + 1), dtype=np.int32)
    np.cumsum(np.cumsum(mask, axis=0, dtype=np.int32), axis=1, out=table[1:, 1:])
    lo = np.floor(np.minimum(p0, p1)).astype(np.intp) - 1
    hi = np.floor(np.maximum(p0, p1)).astype(np.intp) + 2
    c0, c1 = np.clip(lo[:, 0], 0, w), np.clip(hi[:, 0], 0, w)
    r0, r1 = np.clip(lo[:, 1], 0, h), np.clip(hi[:, 1], 0, h)
    return (table[r1, c1] - table[r0, c1] - table[r1, c0] + table[r0, c0]) > 0
