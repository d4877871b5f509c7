"""Small raster operations of the planner (3 x 3 dilation and minimum, chessboard distance,
4-connected labels, the 8-connected moves between cells) that do not need
``scipy.ndimage`` on working-size maps.

Importing ``scipy.ndimage`` costs about 0.2 s at a fresh start (SciPy 1.17 rewrites the
docstrings of every function it exports at import time), more than a fresh ``igprm plan``
spends in all four of these operations on a building map. So each one runs in numpy (or
scipy's compiled graph routines, which the planner loads anyway) while the map has at most
:data:`NUMPY_MAX_CELLS` cells and ``scipy.ndimage`` is not loaded yet, and in
``scipy.ndimage`` otherwise. Both give identical results (tests/test_planning_raster.py).
"""

from __future__ import annotations

import math
import sys

import numpy as np

_SQRT2 = math.sqrt(2.0)

#: Largest map (cells) on which the numpy versions run when scipy.ndimage is not loaded.
NUMPY_MAX_CELLS = 600_000


def _use_ndimage(shape: tuple[int, ...]) -> bool:
    return "scipy.ndimage" in sys.modules or int(np.prod(shape)) > NUMPY_MAX_CELLS


def point_cells(points: np.ndarray, width: int) -> np.ndarray:
    """intp (N,): the flat index ``row * width + col`` of the cell holding each pixel point
    (x, y) of ``points`` (float (N, 2), on the map)."""
    return points[:, 1].astype(np.intp) * width + points[:, 0].astype(np.intp)


def dilate3(mask: np.ndarray) -> np.ndarray:
    """bool (H, W): True where ``mask`` has a True cell among the 3 x 3 around (outside the
    map counts False); ``ndimage.maximum_filter(mask, size=3, mode="constant")``."""
    rows = mask.copy()
    rows[:, 1:] |= mask[:, :-1]
    rows[:, :-1] |= mask[:, 1:]
    out = rows.copy()
    out[1:] |= rows[:-1]
    out[:-1] |= rows[1:]
    return out


def min3(values: np.ndarray) -> np.ndarray:
    """The lowest value among the 3 x 3 cells around each cell (edges repeated);
    ``ndimage.minimum_filter(values, size=3, mode="nearest")``."""
    rows = values.copy()
    np.minimum(rows[:, 1:], values[:, :-1], out=rows[:, 1:])
    np.minimum(rows[:, :-1], values[:, 1:], out=rows[:, :-1])
    out = rows.copy()
    np.minimum(out[1:], rows[:-1], out=out[1:])
    np.minimum(out[:-1], rows[1:], out=out[:-1])
    return out


def chessboard_distance(zero: np.ndarray) -> np.ndarray:
    """int32 (H, W): for each cell the chessboard distance (cells) to the nearest True cell
    of ``zero`` (some True); ``ndimage.distance_transform_cdt(~zero, metric="chessboard")``.
    In numpy by growing the True set one 3 x 3 ring at a time (as many rounds as the largest
    distance)."""
    if _use_ndimage(zero.shape):
        from scipy import ndimage

        return ndimage.distance_transform_cdt(~zero, metric="chessboard").astype(np.int32)
    return numpy_chessboard_distance(zero)


def numpy_chessboard_distance(zero: np.ndarray) -> np.ndarray:
    """:func:`chessboard_distance` in numpy, whatever the map size."""
    dist = np.zeros(zero.shape, dtype=np.int32)
    reached = zero.copy()
    k = 0
    while True:
        grown = dilate3(reached)
        new = grown & ~reached
        if not new.any():
            return dist
        k += 1
        dist[new] = k
        reached = grown


def label4(mask: np.ndarray) -> tuple[np.ndarray, int]:
    """(int32 (H, W) labels, count) of the 4-connected components of the True cells of
    ``mask``, numbered 1.. in raster order of their first cell, 0 elsewhere;
    ``ndimage.label(mask)``. In numpy with scipy's connected components of the cell graph
    (which number components in order of their lowest cell index)."""
    if _use_ndimage(mask.shape):
        from scipy import ndimage

        labels, count = ndimage.label(mask)
        return labels.astype(np.int32), int(count)
    return numpy_label4(mask)


def numpy_label4(mask: np.ndarray) -> tuple[np.ndarray, int]:
    """:func:`label4` without scipy.ndimage, whatever the map size."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    h, w = mask.shape
    idx = np.arange(h * w).reshape(h, w)
    right = mask[:, :-1] & mask[:, 1:]
    down = mask[:-1, :] & mask[1:, :]
    src = np.concatenate([idx[:, :-1][right], idx[:-1, :][down]])
    dst = np.concatenate([idx[:, 1:][right], idx[1:, :][down]])
    graph = csr_matrix((np.ones(len(src), dtype=np.int8), (src, dst)), shape=(h * w, h * w))
    _, comp = connected_components(graph, directed=False)
    flat = mask.ravel()
    labels = np.zeros(h * w, dtype=np.int32)
    ids = np.unique(comp[flat])
    labels[flat] = np.searchsorted(ids, comp[flat]) + 1
    return labels.reshape(h, w), int(len(ids))


def grid_edges(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The 8-connected moves between True cells of ``mask`` (bool (h, w)), each once:
    (from, to) flat indices ``row * w + col`` and lengths 1 or sqrt(2); diagonal moves need
    both side cells True (no corner cutting)."""
    h, w = mask.shape
    idx = np.arange(h * w).reshape(h, w)
    src, dst, wt = [], [], []
    for dr, dc, length in ((0, 1, 1.0), (1, 0, 1.0), (1, 1, _SQRT2), (1, -1, _SQRT2)):
        ra, rb = slice(0, h - dr), slice(dr, h)
        ca, cb = (slice(0, w - dc), slice(dc, w)) if dc >= 0 else (slice(1, w), slice(0, w - 1))
        ok = mask[ra, ca] & mask[rb, cb]
        if dr and dc:
            ok &= mask[ra, cb] & mask[rb, ca]
        src.append(idx[ra, ca][ok])
        dst.append(idx[rb, cb][ok])
        wt.append(np.full(int(ok.sum()), length))
    return np.concatenate(src), np.concatenate(dst), np.concatenate(wt)
