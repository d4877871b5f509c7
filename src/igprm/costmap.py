"""Validation of cost maps: float32 (H, W) arrays in [0, 1], 1 = avoid.

Kept free of image libraries so that planners can import it cheaply; reading cost maps
from files lives in :mod:`igprm.mapio`.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from igprm.arraycheck import check_plain_array
from igprm.errors import CostMapError


def check_cost_map(cost: np.ndarray, shape: Sequence[int] | None = None) -> np.ndarray:
    """Validate a cost map and return it as a C-contiguous float32 (H, W) array.

    Args:
        cost: array-like (H, W) of bool or numbers; values must be finite and in [0, 1]
            (0 = no extra cost, 1 = avoid).
        shape: the (H, W) the cost map must have (the map's shape), or None to accept any
            2-D shape.

    Raises:
        CostMapError: not 2-D, wrong shape, not bool or real numbers
            (:func:`igprm.arraycheck.check_plain_array`), NaN/inf, or values outside [0, 1].
    """
    try:
        arr = np.asarray(cost)
    except Exception as exc:  # ragged nested lists and the like
        raise CostMapError(f"cost map is not an array: {exc}") from exc
    check_plain_array(arr.dtype, arr.shape, "cost map", CostMapError, ndim=2)
    if shape is not None:
        want = tuple(int(s) for s in shape)
        if arr.shape != want:
            raise CostMapError(f"cost map has shape {arr.shape}, the map has shape {want}")
    if arr.dtype == bool:
        return np.ascontiguousarray(arr, dtype=np.float32)
    finite = np.isfinite(arr)
    if not finite.all():
        bad = int((~finite).sum())
        raise CostMapError(f"cost map contains {bad} NaN or infinite value(s)")
    lo, hi = arr.min(), arr.max()  # checked before the float32 cast, so 1 + 1e-9 fails too
    if lo < 0 or hi > 1:
        raise CostMapError(f"cost map values must lie in [0, 1], got range [{lo:g}, {hi:g}]")
    return np.ascontiguousarray(arr, dtype=np.float32)
