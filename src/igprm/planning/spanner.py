"""Cost spanners of undirected roadmaps: fewer edges, every pair's cheapest path within a
factor ``stretch`` of the full graph's.

:func:`cost_spanner` is the greedy spanner (Althöfer et al. 1993) computed in weight-ordered
batches with scipy's Dijkstra:

1. **Dominated edges go first.** An edge ``(u, v, w)`` with a two-edge path ``u - x - v``
   cheaper than ``w`` is on no cheapest path; removing all such edges at once keeps every
   pair's cheapest cost exactly (by induction on the weight: the cheaper detour's edges are
   lighter, so they are kept or have a lighter detour themselves). The greedy spanner would
   drop them too (their detour's lighter edges are decided first), so this changes nothing
   but the time.
2. **Greedy in batches.** The remaining edges, lightest first, in ``batches`` groups: an
   edge is kept when the graph kept so far joins its ends at more than ``stretch * w``
   (scipy Dijkstra from the batch's start nodes, bounded by ``stretch`` times the batch's
   heaviest weight). An edge is dropped only when the kept graph already joins its ends
   within ``stretch * w``, and the kept graph only grows, so every edge, and hence every
   pair of nodes, ends within ``stretch`` of the full graph; batching only keeps a few more
   edges than one-at-a-time greedy would.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from igprm.errors import ParameterError

#: Default number of weight-ordered batches of the greedy pass. Measured on the Willow
#: roadmap of docs/nav2.md (36,041 edges, medians of 5 on a shared 2-core machine): 8 batches
#: keep 12,764 edges in 0.43 s, 15 keep 12,307 in 0.48 s, 30 keep 11,927 in 0.62 s.
DEFAULT_BATCHES = 10
#: Two-edge paths enumerated at once by :func:`dominated_edges` (bounds its memory).
_PAIRS_PER_CHUNK = 1 << 21


def symmetric_graph(n: int, edges: np.ndarray, weights: np.ndarray) -> csr_matrix:
    """(n, n) CSR matrix with ``weights`` on both directions of each undirected edge
    (``edges``: intp (E, 2) node indices; duplicate pairs keep their sum, so pass each once)."""
    e = np.asarray(edges, dtype=np.intp).reshape(-1, 2)
    w = np.asarray(weights, dtype=np.float64)
    return csr_matrix((np.r_[w, w], (np.r_[e[:, 0], e[:, 1]], np.r_[e[:, 1], e[:, 0]])), shape=(n, n))


def dominated_edges(n: int, edges: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """bool (E,): edges ``(u, v, w)`` with a path ``u - x - v`` of two edges cheaper than ``w``.

    Every two-edge path is enumerated once per middle node x (``sum deg(x)^2`` pairs,
    vectorised) and matched to the edge list by key ``u * n + v``.
    """
    e = np.asarray(edges, dtype=np.intp).reshape(-1, 2)
    w = np.asarray(weights, dtype=np.float64)
    out = np.zeros(len(e), dtype=bool)
    if len(e) < 2:
        return out
    g = symmetric_graph(n, e, w)
    lo, hi = np.minimum(e[:, 0], e[:, 1]), np.maximum(e[:, 0], e[:, 1])
    ekey = lo.astype(np.int64) * n + hi
    order = np.argsort(ekey, kind="stable")
    sorted_keys = ekey[order]
    deg = np.diff(g.indptr)
    reps = deg.astype(np.int64) ** 2
    ends = np.cumsum(reps)
    start = 0
    while start < n:  # middle nodes in groups of about _PAIRS_PER_CHUNK two-edge paths
        stop = max(int(np.searchsorted(ends, ends[start] - reps[start] + _PAIRS_PER_CHUNK, "right")), start + 1)
        mids = np.arange(start, stop)
        r = reps[mids]
        mid = np.repeat(mids, r)
        local = np.arange(int(r.sum())) - np.repeat(np.cumsum(r) - r, r)
        d = deg[mid]
        i = g.indptr[mid] + local // d
        j = g.indptr[mid] + local % d
        a, b = g.indices[i], g.indices[j]
        sel = a < b
        key = a[sel].astype(np.int64) * n + b[sel]
        pos = np.minimum(np.searchsorted(sorted_keys, key), len(sorted_keys) - 1)
        hit = sorted_keys[pos] == key
        edge = order[pos[hit]]
        out[edge[(g.data[i] + g.data[j])[sel][hit] < w[edge]]] = True
        start = stop
    return out


def _fewest_sources(pairs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(sources, targets) of undirected ``pairs`` (intp (K, 2)), each searched from the end
    that occurs more often among them, so that one Dijkstra answers many pairs."""
    count = np.bincount(pairs.ravel())
    flip = count[pairs[:, 1]] > count[pairs[:, 0]]
    return np.where(flip, pairs[:, 1], pairs[:, 0]), np.where(flip, pairs[:, 0], pairs[:, 1])


def cost_spanner(n: int, edges: np.ndarray, weights: np.ndarray, stretch: float = 1.05, *,
                 batches: int = DEFAULT_BATCHES) -> np.ndarray:
    """bool (E,): the edges of a ``stretch``-spanner of the undirected graph on ``n`` nodes.

    Args:
        n: number of nodes.
        edges: intp (E, 2) node index pairs, each undirected edge once.
        weights: float64 (E,) edge costs, finite and > 0.
        stretch: the largest allowed ratio of a pair's cheapest cost in the spanner to its
            cheapest cost in the full graph (>= 1; 1 keeps every cheapest cost exactly).
        batches: weight-ordered groups of the greedy pass (more: a little sparser, slower).

    Pairs the full graph does not join stay unjoined; pairs it joins stay joined.
    """
    e = np.asarray(edges, dtype=np.intp).reshape(-1, 2)
    w = np.asarray(weights, dtype=np.float64)
    if not (isinstance(stretch, (int, float)) and np.isfinite(stretch) and stretch >= 1):
        raise ParameterError(f"stretch must be a number >= 1, got {stretch!r}")
    if w.shape != (len(e),) or (len(w) and not (np.isfinite(w).all() and (w > 0).all())):
        raise ParameterError("spanner weights must be one finite positive number per edge")
    if not isinstance(batches, int) or batches < 1:
        raise ParameterError(f"batches must be a positive integer, got {batches!r}")
    keep = np.zeros(len(e), dtype=bool)
    candidates = np.flatnonzero(~dominated_edges(n, e, w))
    candidates = candidates[np.argsort(w[candidates], kind="stable")]
    for chunk in np.array_split(candidates, min(batches, max(len(candidates), 1))):
        if not len(chunk):
            continue
        kept = symmetric_graph(n, e[keep], w[keep])
        u, v = _fewest_sources(e[chunk])
        sources, row = np.unique(u, return_inverse=True)
        dist = dijkstra(kept, directed=True, indices=sources, limit=stretch * float(w[chunk].max()))
        keep[chunk[dist[row, v] > stretch * w[chunk]]] = True
    return keep
