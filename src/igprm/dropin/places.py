"""Named places in the plan: regions to stay out of and regions to pass through.

Rules (docs/regions.md):

* **avoid**: the avoided regions are made impassable (their cells become obstacles of the
  map the roadmap is built and the path is checked on) whenever start and goal lie outside
  them and some route joins them; otherwise they are strongly penalised instead: cost 1 in
  every avoided cell (an edge through one costs ``(floor + 1) / floor`` = 51 times a free
  one at the default floor) on the unblocked map, planned by grid A*. The result says which.
* **via**: each region the sentence names is visited at its via point, the free cell of the
  region farthest from any obstacle and from the region's edge, so the path enters it.
  The order is the sentence's when it says one ("first ..., then ...") and otherwise the
  cheapest of all orders (legs priced by roadmap queries; up to :data:`MAX_VIA` regions).
  A via region with no free cell, or one the path cannot reach, is a failed plan whose
  message names it.
"""

from __future__ import annotations

import itertools
import logging
import math
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from igprm.errors import PointError, RegionError
from igprm.costs.places import PlaceRequest
from igprm.grid import Grid

logger = logging.getLogger(__name__)

#: Most via regions ordered by trying every order (more keep the sentence's order).
MAX_VIA = 5
def via_point(mask: np.ndarray, free: np.ndarray, name: str) -> np.ndarray:
    """The via point of a region: pixel point (x, y) at the centre of the free cell of
    ``mask`` farthest from obstacles and from the region's edge (ties: first in row-major
    order). Raises :class:`RegionError` when the region has no free cell."""
    from igprm.regions.geometry import mask_depth

    inside = mask & free
    if not inside.any():
        raise RegionError(f"region {name!r} has no free cell to pass through")
    r, c = np.unravel_index(int(np.argmax(mask_depth(inside))), inside.shape)
    return np.array([c + 0.5, r + 0.5])


@dataclass(eq=False)
class PlaceLayout:
    """Region masks of one prepared map.

    Attributes:
        request: what the sentence asked for.
        masks: canonical name -> bool (H, W) mask on the original map (avoid and via names).
        mode: "impassable" (avoided regions blocked) or "penalised" (cost 1 inside them);
            "none" without avoided regions.
        via_points: canonical via name -> original pixel point (x, y).
    """

    request: PlaceRequest
    masks: dict[str, np.ndarray]
    mode: str = "none"
    via_points: dict[str, np.ndarray] = field(default_factory=dict)

    def avoid_mask(self) -> np.ndarray | None:
        """bool (H, W) union of the avoided regions (None without any)."""
        if not self.request.avoid:
            return None
        return np.logical_or.reduce([self.masks[n] for n in self.request.avoid])


def layout(request: PlaceRequest, regions: Any, grid: Grid, margins: Mapping[str, float] | None = None
           ) -> PlaceLayout:
    """The masks and via points of ``request`` on ``grid`` (the original map); an avoided
    place with a margin (metres, ``margins``) has its mask dilated by it
    (:func:`igprm.dropin.constraints.margin_masks`)."""
    names = tuple(dict.fromkeys(request.avoid + request.via))
    masks = regions.masks(grid, names) if names else {}
    if margins:
        from igprm.dropin.constraints import margin_masks

        masks = margin_masks(masks, {n: m for n, m in margins.items() if n in request.avoid}, grid.resolution)
    for name, mask in masks.items():
        if not mask.any():
            raise RegionError(f"region {name!r} covers no cell of the map")
    out = PlaceLayout(request, masks, "impassable" if request.avoid else "none")
    free = grid.free.copy()
    avoid = out.avoid_mask()
    if avoid is not None:
        free &= ~avoid
    for name in request.via:
        out.via_points[name] = via_point(masks[name], free, name)
    return out


def blocked_grid(grid: Grid, avoid: np.ndarray) -> Grid:
    """``grid`` with the cells of ``avoid`` turned into obstacles (layers kept)."""
    return Grid(grid.occupancy | avoid, grid.resolution, grid.origin, layers=dict(grid.layers))


def visits(path_px: np.ndarray, masks: dict[str, np.ndarray], step: float = 0.25) -> dict[str, bool]:
    """Whether a path (original pixel points (x, y)) enters each mask, checked every
    ``step`` px along every segment (the map's resolution and finer;
    :func:`igprm.dropin.constraints.path_samples`)."""
    from igprm.dropin.constraints import path_samples

    if len(path_px) == 0:
        return {name: False for name in masks}
    cells: dict[tuple[int, int], tuple[np.ndarray, np.ndarray]] = {}
    out = {}
    for name, mask in masks.items():
        if mask.shape not in cells:
            cells[mask.shape] = path_samples(path_px, mask.shape, step)
        r, c = cells[mask.shape]
        out[name] = bool(mask[r, c].any())
    return out


def order_via(names: Sequence[str], ordered: bool, leg_cost: Callable[[Any, Any], float]) -> tuple[str, ...]:
    """The visiting order: ``names`` as given when ``ordered`` or when there are more than
    :data:`MAX_VIA`, else the order with the least summed ``leg_cost(a, b)`` over
    ``"start" -> names... -> "goal"`` (ties: the sentence's order)."""
    names = tuple(names)
    if ordered or len(names) <= 1 or len(names) > MAX_VIA:
        return names
    best, best_cost = names, math.inf
    for perm in itertools.permutations(names):
        stops = ("start", *perm, "goal")
        total = sum(leg_cost(a, b) for a, b in zip(stops[:-1], stops[1:]))
        if total < best_cost - 1e-9:
            best, best_cost = perm, total
    return best


def summary(layout_: PlaceLayout | None, path_px: np.ndarray | None) -> dict[str, Any] | None:
    """What a plan did with its places: ``{"avoid", "via", "mode", "entered"}`` where
    ``entered`` tells, per named region, whether the path enters it (None without places)."""
    if layout_ is None or layout_.request.empty:
        return None
    entered = visits(path_px, layout_.masks) if path_px is not None and len(path_px) else \
        {n: False for n in layout_.masks}
    return {"avoid": list(layout_.request.avoid), "via": list(layout_.request.via), "mode": layout_.mode,
            "ordered": layout_.request.ordered, "entered": entered,
            "avoided": [n for n in layout_.request.avoid if not entered[n]],
            "visited": [n for n in layout_.request.via if entered[n]]}


def check_not_inside(layout_: PlaceLayout, point_px: np.ndarray) -> bool:
    """Whether ``point_px`` (original pixels) lies outside every avoided region."""
    avoid = layout_.avoid_mask()
    if avoid is None:
        return True
    h, w = avoid.shape
    r, c = int(point_px[1]), int(point_px[0])
    if not (0 <= r < h and 0 <= c < w):
        raise PointError(f"point {tuple(point_px)} lies outside the map")
    return not bool(avoid[r, c])


def penalised(layout_: PlaceLayout) -> PlaceLayout:
    """The same layout in "penalised" mode."""
    return replace(layout_, mode="penalised")
