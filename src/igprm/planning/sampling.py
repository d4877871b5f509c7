"""Roadmap node sampling: uniform over free space (PRM) and cost-biased (IG-PRM), stratified.

Both draw the same random numbers in the same order: ``u = rng.random(n)`` picks the cells,
then ``rng.random((n, 2))`` places each point uniformly inside its cell.

* PRM: every free cell weighs 1, so points follow the uniform density over the free area.
* IG-PRM: a free cell weighs ``f / F + (1 - f) * v / sum(v)`` with ``f`` the uniform share,
  ``F`` the number of free cells and ``v = (c_min + eps) / (c + eps)`` (``c`` the cell's
  cost, ``c_min`` the lowest free-cell cost), i.e. the mixture of the uniform density and
  ``p(cell) ∝ 1 / (c + eps)``. Every free cell keeps a density of at least ``f / F``. On a
  constant cost map every weight is exactly 1, so IG-PRM draws exactly PRM's points.

Stratification: the free cells are put in the order of a Hilbert curve over the map and
node ``i`` is drawn from the ``i``-th of ``n`` equal slices of the cumulative weight
(``u_i = (i + u[i]) / n``, inverse-CDF lookup). Each node still follows the density above
on average, but the nodes cover the map evenly, without the clumps and holes of independent
draws: every stretch of the curve that carries ``1 / n`` of the weight (a compact patch of
cells) holds exactly one node, so narrow passages and corridors get their share. Measured
effect on roadmap connectivity in docs/planning.md.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from igprm.errors import MapError, ParameterError

#: Name of the sampling scheme, for fingerprints of cached results that depend on it.
SAMPLING_RULE = "hilbert-stratified-mixture"
#: Added to the cost before inverting (p ∝ 1 / (cost + eps)); bounds the weight ratio of a
#: cost-0 and a cost-1 cell to (1 + eps) / eps = 11.
DEFAULT_EPS = 0.1
#: Largest number of curve blocks: bigger maps order blocks of 2^j x 2^j cells along the
#: curve (row-major inside a block), which keeps the ordering linear in the map size.
_MAX_BLOCKS = 1 << 20


def _hilbert_index(side: int, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Position along the Hilbert curve over a ``side`` x ``side`` grid (side a power of 2),
    int64. The quadrant flips and swaps are selections (``np.where``) on 32-bit coordinates
    rather than masked assignments: the same curve, about twice as fast (once per map shape
    and process: a fresh plan on Willow orders 275,000 cells)."""
    dt = np.int32 if side <= (1 << 30) else np.int64
    x, y = x.astype(dt, copy=True), y.astype(dt, copy=True)
    d = np.zeros(x.shape, dtype=np.int64)
    top = dt(side - 1)
    s = side // 2
    while s > 0:
        rx = (x & s) > 0
        ry = (y & s) > 0
        d += ((rx.view(np.uint8) * np.uint8(3)) ^ ry.view(np.uint8)) * np.int64(s * s)
        flip = ~ry & rx
        fx = np.where(flip, top - x, x)
        fy = np.where(flip, top - y, y)
        x = np.where(ry, fx, fy)      # swap x and y where ry is False
        y = np.where(ry, fy, fx)
        s //= 2
    return d


