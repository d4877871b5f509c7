"""Roadmap repair: bridge roadmap components that lie in one free region of the map.

A sampled roadmap can leave two parts of one free region unconnected, most often across a
one- or two-pixel door or corridor that holds no chain of mutually visible nodes. The
repair finds such parts and joins them along the shortest grid path between them, inside
the node budget: the roadmap (:func:`igprm.planning.roadmap.build_roadmap`) drops as many
nodes as the bridges add, nodes deep in open space whose removal splits no component
(:func:`safe_drops`).

A *level* says what counts as connected:

* ``level = REPAIR_LEVEL`` (0.5): the region is the free cells of cost ``< 0.5`` (4-connected,
  which is 8-connected without corner cutting) and the roadmap is restricted to its nodes
  in those cells and the edges whose costliest cell is below 0.5 (the edge's *peak*). A
  query whose start and goal lie in one such region then has a roadmap path that avoids
  every cell of cost >= 0.5, the evaluation's success test. IG-PRM roadmaps repair at
  this level.
* ``level = None``: the region is the free space and the roadmap is all of it (plain
  connectivity; PRM roadmaps built with ``repair=True``).

Per level: label the regions; find the regions holding nodes of two or more roadmap
components; run a multi-source Dijkstra on the 8-connected grid of those regions (no
corner cutting, moves of 1 and sqrt(2) px) from the cells of their nodes; every grid edge
whose two cells were reached from different components is a candidate bridge of length
``dist(u) + |uv| + dist(v)``; the shortest bridges that join components (Kruskal) are
traced back to their two nodes. The search runs in rounds of growing reach R (3 node
spacings, then doubled): a round searches only the cells within 2R of the components not
yet joined to their region's main component (the one with most nodes) and takes the
bridges of length up to R, which are exactly those of one search over whole regions
(tested); on a 16x-area building the first round covers 7 % of the map (1.4 s -> 0.4 s).
The traced chain (node, cell centres, node) is valid by
construction (every move stays inside free cells of the region); it is shortened greedily to
the farthest chain point each waypoint sees (exact checks of
:func:`igprm.planning.roadmap.free_and_weights`, peak below the level) and its inner
waypoints become nodes. New nodes also join their ``k`` nearest nodes like any node.

Deterministic: no random numbers are drawn.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components, dijkstra

from igprm.planning.gridgraph import grid_edges
from igprm.planning.raster import dilate3, label4, point_cells

log = logging.getLogger(__name__)

#: Name of the repair scheme, for fingerprints of cached results that depend on it.
REPAIR_RULE = "cheap-region-bridges-safe-drops-grid-join"
#: Cost level of the first repair pass (the evaluation's success threshold).
REPAIR_LEVEL = 0.5
#: The most chain points one waypoint looks ahead when shortening a bridge.
_LOOKAHEAD = 96
#: First half-width (px) of the window in which a query point joins along the grid (doubled).
_JOIN_RADIUS = 16
#: The chain offsets a waypoint tries (a geometric ladder up to the look-ahead, and the end).
_AHEAD = np.array([1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64, 96])

#: First reach of the bridge search (in node spacings, sqrt(free px / nodes)), its growth per
#: round, and the reach (in map sides, H + W) beyond which a round searches whole regions.
_REACH_SPACINGS, _REACH_GROWTH, _REACH_LIMIT = 3.0, 2.0, 0.5

#: (p0, p1) -> (free, weight, peak cost) of segments; see roadmap.free_and_weights.
Checker = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


@dataclass
class Bridges:
    """What a repair adds: ``points`` float64 (M, 2) new nodes (indices N.. N+M-1 after the
    existing N), ``edges`` intp (B, 2) chain edges over old and new indices with
    ``weights`` (B,) and ``peaks`` (B,), and the number of component pairs joined."""

    points: np.ndarray
    edges: np.ndarray
    weights: np.ndarray
    peaks: np.ndarray
    joined: int


def _node_graph(n: int, edges: np.ndarray) -> csr_matrix:
    """(n, n) CSR matrix with one entry per edge ``(i, j)`` (built directly: faster than
    scipy's COO route for a few thousand edges)."""
    a = edges[:, 0].astype(np.int32)
    order = np.argsort(a, kind="stable")
    indptr = np.zeros(n + 1, dtype=np.int32)
    np.cumsum(np.bincount(a, minlength=n), out=indptr[1:])
    return csr_matrix((np.ones(len(a)), edges[order, 1].astype(np.int32), indptr), shape=(n, n))


def _find(parent: list[int], a: int) -> int:
    while parent[a] != a:
        parent[a] = parent[parent[a]]
        a = parent[a]
    return a


def _chain(pred: np.ndarray, cell: int) -> list[int]:
    """Cells from ``cell`` back to its Dijkstra source (inclusive), source last."""
    out = [cell]
    while pred[out[-1]] >= 0:
        out.append(int(pred[out[-1]]))
    return out


def _shorten(chains: list[np.ndarray], check: Checker, level: float | None
             ) -> list[tuple[list[int], np.ndarray, np.ndarray] | None]:
    """Per chain (K, 2), the indices of the waypoints kept and the weights and peaks of the
    segments between them, or None where a chain cannot be followed: from each waypoint the
    farthest of the chain points it tries (offsets :data:`_AHEAD`, and the chain's end when
    within the look-ahead) whose segment is free and below ``level``. All candidate
    segments of all chains are checked in one call."""
    starts, ends, owner = [], [], []
    for c, chain in enumerate(chains):
        last = len(chain) - 1
        i = np.repeat(np.arange(last), len(_AHEAD))
        j = i + np.tile(_AHEAD, last)
        near_end = np.flatnonzero(last - np.arange(last) <= _LOOKAHEAD)
        i, j = np.concatenate([i[j <= last], near_end]), np.concatenate([j[j <= last], np.full(len(near_end), last)])
        starts.append(i)
        ends.append(j)
        owner.append(np.full(len(i), c))
    si, sj, so = np.concatenate(starts), np.concatenate(ends), np.concatenate(owner)
    offset = np.cumsum([0] + [len(ch) for ch in chains])
    pts = np.concatenate(chains)
    ok, wts, peak = check(pts[offset[so] + si], pts[offset[so] + sj])
    if level is not None:
        ok &= peak < level
    out: list[tuple[list[int], np.ndarray, np.ndarray] | None] = []
    for c, chain in enumerate(chains):
        sel = np.flatnonzero((so == c) & ok)
        best: dict[int, int] = {}
        for t in sel:                       # the farthest good segment from each start
            a = int(si[t])
            if a not in best or sj[best[a]] < sj[t]:
                best[a] = int(t)
        keep, seg = [0], []
        while keep[-1] < len(chain) - 1 and keep[-1] in best:
            t = best[keep[-1]]
            seg.append(t)
            keep.append(int(sj[t]))
        out.append((keep, wts[seg], peak[seg]) if keep[-1] == len(chain) - 1 else None)
    return out


def _main_keys(keys: np.ndarray, counts: np.ndarray, ncomp: int) -> np.ndarray:
    """The key (``region * ncomp + component``, sorted ``keys`` with node ``counts``) of each
    region's main component: the one with the most nodes there (ties: the lowest)."""
    regions = keys // ncomp
    order = np.lexsort((keys, -counts, regions))       # per region: most nodes first
    lead = np.concatenate([[True], regions[order][1:] != regions[order][:-1]])
    return keys[order][lead]


def _near_cells(cells: np.ndarray, reach: float, shape: tuple[int, int]) -> np.ndarray:
    """bool (H, W): a superset of the cells within ``2 * reach`` px (chessboard, so also
    along any path) of the flat ``cells``: the blocks of ``ceil(reach)`` px holding one, and
    the two rings of blocks around them."""
    h, w = shape
    size = max(int(np.ceil(reach)), 1)
    marked = np.zeros((-(-h // size), -(-w // size)), dtype=bool)
    rows, cols = np.divmod(cells, w)
    marked[rows // size, cols // size] = True
    blocks = dilate3(dilate3(marked))                  # two blocks each way: >= 2 * reach px
    return np.repeat(np.repeat(blocks, size, axis=0), size, axis=1)[:h, :w]


def _unjoined(keys: np.ndarray, main: np.ndarray, ncomp: int, parent: list[int]) -> np.ndarray:
    """The components (of the ``region * ncomp + component`` ``keys``) not yet in one set of
    the union-find ``parent`` with their region's ``main`` key's component."""
    root_of_main = {int(k) // ncomp: _find(parent, int(k) % ncomp) for k in main.tolist()}
    return np.array([c for r, c in (divmod(int(k), ncomp) for k in keys.tolist())
                     if _find(parent, c) != root_of_main[r]], dtype=np.int64)


def _bridge_round(zone: np.ndarray, src_cells: np.ndarray, src_nodes: np.ndarray, comp: np.ndarray,
                  points: np.ndarray, above: float, reach: float | None, parent: list[int],
                  chains: list[np.ndarray], ends: list[tuple[int, int]]) -> None:
    """One round of the Kruskal bridges (module doc): over the cells of ``zone`` (bool
    (H, W)), from the sorted flat ``src_cells`` of the nodes ``src_nodes`` (components
    ``comp``), the bridges of total length in (``above``, ``reach``] px (``reach`` None:
    no bound) that join two sets of the union-find ``parent`` (updated), shortest first;
    their chains (K, 2) from node to node and end nodes are appended to ``chains``, ``ends``.

    A bridge of total length T has every cell within T of its components' sources, and
    each cell's nearest source within 2T; so where ``zone`` holds every cell within
    ``2 * reach`` px of the sources of each component not yet joined to its region's main
    one, the round finds exactly the bridges a search over whole regions would (ties
    between equally near sources may be broken otherwise)."""
    h, w = zone.shape
    ids = np.flatnonzero(zone)                         # compact numbering of the zone's cells
    lut = np.full(h * w, -1, dtype=np.int32)
    lut[ids] = np.arange(len(ids), dtype=np.int32)
    gu, gv, gw = grid_edges(zone)
    u_all, v_all = lut[gu], lut[gv]
    graph = csr_matrix((gw, (u_all, v_all)), shape=(len(ids), len(ids)))
    inside = zone.ravel()[src_cells]
    starts = lut[src_cells[inside]]                    # sorted, as src_cells
    node_at = src_nodes[inside]
    dist, pred, sources = dijkstra(graph, directed=False, indices=starts, min_only=True, return_predecessors=True)
    which = np.minimum(np.searchsorted(starts, np.maximum(sources, 0)), len(starts) - 1)
    cell_comp = np.where(sources >= 0, comp[node_at[which]], -1)
    cu, cv = cell_comp[u_all], cell_comp[v_all]
    cross = (cu != cv) & (cu >= 0) & (cv >= 0)
    u, v, cu, cv = u_all[cross], v_all[cross], cu[cross], cv[cross]
    total = dist[u] + gw[cross] + dist[v]
    sel = total > above
    if reach is not None:
        sel &= total <= reach
    u, v, cu, cv, total = u[sel], v[sel], cu[sel], cv[sel], total[sel]
    if len(u) == 0:
        return
    # The shortest bridge of each component pair, shortest first (ties: by map cell).
    pair = np.minimum(cu, cv).astype(np.int64) * len(parent) + np.maximum(cu, cv)
    by_total = np.lexsort((ids[v], ids[u], total))
    _, first = np.unique(pair[by_total], return_index=True)
    for t in by_total[np.sort(first)]:                 # Kruskal: the bridges that join sets
        a, b = _find(parent, int(cu[t])), _find(parent, int(cv[t]))
        if a == b:
            continue
        parent[a] = b
        chain_ids = np.asarray(_chain(pred, int(u[t]))[::-1] + _chain(pred, int(v[t])))
        rows, cols = np.divmod(ids[chain_ids], w)
        chain = np.stack([cols + 0.5, rows + 0.5], axis=1)
        na = int(node_at[np.searchsorted(starts, chain_ids[0])])
        nb = int(node_at[np.searchsorted(starts, chain_ids[-1])])
        chain[0], chain[-1] = points[na], points[nb]
        chains.append(chain)
        ends.append((na, nb))


def find_bridges(points: np.ndarray, edges: np.ndarray, peaks: np.ndarray, occupancy: np.ndarray,
                 cost: np.ndarray | None, level: float | None, budget: int, check: Checker) -> Bridges:
    """Bridges over one level (module doc) using at most ``budget`` new nodes.

    ``points`` (N, 2) nodes, ``edges`` (E, 2) with ``peaks`` (E,) (highest cell cost along
    each edge); ``cost`` (H, W) or None (then only ``level=None`` makes sense); ``check``
    weighs candidate segments.
    """
    h, w = occupancy.shape
    empty = Bridges(np.zeros((0, 2)), np.zeros((0, 2), dtype=np.intp), np.zeros(0), np.zeros(0), 0)
    n = len(points)
    mask = ~occupancy if (level is None or cost is None) else (~occupancy & (cost < level))
    cells = point_cells(points, w)
    inside = mask.ravel()[cells]
    if inside.sum() < 2:
        return empty
    keep_e = inside[edges[:, 0]] & inside[edges[:, 1]] if len(edges) else np.zeros(0, dtype=bool)
    if level is not None and cost is not None:
        keep_e &= peaks < level
    e = edges[keep_e]
    ncomp, comp = connected_components(_node_graph(n, e), directed=False)
    nodes = np.flatnonzero(inside)
    if comp[nodes].min() == comp[nodes].max():          # one component: nothing to join
        return empty
    labels, nlab = label4(mask)
    region = labels.ravel()[cells]
    # Regions with nodes of two or more components (most roadmaps have none: stop early).
    key, per_key = np.unique(region[nodes].astype(np.int64) * ncomp + comp[nodes], return_counts=True)
    reg_of_key = key // ncomp
    if len(key) == len(np.unique(reg_of_key)):
        return empty
    counts = np.bincount(reg_of_key, minlength=nlab + 1)
    is_broken = counts > 1
    work = is_broken[labels]
    src_nodes = nodes[is_broken[region[nodes]]]
    src_cells, first = np.unique(cells[src_nodes], return_index=True)
    src_nodes = src_nodes[first]                       # one node per source cell
    broken = is_broken[reg_of_key]
    broken_keys = key[broken]
    main = _main_keys(broken_keys, per_key[broken], ncomp)
    src_comp = comp[src_nodes]
    # Rounds of growing reach: each searches only around the components not yet joined to
    # their region's main one, for the bridges longer than the last round's reach.
    parent = list(range(ncomp))
    chains: list[np.ndarray] = []
    ends: list[tuple[int, int]] = []
    above, reach = 0.0, _REACH_SPACINGS * float(np.sqrt(mask.sum() / max(len(nodes), 1)))
    while True:
        unjoined = _unjoined(broken_keys, main, ncomp, parent)
        if len(unjoined) == 0:
            break
        if reach is not None and reach > _REACH_LIMIT * (h + w):
            reach = None                               # the rest: whole regions
        zone = work if reach is None else work & _near_cells(src_cells[np.isin(src_comp, unjoined)], reach, (h, w))
        _bridge_round(zone, src_cells, src_nodes, comp, points, above, reach, parent, chains, ends)
        if reach is None:
            break
        above, reach = reach, reach * _REACH_GROWTH
    if not chains:
        return empty
    new_pts: list[np.ndarray] = []
    new_edges: list[tuple[int, int]] = []
    new_w: list[np.ndarray] = []
    new_p: list[np.ndarray] = []
    joined = 0
    for chain, (na, nb), found in zip(chains, ends, _shorten(chains, check, level)):
        if found is None:
            continue
        keep, wts, pk = found
        inner = keep[1:-1]
        if len(new_pts) + len(inner) > budget:
            break
        ids = [na] + [n + len(new_pts) + i for i in range(len(inner))] + [nb]
        new_pts.extend(chain[inner])
        new_edges.extend((min(ids[i], ids[i + 1]), max(ids[i], ids[i + 1])) for i in range(len(ids) - 1))
        new_w.append(wts)
        new_p.append(pk)
        joined += 1
    if not joined:
        return empty
    log.debug("repair at level %s: %d bridges, %d new nodes", level, joined, len(new_pts))
    return Bridges(np.asarray(new_pts, dtype=np.float64).reshape(-1, 2), np.asarray(new_edges, dtype=np.intp),
                   np.concatenate(new_w), np.concatenate(new_p), joined)


@dataclass
class Join:
    """A grid join of a query point: ``node`` the roadmap node reached, ``inner`` float64
    (K, 2) the waypoints strictly between the point and the node, ``weight`` the summed
    edge weights point -> waypoints -> node."""

    node: int
    inner: np.ndarray
    weight: float


def join_by_grid(point: np.ndarray, points: np.ndarray, occupancy: np.ndarray, cost: np.ndarray | None,
                 check: Checker) -> Join | None:
    """Join ``point`` (x, y) to the roadmap node nearest along the grid, for a query point
    that sees none of its neighbour nodes: the shortest 8-connected path (no corner
    cutting) through the cells of ``point``'s region (its cheap region, cost <
    :data:`REPAIR_LEVEL`, when its cell is cheap and that region holds a node, else its free
    region) to a cell holding a node, shortened like a bridge. None when neither holds one."""
    h, w = occupancy.shape
    cell = int(point[1]) * w + int(point[0])
    cells = point_cells(points, w)
    levels: list[float | None] = [None]
    if cost is not None and cost.ravel()[cell] < REPAIR_LEVEL:
        levels.insert(0, REPAIR_LEVEL)
    for level in levels:
        found = _join_at(point, cell, cells, points, occupancy, cost, level, check)
        if found is not None:
            return found
    return None


def _join_at(point: np.ndarray, cell: int, cells: np.ndarray, points: np.ndarray, occupancy: np.ndarray,
             cost: np.ndarray | None, level: float | None, check: Checker) -> Join | None:
    """:func:`join_by_grid` within one level's region (None: the free space)."""
    h, w = occupancy.shape
    mask = ~occupancy if level is None or cost is None else ~occupancy & (cost < level)
    r, c = divmod(cell, w)
    nr, nc = np.divmod(cells, w)
    radius = _JOIN_RADIUS
    # Dijkstra from the point's cell in a window of half-width `radius`, doubled until the
    # nearest node it reaches is nearer than the window's edge (a path that leaves the
    # window is at least radius + 1 long) or the region reached lies inside the window
    # (the whole map is one): that node (lowest index among equals) is the one a search of
    # the whole region finds.
    while True:
        r0, r1, c0, c1 = max(0, r - radius), min(h, r + radius + 1), max(0, c - radius), min(w, c + radius + 1)
        win = mask[r0:r1, c0:c1]
        ww = c1 - c0
        inside = np.flatnonzero((nr >= r0) & (nr < r1) & (nc >= c0) & (nc < c1))
        local = (nr[inside] - r0) * ww + nc[inside] - c0
        inside, local = inside[win.ravel()[local]], local[win.ravel()[local]]
        gu, gv, gw = grid_edges(win)
        graph = csr_matrix((gw, (gu, gv)), shape=(win.size, win.size))
        dist, pred = dijkstra(graph, directed=False, indices=(r - r0) * ww + c - c0, return_predecessors=True)
        reach = np.isfinite(dist.reshape(win.shape))
        closed = not ((r0 > 0 and reach[0].any()) or (r1 < h and reach[-1].any())
                      or (c0 > 0 and reach[:, 0].any()) or (c1 < w and reach[:, -1].any()))
        if len(inside):
            at = int(np.argmin(dist[local]))
            if np.isfinite(dist[local[at]]) and (closed or dist[local[at]] < radius + 1):
                break
        if closed:
            return None          # the point's region lies inside the window and holds no node
        radius *= 2
    node = int(inside[at])
    chain_local = np.asarray(_chain(pred, int(local[at]))[::-1])
    rows, cols = np.divmod(chain_local, ww)
    chain = np.stack([cols + c0 + 0.5, rows + r0 + 0.5], axis=1)
    chain = np.concatenate([np.asarray(point, dtype=np.float64)[None], chain, points[node][None]])
    found = _shorten([chain], check, level)[0]
    if found is None:
        return None
    keep, wts, _ = found
    return Join(node, chain[keep[1:-1]], float(wts.sum()))


def _one_component(nodes: np.ndarray, ptr: np.ndarray, nbr: np.ndarray, use: np.ndarray,
                   comp: np.ndarray) -> np.ndarray:
    """bool (len(nodes),): whether the used neighbours (``nbr[ptr[v]:ptr[v + 1]]`` where
    ``use``) of each node lie in one component of ``comp`` (vacuously true for none)."""
    counts = ptr[nodes + 1] - ptr[nodes]
    idx = np.repeat(ptr[nodes], counts) + (np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts))
    owner = np.repeat(np.arange(len(nodes)), counts)
    keep = use[idx]
    c, owner = comp[nbr[idx[keep]]], owner[keep]
    lo = np.full(len(nodes), np.iinfo(np.int64).max)
    hi = np.full(len(nodes), -1)
    np.minimum.at(lo, owner, c)
    np.maximum.at(hi, owner, c)
    return (hi < 0) | (lo == hi)


def safe_drops(n: int, edges: np.ndarray, cheap: np.ndarray | None, order: np.ndarray, m: int) -> np.ndarray:
    """``m`` nodes to drop from a roadmap of ``n`` nodes without splitting a component.

    ``edges`` (E, 2); ``cheap`` bool (E,) marks the edges of the cheap subgraph (None: no
    cheap level); ``order``: the candidates, best first. Nodes are dropped in batches of
    pairwise non-adjacent candidates; a batch node is dropped only when its remaining
    neighbours lie in one component of the graph without the batch (and its neighbours over
    cheap edges in one component of the cheap subgraph), which keeps every path through it
    re-routable. Where too few candidates pass, the first of the others fill the count.
    Returns intp (m,) (fewer only when ``order`` is shorter).
    """
    if m <= 0 or len(order) == 0:
        return np.zeros(0, dtype=np.intp)
    a = np.concatenate([edges[:, 0], edges[:, 1]])
    b = np.concatenate([edges[:, 1], edges[:, 0]])
    flag = np.ones(len(a), dtype=bool) if cheap is None else np.concatenate([cheap, cheap])
    srt = np.argsort(a, kind="stable")
    a, b, flag = a[srt], b[srt], flag[srt]
    ptr = np.zeros(n + 1, dtype=np.intp)
    np.cumsum(np.bincount(a, minlength=n), out=ptr[1:])
    dropped = np.zeros(n, dtype=bool)
    rejected: list[int] = []
    queue = [int(v) for v in order]
    count = 0
    while count < m and queue:
        taken = np.zeros(n, dtype=bool)
        near = dropped.copy()
        batch, deferred = [], []
        for v in queue:
            if count + len(batch) >= m:
                deferred.append(v)
            elif near[v]:
                deferred.append(v)
            else:
                batch.append(v)
                taken[v] = True
                near[b[ptr[v]:ptr[v + 1]]] = True
        queue = deferred
        if not batch:
            break
        gone = dropped | taken
        live = ~(gone[edges[:, 0]] | gone[edges[:, 1]])
        _, comp = connected_components(_node_graph(n, edges[live]), directed=False)
        comp_cheap = comp
        if cheap is not None:
            _, comp_cheap = connected_components(_node_graph(n, edges[live & cheap]), directed=False)
        ok = _one_component(np.asarray(batch), ptr, b, ~gone[b], comp)
        if cheap is not None:
            ok &= _one_component(np.asarray(batch), ptr, b, ~gone[b] & flag, comp_cheap)
        for v, good in zip(batch, ok.tolist()):
            if good:
                dropped[v] = True
                count += 1
            else:
                rejected.append(v)
    out = list(np.flatnonzero(dropped))
    order_pos = {int(v): i for i, v in enumerate(order)}
    out.sort(key=lambda v: order_pos[v])
    for v in rejected + queue:                       # fill the count (rare)
        if len(out) >= m:
            break
        if not dropped[v]:
            out.append(v)
            dropped[v] = True
    return np.asarray(out[:m], dtype=np.intp)
