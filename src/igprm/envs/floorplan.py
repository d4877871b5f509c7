"""Procedural floor plans: rooms, corridors, doors, clutter and optional step patches.

A plan is drawn at a given resolution (m/px, default the building model's working scale)
by binary space partitioning of a rectangular building:

1. The building is a ``W x H`` rectangle (each side uniform in :data:`SIZE_M`) inside an
   outer wall of :data:`OUTER_WALL_M`.
2. Each rectangle (from the whole building down) is split across its longer side, with
   probability :data:`CORRIDOR_PROB` (depth 0-1) or :data:`DEEP_CORRIDOR_PROB` (deeper) by
   a *corridor* (a free strip of width uniform in :data:`CORRIDOR_WIDTH_M` between two
   walls), otherwise by one wall. Every wall gets one or two doors (width uniform in
   :data:`DOOR_WIDTH_M`) or, with probability :data:`OPENING_PROB`, a wide opening
   (:data:`OPENING_WIDTH_M`), so every room is reachable. Rectangles smaller than twice
   :data:`MIN_ROOM_M` (or, below depth 2, with probability :data:`LEAF_PROB`) stay rooms.
3. Clutter: up to :data:`MAX_CLUTTER` boxes (sides in :data:`BOX_SIDE_M`) and pillars
   (radius in :data:`PILLAR_RADIUS_M`) inside rooms; an item that would split the free space
   is not placed.
4. Steps (with probability :data:`STEP_PLAN_PROB`): 1-:data:`MAX_STEPS` square patches
   (side in :data:`STEP_SIDE_M`) on free floor, each low (0.5) or high (1.0), in a
   ``step_height`` layer; steps stay free in the occupancy (robots may climb them).

Finally only the largest 4-connected free region is kept (the rest becomes obstacle), so
the free space of a plan is always one connected region. Same seed -> identical plan.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import ndimage

from igprm.errors import DatasetError

SIZE_M = (10.0, 24.0)
OUTER_WALL_M = 0.2
WALL_M = (0.1, 0.25)
CORRIDOR_WIDTH_M = (0.9, 3.0)
DOOR_WIDTH_M = (0.7, 1.2)
OPENING_WIDTH_M = (1.5, 3.0)
OPENING_PROB = 0.15
MIN_ROOM_M = 2.0
CORRIDOR_PROB = 0.55
DEEP_CORRIDOR_PROB = 0.15
LEAF_PROB = 0.3
MAX_DEPTH = 5
MAX_CLUTTER = 12
BOX_SIDE_M = (0.3, 1.5)
PILLAR_RADIUS_M = (0.15, 0.35)
STEP_PLAN_PROB = 0.5
MAX_STEPS = 6
STEP_SIDE_M = (0.4, 1.2)
STEP_HEIGHTS = (0.5, 1.0)

_FOUR = ndimage.generate_binary_structure(2, 1)


@dataclass
class FloorPlan:
    """A generated plan.

    Attributes:
        occupancy: bool (H, W), True = obstacle (walls, clutter, outside).
        step_height: float32 (H, W): 0 floor, 0.5 low step, 1.0 high step (free cells only).
        resolution: m/px.
        tags: JSON-serialisable description: ``size_m``, ``corridors`` and ``doors`` (widths
            in metres), ``rooms``, ``clutter``, ``steps``, ``seed``.
    """

    occupancy: np.ndarray
    step_height: np.ndarray
    resolution: float
    tags: dict[str, Any] = field(default_factory=dict)


class _Builder:
    def __init__(self, rng: np.random.Generator, res: float, h: int, w: int) -> None:
        self.rng, self.res = rng, res
        self.occ = np.ones((h, w), dtype=bool)
        self.rooms: list[tuple[int, int, int, int]] = []
        self.corridors: list[float] = []
        self.doors: list[float] = []

    def px(self, metres: float) -> int:
        return max(1, int(round(metres / self.res)))

    def uniform_px(self, bounds: tuple[float, float]) -> int:
        return self.px(float(self.rng.uniform(*bounds)))

    def wall(self, axis: int, pos: int, thick: int, lo: int, hi: int) -> None:
        """A wall of ``thick`` px at ``pos`` across ``[lo, hi)`` along the other axis, with doors."""
        if axis == 0:
            self.occ[pos:pos + thick, lo:hi] = True
        else:
            self.occ[lo:hi, pos:pos + thick] = True
        span = hi - lo
        opening = self.rng.random() < OPENING_PROB
        n = 1 if opening else (1 if self.rng.random() < 0.6 else 2)
        for _ in range(n):
            width = self.uniform_px(OPENING_WIDTH_M if opening else DOOR_WIDTH_M)
            width = min(width, span - 2)
            if width < 1:
                continue
            start = lo + 1 + int(self.rng.integers(max(1, span - width - 1)))
            if axis == 0:
                self.occ[pos:pos + thick, start:start + width] = False
            else:
                self.occ[start:start + width, pos:pos + thick] = False
            self.doors.append(width * self.res)

    def split(self, rect: tuple[int, int, int, int], depth: int) -> None:
        r0, c0, r1, c1 = rect
        h, w = r1 - r0, c1 - c0
        min_room = self.px(MIN_ROOM_M)
        axis = 0 if h > w else 1  # 0: a horizontal wall (split rows)
        if h == w:
            axis = int(self.rng.integers(2))
        length = h if axis == 0 else w
        thick = self.uniform_px(WALL_M)
        if (depth >= MAX_DEPTH or length < 2 * min_room + thick
                or (depth >= 2 and self.rng.random() < LEAF_PROB)):
            self.rooms.append(rect)
            return
        lo, hi = (c0, c1) if axis == 0 else (r0, r1)
        base = r0 if axis == 0 else c0
        p_corr = CORRIDOR_PROB if depth <= 1 else DEEP_CORRIDOR_PROB
        cw = self.uniform_px(CORRIDOR_WIDTH_M)
        if self.rng.random() < p_corr and length >= 2 * min_room + cw + 2 * thick:
            room = length - cw - 2 * thick
            a = min_room + int(self.rng.integers(room - 2 * min_room + 1))
            p1 = base + a
            p2 = p1 + thick + cw
            self.wall(axis, p1, thick, lo, hi)
            self.wall(axis, p2, thick, lo, hi)
            self.corridors.append(cw * self.res)
            first = (r0, c0, p1, c1) if axis == 0 else (r0, c0, r1, p1)
            second = (p2 + thick, c0, r1, c1) if axis == 0 else (r0, p2 + thick, r1, c1)
        else:
            a = min_room + int(self.rng.integers(length - 2 * min_room - thick + 1))
            p = base + a
            self.wall(axis, p, thick, lo, hi)
            first = (r0, c0, p, c1) if axis == 0 else (r0, c0, r1, p)
            second = (p + thick, c0, r1, c1) if axis == 0 else (r0, p + thick, r1, c1)
        self.split(first, depth + 1)
        self.split(second, depth + 1)

    def clutter(self) -> int:
        placed = 0
        if not self.rooms:
            return 0
        rr, cc = np.mgrid[0:self.occ.shape[0], 0:self.occ.shape[1]]
        for _ in range(int(self.rng.integers(MAX_CLUTTER + 1))):
            r0, c0, r1, c1 = self.rooms[int(self.rng.integers(len(self.rooms)))]
            if self.rng.random() < 0.6:
                bh, bw = self.uniform_px(BOX_SIDE_M), self.uniform_px(BOX_SIDE_M)
                if r1 - r0 <= bh + 2 or c1 - c0 <= bw + 2:
                    continue
                y = r0 + 1 + int(self.rng.integers(r1 - r0 - bh - 1))
                x = c0 + 1 + int(self.rng.integers(c1 - c0 - bw - 1))
                item = np.zeros_like(self.occ)
                item[y:y + bh, x:x + bw] = True
            else:
                rad = float(self.rng.uniform(*PILLAR_RADIUS_M)) / self.res
                y = float(self.rng.uniform(r0, r1))
                x = float(self.rng.uniform(c0, c1))
                item = (rr + 0.5 - y) ** 2 + (cc + 0.5 - x) ** 2 <= rad ** 2
            trial = self.occ | item
            _, n = ndimage.label(~trial, structure=_FOUR)
            if n == 1:
                self.occ = trial
                placed += 1
        return placed

    def steps(self) -> tuple[np.ndarray, int]:
        height = np.zeros(self.occ.shape, dtype=np.float32)
        if self.rng.random() >= STEP_PLAN_PROB:
            return height, 0
        n = 0
        free = np.argwhere(~self.occ)
        for _ in range(1 + int(self.rng.integers(MAX_STEPS))):
            side = self.uniform_px(STEP_SIDE_M)
            r, c = free[int(self.rng.integers(len(free)))]
            patch = np.zeros_like(self.occ)
            patch[r:r + side, c:c + side] = True
            height[patch & ~self.occ] = STEP_HEIGHTS[int(self.rng.integers(len(STEP_HEIGHTS)))]
            n += 1
        return height, n


def generate_floorplan(seed: int | np.random.Generator, *, resolution: float = 0.1,
                       size_m: tuple[float, float] = SIZE_M) -> FloorPlan:
    """A random floor plan (module docstring) at ``resolution`` m/px; same seed, same plan.

    Raises :class:`DatasetError` for a non-positive resolution or a size range that is not
    ``0 < low <= high`` (metres), or a building too small for one room.
    """
    res = float(resolution)
    if not np.isfinite(res) or res <= 0:
        raise DatasetError(f"floor-plan resolution must be a positive number of m/px, got {resolution!r}")
    lo, hi = (float(v) for v in size_m)
    if not (0 < lo <= hi):
        raise DatasetError(f"floor-plan size range must satisfy 0 < low <= high metres, got {size_m!r}")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    h_m, w_m = float(rng.uniform(lo, hi)), float(rng.uniform(lo, hi))
    h, w = int(round(h_m / res)), int(round(w_m / res))
    b = _Builder(rng, res, h, w)
    outer = b.px(OUTER_WALL_M)
    if h <= 2 * outer + 2 or w <= 2 * outer + 2:
        raise DatasetError(f"a {w_m:.1f} x {h_m:.1f} m building at {res:g} m/px is too small for a room")
    b.occ[outer:h - outer, outer:w - outer] = False
    b.split((outer, outer, h - outer, w - outer), 0)
    labels, n = ndimage.label(~b.occ, structure=_FOUR)
    if n > 1:  # a door blocked by a later wall: keep the largest region only
        sizes = np.bincount(labels.ravel())
        sizes[0] = 0
        b.occ = labels != int(sizes.argmax())
    placed = b.clutter()
    height, n_steps = b.steps()
    tags = {"size_m": [round(w_m, 3), round(h_m, 3)], "corridors": [round(v, 3) for v in b.corridors],
            "doors": [round(v, 3) for v in b.doors], "rooms": len(b.rooms), "clutter": placed,
            "steps": n_steps, "seed": int(seed) if not isinstance(seed, np.random.Generator) else None}
    return FloorPlan(b.occ, height, res, tags)
