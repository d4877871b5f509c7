"""Synthetic walls-and-passages environment (paper section V-A).

A 64 x 64 map holds one to four straight walls, each horizontal or vertical (chosen per
wall, so walls may cross), each spanning the whole map and 2 px thick. Every wall has one
narrow passage (3 or 4 px wide) and one wide passage (8, 9 or 10 px wide). Start and goal
lie near two opposite corners, so every path crosses every wall through one of its passages.

Layout rules (pixels):

* walls keep >= 8 px of free space to the map border and to any parallel wall;
* a passage keeps >= 2 px of wall to the map border, >= 3 px of wall to a crossing wall and
  >= 6 px of wall to the other passage of its wall;
* the passage mask of a gap covers the gap's cells across the wall's thickness plus a margin
  of 1 px beyond each face of the wall (so a roadmap edge through the gap always touches
  masked cells, and a learned cost map has a visible mark there);
* start and goal are cell centres 1-4 px (in x and in y, independently) from two opposite
  corners; the corner pair and which end is the start are random.

A layout is kept only when the free space is one 4-connected region (every region between
walls is reachable) and start and goal are 4-connected through zero-cost cells under every
intent; otherwise its passages and corners are drawn again (the wall count and lines are
kept for up to ``GAP_TRIES`` draws, so the rejections do not bias the layout towards few or
parallel walls). Two horizontal plus two vertical walls are never drawn: their nine regions
with two passages per wall cannot be both all reachable and crossable by a wide-only and a
narrow-only route (those two routes would form a cycle of 8 openings, leaving a region
cut off).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Sequence

import numpy as np
from scipy import ndimage

from igprm.envs import check_intent
from igprm.envs.base import Scene
from igprm.errors import DatasetError

SIZE = 64
WALL_THICKNESS = 2
MIN_WALLS, MAX_WALLS = 1, 4
NARROW_WIDTHS: tuple[int, ...] = (3, 4)
WIDE_WIDTHS: tuple[int, ...] = (8, 9, 10)
BORDER_CLEARANCE = 8
PARALLEL_CLEARANCE = 8
CROSS_CLEARANCE = 3
GAP_SEPARATION = 6
EDGE_WALL = 2
PASSAGE_MARGIN = 1
CORNER_OFFSETS: tuple[int, int] = (1, 4)
MAX_TRIES = 2000
GAP_TRIES = 100  # passage/corner draws per set of wall lines

_CORNERS = ("top-left", "top-right", "bottom-right", "bottom-left")


@dataclass(frozen=True)
class Wall:
    """One wall: ``orientation`` "h" (rows ``position..position+thickness-1``) or "v"
    (columns); ``narrow`` and ``wide`` are the passages as (first cell, width) along it."""

    orientation: str
    position: int
    thickness: int
    narrow: tuple[int, int]
    wide: tuple[int, int]


def _positions(rng: np.random.Generator, k: int) -> list[int] | None:
    """k sorted wall positions (first row/col) obeying border and parallel clearances."""
    lo = BORDER_CLEARANCE
    hi = SIZE - BORDER_CLEARANCE - WALL_THICKNESS
    step = WALL_THICKNESS + PARALLEL_CLEARANCE
    slack = hi - lo - step * (k - 1)
    if slack < 0:
        return None
    offsets = np.sort(rng.integers(0, slack + 1, size=k))
    return [int(lo + o + step * i) for i, o in enumerate(offsets)]


def _gap_starts(width: int, blocked: list[tuple[int, int]]) -> np.ndarray:
    """First cells a gap of ``width`` may start at, avoiding half-open ``blocked`` ranges."""
    starts = np.arange(EDGE_WALL, SIZE - EDGE_WALL - width + 1)
    ok = np.ones(len(starts), dtype=bool)
    for b0, b1 in blocked:
        ok &= (starts + width <= b0) | (starts >= b1)
    return starts[ok]


def _place_gaps(rng: np.random.Generator, crossing: list[int]) -> tuple[tuple[int, int], tuple[int, int]] | None:
    """(narrow, wide) passages along one wall, or None when they do not fit."""
    blocked = [(c - CROSS_CLEARANCE, c + WALL_THICKNESS + CROSS_CLEARANCE) for c in crossing]
    widths = {"narrow": int(rng.choice(NARROW_WIDTHS)), "wide": int(rng.choice(WIDE_WIDTHS))}
    gaps: dict[str, tuple[int, int]] = {}
    order = ["narrow", "wide"] if rng.random() < 0.5 else ["wide", "narrow"]
    for kind in order:
        starts = _gap_starts(widths[kind], blocked)
        if len(starts) == 0:
            return None
        a = int(rng.choice(starts))
        gaps[kind] = (a, widths[kind])
        blocked.append((a - GAP_SEPARATION, a + widths[kind] + GAP_SEPARATION))
    return gaps["narrow"], gaps["wide"]


def _draw_lines(rng: np.random.Generator, n: int) -> dict[str, list[int]] | None:
    """Orientations and positions of ``n`` walls: {"h": [rows], "v": [cols]}."""
    orient = rng.choice(np.array(["h", "v"]), size=n)
    if n == 4 and np.sum(orient == "h") == 2:
        return None  # 2 + 2 crossing walls cannot keep every region reachable (see module doc)
    pos: dict[str, list[int]] = {}
    for o in ("h", "v"):
        p = _positions(rng, int(np.sum(orient == o)))
        if p is None:
            return None
        pos[o] = p
    return pos


def _draw_gaps(rng: np.random.Generator, pos: dict[str, list[int]]) -> list[Wall] | None:
    """Walls at the given positions, each with a random narrow and wide passage."""
    walls = []
    for o, other in (("h", "v"), ("v", "h")):
        for p in pos[o]:
            gaps = _place_gaps(rng, pos[other])
            if gaps is None:
                return None
            walls.append(Wall(o, p, WALL_THICKNESS, gaps[0], gaps[1]))
    return walls


def rasterize(walls: list[Wall], size: int = SIZE) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Occupancy and the narrow/wide passage masks of ``walls``: three bool (size, size)."""
    occ = np.zeros((size, size), dtype=bool)
    masks = {"narrow": np.zeros_like(occ), "wide": np.zeros_like(occ)}
    for w in walls:
        band = slice(w.position, w.position + w.thickness)
        if w.orientation == "h":
            occ[band, :] = True
        else:
            occ[:, band] = True
    for w in walls:  # carve after all walls exist: a gap never overlaps a crossing wall
        band = slice(w.position, w.position + w.thickness)
        margin = slice(max(w.position - PASSAGE_MARGIN, 0), w.position + w.thickness + PASSAGE_MARGIN)
        for kind, (a, width) in (("narrow", w.narrow), ("wide", w.wide)):
            along = slice(a, a + width)
            if w.orientation == "h":
                occ[band, along] = False
                masks[kind][margin, along] = True
            else:
                occ[along, band] = False
                masks[kind][along, margin] = True
    for m in masks.values():
        m &= ~occ
    return occ, masks["narrow"], masks["wide"]