@lru_cache(maxsize=8)
def _curve_order(h: int, w: int) -> np.ndarray:
    """Flat cell indices ``row * w + col`` of an (h, w) map in Hilbert-curve order (read-only)."""
    block = 1
    while (-(-h // block)) * (-(-w // block)) > _MAX_BLOCKS:
        block *= 2
    hb, wb = -(-h // block), -(-w // block)
    side = 1
    while side < max(hb, wb):
        side *= 2
    brow, bcol = np.divmod(np.arange(hb * wb, dtype=np.int64), wb)
    blocks = np.argsort(_hilbert_index(side, bcol, brow), kind="stable")
    cells = np.full((hb * block, wb * block), -1, dtype=np.int64)
    cells[:h, :w] = np.arange(h * w, dtype=np.int64).reshape(h, w)
    cells = cells.reshape(hb, block, wb, block).transpose(0, 2, 1, 3).reshape(hb * wb, block * block)
    order = cells[blocks].ravel()
    order = order[order >= 0].astype(np.intp)
    order.flags.writeable = False
    return order


def curve_order(shape: tuple[int, int]) -> np.ndarray:
    """intp (H * W,): the flat indices of an (H, W) map's cells in Hilbert-curve order."""
    h, w = int(shape[0]), int(shape[1])
    return _curve_order(h, w)


def _pick(weights: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Indices into ``weights`` drawn by inverse CDF with values ``u`` in [0, 1)."""
    cum = np.cumsum(weights)
    idx = np.searchsorted(cum, u * cum[-1], side="right")
    return np.minimum(idx, len(weights) - 1)


def inverse_cost_weights(cost_free: np.ndarray, eps: float = DEFAULT_EPS) -> np.ndarray:
    """float64 weights ``(c_min + eps) / (c + eps)`` for the costs of the free cells (F,)."""
    c = np.asarray(cost_free, dtype=np.float64)
    return (c.min() + eps) / (c + eps)


def cell_weights(cost_free: np.ndarray, uniform_fraction: float, eps: float = DEFAULT_EPS) -> np.ndarray | None:
    """IG-PRM sampling weights of the free cells (F,): the uniform/inverse-cost mixture of the
    module doc, or None where it is uniform (constant cost or ``uniform_fraction == 1``)."""
    v = inverse_cost_weights(cost_free, eps)
    if uniform_fraction >= 1.0 or v.min() == v.max():
        return None
    return uniform_fraction / len(v) + (1.0 - uniform_fraction) * (v / v.sum())


def sample_nodes(occupancy: np.ndarray, n: int, rng: np.random.Generator,
                 cost: np.ndarray | None = None, *, uniform_fraction: float = 0.0,
                 eps: float = DEFAULT_EPS) -> np.ndarray:
    """``n`` points (x, y) in free cells, float64 (n, 2), pixel units, in curve order.

    ``occupancy``: bool (H, W); ``cost``: float (H, W) in [0, 1] or None for uniform (PRM)
    sampling; ``uniform_fraction``: weight of the uniform density in the IG-PRM mixture
    when ``cost`` is given. Deterministic given the state of ``rng``.
    """
    if not isinstance(eps, (int, float, np.number)) or not (np.isfinite(eps) and eps > 0):
        raise ParameterError(f"eps must be a positive number, got {eps!r}")
    if not 0.0 <= uniform_fraction <= 1.0:
        raise ParameterError(f"uniform_fraction must lie in [0, 1], got {uniform_fraction!r}")
    order = curve_order(occupancy.shape)
    free_idx = order[~occupancy.ravel()[order]]
    if len(free_idx) == 0:
        raise MapError("the map has no free cell to sample roadmap nodes from")
    u = rng.random(n)
    offsets = rng.random((n, 2))
    u += np.arange(n)
    u /= n
    weights = None if cost is None else cell_weights(cost.ravel()[free_idx], uniform_fraction, eps)
    pick = _pick(np.ones(len(free_idx)) if weights is None else weights, u)
    rows, cols = np.divmod(free_idx[pick], occupancy.shape[1])
    return np.stack([cols + offsets[:, 0], rows + offsets[:, 1]], axis=1)


#: Standard deviation (px) of the bridge test's second point.
DEFAULT_BRIDGE_SIGMA = 2.0
#: Candidate pairs drawn per wanted bridge node (one round).
_BRIDGE_OVERSAMPLE = 200


def bridge_nodes(occupancy: np.ndarray, n: int, rng: np.random.Generator, *,
                 sigma: float = DEFAULT_BRIDGE_SIGMA) -> np.ndarray:
    """Up to ``n`` narrow-passage points (x, y) by the bridge test (Hsu et al., 2003),
    float64 (M, 2), M <= n.

    A candidate is the midpoint of a point ``a`` uniform over the obstacle cells and
    ``b = a + N(0, sigma^2 I)``: kept when ``a`` and ``b`` both lie in obstacle cells on the
    map and the midpoint in a free cell, i.e. across a gap between two obstacles (a door,
    a corridor) about ``sigma`` to ``2 sigma`` px wide. One round of ``200 n`` candidates,
    the first ``n`` kept in draw order; deterministic given the state of ``rng``.
    """
    if not isinstance(sigma, (int, float, np.number)) or not (np.isfinite(sigma) and sigma > 0):
        raise ParameterError(f"bridge sigma must be a positive number of px, got {sigma!r}")
    h, w = occupancy.shape
    blocked = np.flatnonzero(occupancy.ravel())
    if n <= 0 or len(blocked) == 0 or occupancy.all():
        return np.zeros((0, 2))
    m = _BRIDGE_OVERSAMPLE * n
    cell = blocked[rng.integers(len(blocked), size=m)]
    rows, cols = np.divmod(cell, w)
    a = np.stack([cols + rng.random(m), rows + rng.random(m)], axis=1)
    b = a + rng.normal(0.0, sigma, size=(m, 2))
    mid = (a + b) / 2.0
    on = (b[:, 0] >= 0) & (b[:, 0] < w) & (b[:, 1] >= 0) & (b[:, 1] < h)
    bi = np.where(on[:, None], b, 0.0).astype(np.intp)
    mi = np.where(on[:, None], mid, 0.0).astype(np.intp)
    ok = on & occupancy[bi[:, 1], bi[:, 0]] & ~occupancy[mi[:, 1], mi[:, 0]]
    return mid[ok][:n]
