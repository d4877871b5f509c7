"""Start/goal pairs and step layers on whole maps, shared by the effect benchmark
(``igprm bench effect``) and the building figures (:mod:`igprm.experiments.building_figures`).

:func:`far_pairs`: far-apart (start, goal) world points, free cells with at least
:data:`START_CLEARANCE_M` clearance in the largest free region, at least
``max(MIN_PAIR_M, PAIR_FRACTION x the region's extent)`` apart. :func:`synthetic_steps`: a
seeded ``step_height`` layer of square patches in open space.
"""

from __future__ import annotations

from typing import Any

import numpy as np

START_CLEARANCE_M = 0.4
MIN_PAIR_M, PAIR_FRACTION = 8.0, 0.35
#: Synthetic steps: patches of this side (m) on cells with at least this clearance (m).
STEP_SIDE_M, STEP_CLEARANCE_M, STEPS_PER_100M2 = (0.5, 1.0), 1.5, 4.0


def far_pairs(grid: Any, clearance: np.ndarray, n: int, rng: np.random.Generator) -> list[tuple[np.ndarray, np.ndarray]]:
    """``n`` far-apart (start, goal) world points in the largest free region (module docstring);
    ``clearance``: float (H, W) metres to the nearest obstacle."""
    from scipy import ndimage

    free = ~grid.occupancy
    labels, k = ndimage.label(free, structure=ndimage.generate_binary_structure(2, 1))
    if k == 0:
        return []
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    region = labels == int(sizes.argmax())
    cells = np.argwhere(region & (clearance >= START_CLEARANCE_M))
    if len(cells) < 2:
        return []
    extent = np.hypot(*(cells.max(0) - cells.min(0))) * grid.resolution
    min_d = max(MIN_PAIR_M, PAIR_FRACTION * extent) / grid.resolution
    out = []
    for _ in range(50 * n):
        if len(out) == n:
            break
        a, b = cells[rng.integers(len(cells))], cells[rng.integers(len(cells))]
        if np.hypot(*(a - b)) >= min_d:
            pa = grid.pixel_to_world(np.array([a[1] + 0.5, a[0] + 0.5]))
            pb = grid.pixel_to_world(np.array([b[1] + 0.5, b[0] + 0.5]))
            out.append((np.asarray(pa, dtype=np.float64), np.asarray(pb, dtype=np.float64)))
    return out


def synthetic_steps(grid: Any, clearance: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """float32 step layer: square patches (side in :data:`STEP_SIDE_M`, low 0.5 or high 1.0)
    centred on cells with at least :data:`STEP_CLEARANCE_M` clearance, about
    :data:`STEPS_PER_100M2` per 100 m2 of free floor (so detours exist)."""
    height = np.zeros(grid.shape, dtype=np.float32)
    cand = np.argwhere(clearance >= STEP_CLEARANCE_M)
    if len(cand) == 0:
        return height
    area = float((~grid.occupancy).sum()) * grid.resolution ** 2
    for _ in range(max(1, int(round(area / 100 * STEPS_PER_100M2)))):
        r, c = cand[rng.integers(len(cand))]
        half = max(1, int(round(rng.uniform(*STEP_SIDE_M) / grid.resolution / 2)))
        patch = (slice(max(r - half, 0), r + half), slice(max(c - half, 0), c + half))
        height[patch] = 0.5 if rng.random() < 0.5 else 1.0
    height[grid.occupancy] = 0
    return height
