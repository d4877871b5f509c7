"""Distances and zones said in the sentence, honoured on the map in metres (issue 23).

A :class:`~igprm.reading.reader.Reading` may carry:

* ``clearance_m``: metres to keep from obstacles along the whole route. The free cells
  closer than that to an obstacle (the **band**: ``d < clearance``, ``d`` the distance from
  a cell's centre to the nearest obstacle cell's centre, the outside of the map counting
  as obstacle, as :func:`igprm.envs.building.clearance_m` measures it) become obstacles of
  the map the roadmap is built, the path checked and refined on: a hard constraint, exact
  on the original map's cells. The stretches from a start or goal that lies inside the
  band to the nearest cell outside it are exempt (the shortest 8-connected path over the
  map's free cells). Where no route keeps the clearance the band is penalised instead
  (cost ``0.5 + 0.5 (1 - d / clearance)`` inside it, grid A* on the unblocked map) and the
  result's notes say so.
* ``margins`` ({place: metres}): the place's region dilated by that many metres (every cell
  whose centre is closer than the margin to a cell of the region) before it is avoided
  (the places rules of :mod:`igprm.dropin.places`: impassable where a route remains).
* ``zones``: a careful zone raises the cost inside its place as the careful reading does
  (the building rule's ``near_obstacle`` mask, ``d <`` :data:`CAREFUL_MARGIN_M`, and the
  steps of a ``step_height`` layer); the zones' speeds, and for a careful route the cells
  near obstacles, make the Nav2 SpeedFilter mask (:func:`speed_limits`).

What a path did with them (:func:`measure`): ``clearance_kept_m``, the path's least
clearance over samples every quarter cell (the exempt end stretches left out), and
``closest_m``, its closest approach to each place with a margin, with one entry per
constraint saying whether it was honoured.

Distance transforms are SciPy's exact Euclidean one, imported only when a sentence says a
distance or a zone (a plain ``igprm plan`` never loads scipy.ndimage).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from igprm.grid import Grid

#: A careful zone, and a careful route's speed mask, treat cells closer than this to an
#: obstacle as "near obstacles" (the building rule's careful margin,
#: :data:`igprm.envs.building.CAREFUL_MARGIN_M`; pinned equal by the tests).
CAREFUL_MARGIN_M = 0.35
#: Least cost of a band cell when the clearance is penalised instead of kept.
BAND_PENALTY = 0.5
#: Roadmap nodes per free working pixel of a map with the band or margin-dilated regions
#: blocked (unless a density or a node count is given): the space left between them and the
#: walls has many passages a few working pixels wide, where the default's cap of 3.2 nodes
#: per free square metre leaves detours (measured: docs/dropin.md, "Distances and zones").
KEPT_NODE_DENSITY = 0.2
#: Spacing (original px) of the samples a path is measured at.
SAMPLE_STEP = 0.25


@dataclass(frozen=True)
class Constraints:
    """The distances and zones a reading says (canonical place names).

    Attributes:
        clearance_m: metres to keep from obstacles, or None.
        margins: place -> metres to keep from it.
        zones: the reading's zones (:class:`igprm.reading.fields.Zone`).
        careful: the route's pace is careful (its speed mask slows near obstacles).
        robot: the reading's robot (which steps a careful zone keeps off).
    """

    clearance_m: float | None = None
    margins: dict[str, float] = field(default_factory=dict)
    zones: tuple[Any, ...] = ()
    careful: bool = False
    robot: str | None = None

    @property
    def empty(self) -> bool:
        """Nothing the planner must honour geometrically (a careful route alone is the cost's)."""
        return self.clearance_m is None and not self.margins and not self.zones

    @property
    def careful_zones(self) -> tuple[Any, ...]:
        return tuple(z for z in self.zones if z.pace == "careful")

    @classmethod
    def of(cls, reading: Any, regions: Any = None) -> "Constraints":
        """The constraints of a reading; place names resolved to the regions' canonical
        names (:meth:`igprm.regions.Regions.get`; RegionError for an unknown one)."""
        from igprm.errors import RegionError

        def canonical(name: str | None) -> str | None:
            if name is None:
                return None
            if regions is None:
                raise RegionError(f"the sentence names the place {name!r}; give a regions file (--regions FILE)")
            return regions.get(name).name

        clearance = getattr(reading, "clearance_m", None)
        if clearance is not None:
            clearance = _metres(clearance, "clearance")
        margins = {canonical(n): _metres(m, f"margin of {n!r}")
                   for n, m in (getattr(reading, "margins", None) or {}).items()}
        zones = tuple(type(z)(canonical(z.place), z.pace, z.speed) for z in (getattr(reading, "zones", ()) or ()))
        return cls(clearance, margins, zones, getattr(reading, "pace", None) == "careful",
                   getattr(reading, "robot", None))


def _metres(value: Any, what: str) -> float:
    from igprm.errors import InstructionError

    v = float(value)
    if not math.isfinite(v) or v <= 0:
        raise InstructionError(f"the {what} must be a positive number of metres, got {value!r}")
    return v


# --------------------------------------------------------------------- geometry
def obstacle_distance_m(occupancy: np.ndarray, resolution: float) -> np.ndarray:
    """float32 (H, W): metres from each cell centre to the nearest obstacle cell centre,
    the outside of the map counting as obstacle; 0 on obstacles."""
    from scipy import ndimage

    padded = np.pad(~np.asarray(occupancy, dtype=bool), 1, constant_values=False)
    return (ndimage.distance_transform_edt(padded)[1:-1, 1:-1] * float(resolution)).astype(np.float32)


def region_distance_m(mask: np.ndarray, resolution: float) -> np.ndarray:
    """float32 (H, W): metres from each cell centre to the nearest cell centre of ``mask``
    (0 inside it; inf everywhere when it is empty)."""
    from scipy import ndimage

    mask = np.asarray(mask, dtype=bool)
    if not mask.any():
        return np.full(mask.shape, np.inf, dtype=np.float32)
    return (ndimage.distance_transform_edt(~mask) * float(resolution)).astype(np.float32)


def dilate_m(mask: np.ndarray, metres: float, resolution: float) -> np.ndarray:
    """``mask`` grown by ``metres``: every cell whose centre is closer than ``metres`` to a
    cell centre of ``mask`` (so a cell exactly at the margin stays outside)."""
    return np.asarray(mask, dtype=bool) | (region_distance_m(mask, resolution) < float(metres))


def clearance_band(distance: np.ndarray, occupancy: np.ndarray, clearance: float) -> np.ndarray:
    """bool (H, W): the free cells closer than ``clearance`` metres to an obstacle."""
    return ~np.asarray(occupancy, dtype=bool) & (distance < float(clearance))


def band_penalty(distance: np.ndarray, band: np.ndarray, clearance: float) -> np.ndarray:
    """float32 (H, W) cost of the band when it is penalised: ``0.5 + 0.5 (1 - d / c)``
    inside it (deeper is dearer), 0 elsewhere."""
    inside = BAND_PENALTY + (1.0 - BAND_PENALTY) * (1.0 - distance / float(clearance))
    return np.where(band, np.clip(inside, BAND_PENALTY, 1.0), 0.0).astype(np.float32)


def band_working(band: np.ndarray, occupancy: np.ndarray, resampling: Any, working_occ: np.ndarray) -> np.ndarray:
    """bool working occupancy of the map with the band blocked: a working cell is blocked
    when it is an obstacle of the working map or none of its original cells is free of the
    band. (Blocking it when any of them is, as the obstacles are, would close every passage
    whose kept part is narrower than a working pixel; the path is made exact on the
    original map instead: :func:`snap_free` and the original-map check.)"""
    from igprm.resample import cost_to_working

    kept = ~(np.asarray(occupancy, dtype=bool) | band)
    return working_occ | ~(cost_to_working(kept.astype(np.float32), resampling) > 0)


def planning_block(bound: "ConstraintLayout | None", avoid: np.ndarray | None, grid: Grid, working_occ: np.ndarray,
                   resampling: Any) -> tuple[np.ndarray | None, np.ndarray]:
    """(cells of the original map to block, or None; the working occupancy to plan on).

    Without a clearance or margin: the avoided regions, blocked on the working map by the
    any-cell rule of :func:`igprm.resample.resample_grid`. With one: the band (when some
    working cell keeps the clearance; else ``bound.hard`` is set False) and the avoided
    regions, blocked on the working map only where no original cell is kept
    (:func:`band_working`), and ``bound.exact`` set: the path is made exact on the original
    map (:meth:`igprm.dropin.prepared.MapRoadmap._kept_leg`)."""
    from igprm.resample import cost_to_working

    if bound is None or (bound.band is None and not bound.said.margins):
        if avoid is None:
            return None, working_occ
        return avoid, working_occ | (cost_to_working(avoid.astype(np.float32), resampling) > 0)
    if bound.band is not None:
        block = bound.band if avoid is None else avoid | bound.band
        kept = band_working(block, grid.occupancy, resampling, working_occ)
        if not kept.all():
            bound.exact = True
            return block, kept
        bound.hard = False  # no free cell keeps it: penalised at every query (a note says so)
    if avoid is None:
        return None, working_occ
    bound.exact = True
    return avoid, band_working(avoid, grid.occupancy, resampling, working_occ)


def snap_free(points: np.ndarray, blocked: np.ndarray, down: int) -> np.ndarray:
    """Pixel points (x, y) of the original map whose cell is ``blocked`` (bool (H, W)) moved
    to the centre of the nearest unblocked cell of their ``down`` x ``down`` working block
    (unchanged where the block has none)."""
    out = np.array(points, dtype=np.float64, copy=True)
    if down <= 1:
        return out
    h, w = blocked.shape
    for k, (x, y) in enumerate(out):
        r, c = min(int(y), h - 1), min(int(x), w - 1)
        if not blocked[r, c]:
            continue
        r0, c0 = (r // down) * down, (c // down) * down
        rr, cc = np.nonzero(~blocked[r0:r0 + down, c0:c0 + down])
        if len(rr) == 0:
            continue
        centres = np.stack([cc + c0 + 0.5, rr + r0 + 0.5], axis=1)
        out[k] = centres[int(np.argmin(np.hypot(*(centres - (x, y)).T)))]
    return out


# ------------------------------------------------------------------- one map
@dataclass(eq=False)
class ConstraintLayout:
    """The constraints of one prepared map, on its original map (as loaded).

    Attributes:
        said: what the reading says.
        grid: the map as loaded.
        distance: float32 metres to the nearest obstacle (None when nothing needs it).
        band: bool free cells closer than the clearance (None without one).
        place_distance: place with a margin -> float32 metres to its region.
        zone_masks: place of a zone (None: the whole map) -> bool mask.
        exempt: occupancy the end-point stretches may cross (obstacles and avoided
            regions, not the band); None without a clearance.
        hard: the band is blocked on the planning map (False where no free cell of the
            working map would remain: the clearance is penalised at every query).
        exact: the planning map blocks the band or margin-dilated regions by the kept-cell
            rule (:func:`planning_block`), so queries are made exact on the original map.
    """

    said: Constraints
    grid: Grid
    distance: np.ndarray | None = None
    band: np.ndarray | None = None
    place_distance: dict[str, np.ndarray] = field(default_factory=dict)
    zone_masks: dict[str | None, np.ndarray] = field(default_factory=dict)
    exempt: np.ndarray | None = None
    hard: bool = True
    exact: bool = False

    @property
    def clearance(self) -> float | None:
        return self.said.clearance_m


def constraint_layout(said: Constraints, grid: Grid, regions: Any, avoid: np.ndarray | None = None
                      ) -> ConstraintLayout:
    """The :class:`ConstraintLayout` of ``said`` on ``grid`` (the original map);
    ``avoid``: the avoided regions (margins included) the end-point stretches may not cross."""
    out = ConstraintLayout(said, grid)
    if said.clearance_m is not None or said.careful_zones:
        out.distance = obstacle_distance_m(grid.occupancy, grid.resolution)
    if said.clearance_m is not None:
        out.band = clearance_band(out.distance, grid.occupancy, said.clearance_m)
    if said.clearance_m is not None or said.margins:
        out.exempt = grid.occupancy if avoid is None else grid.occupancy | avoid
    if said.margins:
        masks = regions.masks(grid, list(said.margins))
        out.place_distance = {n: region_distance_m(masks[n], grid.resolution) for n in said.margins}
    places = [z.place for z in said.zones if z.place is not None]
    masks = regions.masks(grid, places) if places else {}
    out.zone_masks = {z.place: (masks[z.place] if z.place is not None else np.ones(grid.shape, dtype=bool))
                      for z in said.zones}
    return out


def margin_masks(masks: Mapping[str, np.ndarray], margins: Mapping[str, float], resolution: float
                 ) -> dict[str, np.ndarray]:
    """``masks`` with each place of ``margins`` dilated by its margin (:func:`dilate_m`)."""
    return {n: (dilate_m(m, margins[n], resolution) if n in margins else m) for n, m in masks.items()}


def zone_cost(layout_: ConstraintLayout, layers: Mapping[str, Any] | None = None) -> np.ndarray | None:
    """float32 (H, W) in {0, 1} on the original map: the careful reading's cost (obstacles
    nearer than :data:`CAREFUL_MARGIN_M`, and the steps the robot keeps off when a
    ``step_height`` layer is given) inside every careful zone; None without one."""
    zones = layout_.said.careful_zones
    if not zones:
        return None
    assert layout_.distance is not None
    grid = layout_.grid
    rule = ~grid.occupancy & (layout_.distance < CAREFUL_MARGIN_M)
    if layers and "step_height" in layers:
        from igprm.envs.building import masks_needed, rule_masks

        fields = {"passage": None, "pace": "careful", "robot": layout_.said.robot}
        steps = [n for n in masks_needed(fields) if n.startswith("steps")]
        for mask in rule_masks(grid.occupancy, grid.resolution, layers, steps).values():
            rule |= mask
    inside = np.logical_or.reduce([layout_.zone_masks[z.place] for z in zones])
    return (rule & inside).astype(np.float32)


# ------------------------------------------------------------------ measuring
def path_samples(path_px: np.ndarray, shape: tuple[int, int], step: float = SAMPLE_STEP
                 ) -> tuple[np.ndarray, np.ndarray]:
    """(rows, cols) of the cells a path (original pixel points (x, y)) passes, sampled every
    ``step`` px along every segment (every cell it crosses, in order, with repeats)."""
    path_px = np.asarray(path_px, dtype=np.float64)
    pts = [path_px[:1]]
    for a, b in zip(path_px[:-1], path_px[1:]):
        n = max(1, int(math.ceil(float(np.hypot(*(b - a))) / step)))
        t = np.linspace(0.0, 1.0, n + 1)[1:, None]
        pts.append(a + t * (b - a))
    p = np.concatenate(pts)
    h, w = shape
    return (np.clip(np.floor(p[:, 1]).astype(int), 0, h - 1), np.clip(np.floor(p[:, 0]).astype(int), 0, w - 1))


def kept_clearance(d: np.ndarray, clearance: float) -> tuple[float, int, int]:
    """(least clearance, first, last): of the samples' clearances ``d`` (in path order),
    those from the first to the last sample at least ``clearance`` clear (the end stretches
    inside the band are exempt); the whole path when no sample is."""
    ok = np.flatnonzero(d >= clearance)
    if len(ok) == 0:
        return float(d.min()), 0, len(d) - 1
    first, last = int(ok[0]), int(ok[-1])
    return float(d[first:last + 1].min()), first, last


def measure(layout_: ConstraintLayout, path_px: np.ndarray | None, mode: str) -> dict[str, Any]:
    """What a path did with the constraints: ``{"clearance_kept_m", "closest_m",
    "constraints"}``; ``constraints`` lists one dict per constraint (``kind`` "clearance",
    "margin" or "zone", what was asked, what the path kept, ``honoured``, and ``how``:
    "hard" or "penalised" for clearances, the places mode for margins).

    ``mode``: how the clearance was planned ("hard" or "penalised"); for margins it is
    given per place by the caller (see :func:`igprm.dropin.prepared`)."""
    said = layout_.said
    out: dict[str, Any] = {"clearance_kept_m": None, "closest_m": {}, "constraints": []}
    found = path_px is not None and len(path_px) > 0
    rows = cols = None
    if found:
        rows, cols = path_samples(path_px, layout_.grid.shape)
    if said.clearance_m is not None:
        entry: dict[str, Any] = {"kind": "clearance", "asked_m": said.clearance_m, "how": mode}
        if found:
            assert layout_.distance is not None
            kept, first, last = kept_clearance(layout_.distance[rows, cols], said.clearance_m)
            out["clearance_kept_m"] = round(kept, 4)
            entry.update(kept_m=round(kept, 4), honoured=bool(kept >= said.clearance_m - 1e-6),
                         exempt_ends=bool(first > 0 or last < len(rows) - 1))
        else:
            entry.update(kept_m=None, honoured=False)
        out["constraints"].append(entry)
    for name, margin in said.margins.items():
        entry = {"kind": "margin", "place": name, "asked_m": margin}
        if found:
            closest = float(layout_.place_distance[name][rows, cols].min())
            out["closest_m"][name] = round(closest, 4)
            entry.update(closest_m=round(closest, 4), honoured=bool(closest >= margin - 1e-6))
        else:
            entry.update(closest_m=None, honoured=False)
        out["constraints"].append(entry)
    for zone in said.zones:
        entry = {"kind": "zone", **zone.to_dict()}
        if zone.pace == "careful":
            entry["how"] = f"cost raised within {CAREFUL_MARGIN_M:g} m of obstacles inside the zone"
            if found:
                assert layout_.distance is not None
                inside = layout_.zone_masks[zone.place][rows, cols]
                d = layout_.distance[rows, cols][inside]
                entry["kept_m"] = round(float(d.min()), 4) if len(d) else None
                entry["honoured"] = bool(len(d) == 0 or d.min() >= CAREFUL_MARGIN_M - 1e-6)
            else:
                entry["honoured"] = False
        else:
            entry["how"] = "speed limit in the Nav2 speed mask (--speed-mask)"
            entry["honoured"] = True
        out["constraints"].append(entry)
    return out


# ------------------------------------------------------------------ speed mask
def zone_speed(zone: Any) -> float | None:
    """A zone's limit in percent of the maximum: its ``speed``, else
    :data:`igprm.reading.fields.CAREFUL_ZONE_SPEED` for a careful zone, else None (no limit)."""
    from igprm.reading.fields import CAREFUL_ZONE_SPEED

    if zone.speed is not None:
        return float(zone.speed)
    if zone.pace == "careful":
        return float(CAREFUL_ZONE_SPEED)
    return None


def reading_speed_limits(grid: Grid, regions: Any, reading: dict[str, Any] | None) -> np.ndarray:
    """:func:`speed_limits` of a reading as JSON (``zones``, ``pace``): its zones (those
    naming a place only with ``regions``) and, for a careful route, near obstacles."""
    from igprm.reading.fields import Zone

    reading = reading or {}
    zones = tuple(Zone(**z) for z in reading.get("zones") or ())
    if regions is None:
        zones = tuple(z for z in zones if z.place is None)
    return speed_limits(grid, regions, zones, reading.get("pace") == "careful")


def speed_limits(grid: Grid, regions: Any, zones: Any = (), careful: bool = False) -> np.ndarray:
    """uint8 (H, W) Nav2 SpeedFilter mask values (percent of the maximum speed, 0 = no limit):
    each zone's limit (:func:`zone_speed`, rounded to a whole percent, at least 1) on the
    cells of its place (a route-wide zone: every free cell), and for a careful route
    :data:`~igprm.reading.fields.CAREFUL_ZONE_SPEED` on the free cells nearer than
    :data:`CAREFUL_MARGIN_M` to an obstacle; where limits overlap the lowest holds;
    obstacles and every other cell hold 0."""
    from igprm.reading.fields import CAREFUL_ZONE_SPEED

    limit = np.full(grid.shape, np.inf)
    free = ~grid.occupancy
    places = [z.place for z in zones if z.place is not None and zone_speed(z) is not None]
    masks = regions.masks(grid, places) if places else {}
    for zone in zones:
        pct = zone_speed(zone)
        if pct is None:
            continue
        where = masks[regions.get(zone.place).name] & free if zone.place is not None else free
        limit = np.where(where, np.minimum(limit, pct), limit)
    if careful:
        near = free & (obstacle_distance_m(grid.occupancy, grid.resolution) < CAREFUL_MARGIN_M)
        limit = np.where(near, np.minimum(limit, float(CAREFUL_ZONE_SPEED)), limit)
    out = np.where(np.isfinite(limit), np.clip(np.floor(limit + 0.5), 1, 100), 0)
    return out.astype(np.uint8)