def _corner_point(rng: np.random.Generator, corner: str) -> np.ndarray:
    lo, hi = CORNER_OFFSETS
    dx, dy = (int(v) for v in rng.integers(lo, hi + 1, size=2))
    col = dx if "left" in corner else SIZE - 1 - dx
    row = dy if "top" in corner else SIZE - 1 - dy
    return np.array([col + 0.5, row + 0.5])


def _connected(free: np.ndarray, a: np.ndarray, b: np.ndarray) -> bool:
    """Whether cells of points a and b are 4-connected through ``free`` cells."""
    labels, _ = ndimage.label(free)
    la = labels[int(a[1]), int(a[0])]
    return bool(la != 0 and la == labels[int(b[1]), int(b[0])])


def generate_scene(seed: int | np.random.Generator) -> Scene:
    """A random walls-and-passages scene (64 x 64) with start and goal at opposite corners.

    Same seed -> identical scene. Raises :class:`DatasetError` if no valid layout is found
    within ``MAX_TRIES`` draws (does not happen with the module's constants).
    """
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    # The wall count is drawn once and the wall lines are kept while passages and corners
    # are redrawn, so rejections do not bias the layout towards few or parallel walls.
    n_walls = int(rng.integers(MIN_WALLS, MAX_WALLS + 1))
    lines = None
    for attempt in range(MAX_TRIES):
        if lines is None or attempt % GAP_TRIES == 0:
            lines = _draw_lines(rng, n_walls)
            if lines is None:
                continue
        walls = _draw_gaps(rng, lines)
        if walls is None:
            continue
        occ, narrow, wide = rasterize(walls)
        c = int(rng.integers(4))
        start_corner, goal_corner = _CORNERS[c], _CORNERS[(c + 2) % 4]
        start, goal = _corner_point(rng, start_corner), _corner_point(rng, goal_corner)
        free = ~occ
        if ndimage.label(free)[1] != 1:
            continue
        if not (_connected(free & ~narrow, start, goal) and _connected(free & ~wide, start, goal)):
            continue
        tags: dict[str, Any] = {
            "walls": [asdict(w) for w in walls],
            "n_walls": len(walls),
            "start_corner": start_corner,
            "goal_corner": goal_corner,
            "layout_attempts": attempt + 1,
        }
        return Scene("synthetic", occ, start, goal, masks={"narrow": narrow, "wide": wide}, tags=tags)
    raise DatasetError(f"no valid synthetic layout found in {MAX_TRIES} draws")


def draw_scene(seed: int, maps: Sequence[Any] | None = None, *, intent: str | None = None,
               plans: bool = True) -> Scene:
    """:func:`generate_scene` of ``seed`` (the environment registry's generator call; the
    layout depends on neither maps, intent nor ``plans``)."""
    return generate_scene(seed)


#: Generator constants a dataset manifest records (:func:`manifest_params`).
MANIFEST_CONSTANTS: tuple[str, ...] = (
    "SIZE", "WALL_THICKNESS", "MIN_WALLS", "MAX_WALLS", "NARROW_WIDTHS", "WIDE_WIDTHS", "BORDER_CLEARANCE",
    "PARALLEL_CLEARANCE", "CROSS_CLEARANCE", "GAP_SEPARATION", "EDGE_WALL", "PASSAGE_MARGIN", "CORNER_OFFSETS")


def manifest_params() -> dict[str, Any]:
    """``{constant name in lower case: value}`` of :data:`MANIFEST_CONSTANTS`."""
    return {k.lower(): globals()[k] for k in MANIFEST_CONSTANTS}


def expert_cost(scene: Scene, intent: str) -> np.ndarray:
    """Expert cost of a synthetic scene: float32 (H, W) in {0, 1}.

    Obstacles cost 1 under every intent; ``wide`` also gives the narrow passages 1,
    ``narrow`` the wide passages; ``shortest`` only the obstacles; every other cell 0.
    """
    check_intent("synthetic", intent)
    if scene.env != "synthetic":
        raise DatasetError(f"expected a synthetic scene, got one of {scene.env!r}")
    for name in ("narrow", "wide"):
        if name not in scene.masks:
            raise DatasetError(f"synthetic scene lacks the {name!r} passage mask")
    cost = scene.occupancy.copy()
    if intent == "wide":
        cost |= scene.masks["narrow"]
    elif intent == "narrow":
        cost |= scene.masks["wide"]
    return cost.astype(np.float32)
