"""A map prepared for many queries (:class:`MapRoadmap`): original map, working map, cost
map and roadmap, answering start/goal queries in world metres or original pixels.

Per query: check start and goal on the original map (errors name the nearest free point in
the caller's coordinates); join each to the working map (the point itself when its working
cell is free, else the shortest 8-connected grid path on the original map to the nearest
original cell whose working cell is free, searched in a growing window); plan on the
working map (when the roadmap leaves two points of one free region unconnected, a grid
search on the working map answers instead); scale the path back; check every segment exactly on the
original occupancy and re-plan any colliding piece with grid A* on the original map.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from igprm.costmap import check_cost_map
from igprm.dropin.constraints import ConstraintLayout, band_penalty, measure, snap_free
from igprm.dropin.inputs import map_point
from igprm.dropin.places import PlaceLayout, check_not_inside, order_via, penalised, summary
from igprm.dropin.result import MapPlanResult
from igprm.errors import ParameterError
from igprm.grid import Grid
from igprm.planning.api import PLANNERS
from igprm.planning.astar import astar, window_search
from igprm.planning.collision import CollisionMaps, point_free, segments_free_fast
from igprm.planning.edgecost import DEFAULT_FLOOR, edge_cost
from igprm.planning.gridgraph import dedupe_path, exact_maps, grid_join, repair_segment
from igprm.planning.raster import label4
from igprm.planning.result import PlanResult
from igprm.planning.roadmap import Roadmap
from igprm.resample import Resampling, cost_to_original, resample_grid

logger = logging.getLogger(__name__)

#: Largest half-width (in working pixels) of the window searched to join an end point.
MAX_JOIN_RADIUS = 64
#: First half-width (working px) of the window in which an end point that the roadmap leaves
#: unconnected joins it along the grid (:meth:`MapRoadmap._grid_joined`; doubled as needed).
JOIN_WINDOW = 32


@dataclass(eq=False, kw_only=True)
class MapRoadmap:
    """A map prepared for many queries: original map, working map, cost map, roadmap.

    Attributes:
        grid: the original map.
        resampling: original <-> working pixel factor.
        cost: float32 working cost map, or None (planner "prm" without a cost source).
        roadmap: the working-map :class:`~igprm.planning.roadmap.Roadmap` (None for "astar").
        planner: "igprm", "prm" or "astar".
        map_hash: :func:`igprm.mapio.map_hash` of ``grid``.
        instruction, model_name, model_hash: where the cost map came from (None when a
            cost map was given).
        cost_source: "model", "cost map" or None.
        default_pixels: whether queries take pixel points when ``pixels`` is None.
        seed, nodes: the roadmap's seed and node count.
        timings: milliseconds per preparation stage.
        working: the working map (computed from ``grid`` when None).
        interpretation: what the model understood the instruction as
            (``CostModel.interpret(text).to_dict()``), or None without a model.
        regions: the :class:`igprm.regions.Regions` of the map, or None.
        places: the named places of the sentence (:class:`~igprm.dropin.places.PlaceLayout`),
            or None. With avoided regions in "impassable" mode, ``grid`` is the map with
            those regions blocked and ``base_grid`` the map as loaded.
        base_grid: the map as loaded (None: ``grid`` itself).
        refine: shortcut and smooth each path on the original map (real maps; off for the
            paper's reproduction, which keeps raw roadmap paths).
        notes: plain sentences about how the request was read (a field the map cannot
            honour, a fallback taken).
        constraints: the sentence's clearance, margins and zones on this map
            (:class:`~igprm.dropin.constraints.ConstraintLayout`), or None. With a clearance
            ``grid`` has the band blocked; ends inside it join the rest over ``exempt``.
    """

    grid: Grid
    resampling: Resampling
    cost: np.ndarray | None
    roadmap: Roadmap | None
    planner: str
    map_hash: str
    instruction: str | None = None
    model_name: str | None = None
    model_hash: str | None = None
    cost_source: str | None = None
    default_pixels: bool = False
    seed: int = 0
    nodes: int = 0
    timings: dict[str, float] = field(default_factory=dict)
    working: Grid | None = None
    interpretation: dict[str, Any] | None = None
    places: PlaceLayout | None = None
    regions: Any = None
    base_grid: Grid | None = None
    refine: bool = False
    notes: list[str] = field(default_factory=list)
    constraints: ConstraintLayout | None = None
    _relaxed_map: "MapRoadmap | None" = field(default=None, init=False, repr=False)
    _kept_labels: np.ndarray | None = field(default=None, init=False, repr=False)
    _places_map: "MapRoadmap | None" = field(default=None, init=False, repr=False)
    _orig_maps: CollisionMaps | None = field(default=None, init=False, repr=False)
    _fallback: "MapRoadmap | None" = field(default=None, init=False, repr=False)
    _refiner: Any = field(default=None, init=False, repr=False)
    _labels: np.ndarray | None = field(default=None, init=False, repr=False)
    _orig_cost: np.ndarray | None = field(default=None, init=False, repr=False)
    _orig_edge: Any = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        if self.planner not in PLANNERS:
            raise ParameterError(f"unknown planner {self.planner!r}; expected one of {', '.join(PLANNERS)}")
        if self.working is None:
            self.working = resample_grid(self.grid, self.resampling)
        elif self.working.shape != self.resampling.working_shape(self.grid.shape):
            raise ParameterError(f"working map {self.working.shape} does not match the resampling of the "
                                 f"{self.grid.shape} map")
        if self.cost is not None:
            self.cost = check_cost_map(self.cost, self.working.shape)
        if self.roadmap is not None and self.roadmap.occupancy.shape != self.working.shape:
            raise ParameterError(f"roadmap occupancy {self.roadmap.occupancy.shape} does not match the "
                                 f"working map {self.working.shape}")

    # ----------------------------------------------------------------- caches
    def cost_map(self) -> np.ndarray | None:
        """float32 (H, W) cost map at the original resolution (None without one)."""
        if self.cost is None:
            return None
        if self._orig_cost is None:
            self._orig_cost = cost_to_original(self.cost, self.resampling, self.grid.shape)
        return self._orig_cost

    def _maps(self) -> CollisionMaps:
        if self._orig_maps is None:
            self._orig_maps = exact_maps(self.grid.occupancy)
        return self._orig_maps

    # ----------------------------------------------------------------- query
    def query(self, start: Any, goal: Any, *, pixels: bool | None = None) -> MapPlanResult:
        """The path from ``start`` to ``goal``, points (x, y) in world metres (or pixels of
        the original map with ``pixels=True``; None: :attr:`default_pixels`).

        Raises:
            PointError: a point that is not two finite numbers, off the map or touching an
                obstacle; the message names the nearest free point in the same coordinates.
        """
        t0 = time.perf_counter()
        use_pixels = self.default_pixels if pixels is None else bool(pixels)
        coords = "pixels" if use_pixels else "world"
        loaded = self.loaded_grid
        s = map_point(loaded, start, "start", pixels=use_pixels)
        g = map_point(loaded, goal, "goal", pixels=use_pixels)
        result = self._answer(s, g, coords)
        result.timings["query_ms"] = (time.perf_counter() - t0) * 1e3
        return result

    def _answer(self, s: np.ndarray, g: np.ndarray, coords: str) -> MapPlanResult:
        """The query on this map (places, then the clearance's fallback), measured against
        the constraints (:func:`igprm.dropin.constraints.measure`)."""
        bound = self.constraints
        keeps = bound is None or bound.band is None or bound.hard
        result = None
        if keeps:
            result = self._leg(s, g, coords) if self.places is None or self.places.request.empty else \
                self._query_places(s, g, coords)
        mode = "hard"
        if bound is not None and bound.band is not None and (result is None or not result.success):
            why = result.message if result is not None else "no free cell of the working map keeps it"
            relaxed = self._relaxed()._answer(s, g, coords)
            if relaxed.success or result is None:
                result, mode = relaxed, "penalised"
            gave_up_places = self.places is not None and self.places.mode == "impassable" and \
                (relaxed.places or {}).get("mode") == "penalised"
            if keeps and gave_up_places:  # the avoided regions fail on their own: keep the clearance
                kept = self._through(self._places_relaxed(), s, g, coords)
                if kept.success:
                    kept.notes.append(f"the avoided regions could not be made impassable ({why}); they were "
                                      "strongly penalised instead")
                    result, mode = kept, "hard"
        if bound is not None:
            result.constraints = measure(bound, result.path_pixels if result.success else None, mode)
            if mode == "penalised" and result.success:
                result.notes.append(
                    f"the map is narrower than the clearance of {bound.clearance:g} m asked ({why}); the clearance "
                    f"was penalised instead of kept: the path keeps {result.constraints['clearance_kept_m']:g} m "
                    "at its narrowest")
        return result

    def _relaxed(self) -> "MapRoadmap":
        """The same map with the clearance band unblocked and penalised
        (:func:`~igprm.dropin.constraints.band_penalty`), avoided regions as they were,
        grid A*."""
        if self._relaxed_map is None:
            from igprm.dropin.places import blocked_grid
            from igprm.resample import cost_to_working

            bound = self.constraints
            assert bound is not None and bound.band is not None and bound.distance is not None
            loaded = self.loaded_grid
            avoid = self.places.avoid_mask() if self.places is not None else None
            grid = blocked_grid(loaded, avoid) if avoid is not None else loaded
            working = resample_grid(grid, self.resampling)
            base = self.cost if self.cost is not None else np.zeros(working.shape, dtype=np.float32)
            pen = cost_to_working(band_penalty(bound.distance, bound.band, bound.clearance), self.resampling)
            self._relaxed_map = MapRoadmap(
                grid=grid, resampling=self.resampling, cost=np.maximum(base, pen), roadmap=None, planner="astar",
                map_hash=self.map_hash, instruction=self.instruction, model_name=self.model_name,
                model_hash=self.model_hash, cost_source=self.cost_source, default_pixels=self.default_pixels,
                seed=self.seed, timings=self.timings, working=working, interpretation=self.interpretation,
                refine=self.refine, places=self.places, regions=self.regions,
                base_grid=loaded if grid is not loaded else None, notes=self.notes)
        return self._relaxed_map

    def _places_relaxed(self) -> "MapRoadmap":
        """The same map with the clearance band still blocked (exact, as this one) and the
        avoided regions unblocked at cost 1, grid A*: where the regions fail on their own."""
        if self._places_map is None:
            from dataclasses import replace

            from igprm.dropin.constraints import band_working
            from igprm.dropin.places import blocked_grid

            bound = self.constraints
            assert bound is not None and bound.band is not None and self.places is not None
            loaded = self.loaded_grid
            plain = resample_grid(loaded, self.resampling)
            working = Grid(band_working(bound.band, loaded.occupancy, self.resampling, plain.occupancy),
                           plain.resolution, plain.origin, layers=dict(plain.layers))
            cost = self.cost  # the composed cost: 1 in the avoided regions
            if cost is None:
                from igprm.resample import cost_to_working

                cost = cost_to_working(self.places.avoid_mask().astype(np.float32), self.resampling)
            self._places_map = MapRoadmap(
                grid=blocked_grid(loaded, bound.band), resampling=self.resampling, cost=cost, roadmap=None,
                planner="astar", map_hash=self.map_hash, instruction=self.instruction, model_name=self.model_name,
                model_hash=self.model_hash, cost_source=self.cost_source, default_pixels=self.default_pixels,
                seed=self.seed, timings=self.timings, working=working, interpretation=self.interpretation,
                refine=self.refine, places=penalised(self.places), regions=self.regions, base_grid=loaded,
                notes=self.notes, constraints=replace(bound, exempt=loaded.occupancy, exact=True))
        return self._places_map

    @property
    def loaded_grid(self) -> Grid:
        """The map as loaded (without blocked regions)."""
        return self.base_grid if self.base_grid is not None else self.grid

    def _failure(self, s: np.ndarray, g: np.ndarray, coords: str, message: str,
                 plan: PlanResult | None = None) -> MapPlanResult:
        plan = plan or PlanResult.failure(self.planner, message)
        logger.info("no path: %s", message)
        return MapPlanResult(False, message, np.zeros((0, 2)), np.zeros((0, 2)), math.inf, math.inf,
                             s, g, coords, plan, self, 0, dict(self.timings), self.interpretation)

    def _leg(self, s: np.ndarray, g: np.ndarray, coords: str) -> MapPlanResult:
        """One path between two checked original pixel points of :attr:`grid`."""
        join_s = self._join(s)
        join_g = self._join(g)
        for name, join in (("start", join_s), ("goal", join_g)):
            if join is None:
                return self._failure(s, g, coords, f"no path: the {name} lies in free space that the working map "
                                                   f"({self.working.resolution:g} m/px) closes off within "
                                                   f"{MAX_JOIN_RADIUS} working px")
        (a_s, pre), (a_g, post) = join_s, join_g  # type: ignore[misc]
        plan = self._plan_working(a_s, a_g)
        if self._exempt() is not None:
            return self._kept_leg(s, g, coords, plan, pre, post)
        if not plan.success:
            return self._failure(s, g, coords, plan.message, plan)
        middle = self.resampling.to_original(plan.path)
        path = dedupe_path(np.concatenate([pre[:-1], middle, post[::-1][1:]]))
        path[0], path[-1] = s, g
        path, repaired = self._verify(path)
        if path is None:
            return self._failure(s, g, coords, f"no path: a segment collides with the original map after "
                                               f"resampling and grid A* could not repair it ({repaired} repaired)",
                                 plan)
        cost_orig = self.cost_map() if self.planner != "prm" else None
        if self.refine:
            path = self._refined(path, cost_orig)
        return self._success(path, s, g, coords, plan, repaired)

    def _kept_leg(self, s: np.ndarray, g: np.ndarray, coords: str, plan: PlanResult, pre: np.ndarray,
                  post: np.ndarray) -> MapPlanResult:
        """A leg on a map whose clearance band or margin-dilated regions are blocked by the
        kept-cell rule (:func:`~igprm.dropin.constraints.planning_block`): the working plan's
        vertices moved onto kept cells (:func:`~igprm.dropin.constraints.snap_free`) and
        checked on the original map; where that fails (the working map's cells mix kept and
        blocked cells), the least-cost grid path on the original map as blocked. The end stretches
        (``pre``, ``post``: from a start or goal inside the band to the nearest kept cell)
        are added after the checks and the refinement."""
        path, repaired, exact = None, 0, None
        if plan.success and self.roadmap is not None and plan.planner != "astar":
            plan = self._cheaper_on_grid(plan)
        if plan.success:
            core = snap_free(self.resampling.to_original(plan.path), self.grid.occupancy, self.resampling.down)
            core[0], core[-1] = pre[-1], post[-1]
            path, repaired = self._verify(dedupe_path(core))
        cost_orig = self.cost_map() if self.planner != "prm" else None
        if path is None:
            exact = self._kept_grid(pre[-1], post[-1], cost_orig)
            if exact is None:
                return self._failure(s, g, coords, plan.message if not plan.success else
                                     "no path: the kept space does not join start and goal on the original map", plan)
            path, repaired, plan = exact.path, 0, exact
        if self.refine:
            path = self._refined(path, cost_orig)
        path = dedupe_path(np.concatenate([pre[:-1], path, post[::-1][1:]]))
        path[0], path[-1] = s, g
        out = self._success(path, s, g, coords, plan, repaired)
        if exact is not None and self.roadmap is not None:
            out.message = out.message.replace("joined along the working grid", "joined along the original map's grid")
        return out

    def _cheaper_on_grid(self, plan: PlanResult) -> PlanResult:
        """The roadmap's plan, or the working map's least-cost grid path between its ends
        where that is cheaper: the space left beside a band or a dilated region has gaps a
        working pixel or two wide, which roadmap edges rarely pass (docs/dropin.md)."""
        policy = "igprm" if self.planner == "igprm" and self.cost is not None else "prm"
        grid = window_search(self.working.occupancy, self.cost if policy == "igprm" else None, plan.path[0],
                             plan.path[-1], policy=policy)
        if grid.success and grid.cost < plan.cost * (1.0 - 1e-6):
            return PlanResult(True, grid.path, grid.length, grid.cost, plan.planner, plan.nodes, plan.edges,
                              plan.timings, plan.message + "; a grid path on the working map was cheaper")
        return plan

    def _kept_grid(self, a: np.ndarray, b: np.ndarray, cost: np.ndarray | None) -> PlanResult | None:
        """The least-cost 8-connected grid path between two kept original points on the
        original map with the band blocked (:func:`~igprm.planning.astar.window_search`),
        or None when they lie in different parts of it."""
        if self._kept_labels is None:
            self._kept_labels = label4(self.grid.free)[0]
        la = self._kept_labels[int(a[1]), int(a[0])]
        if la == 0 or la != self._kept_labels[int(b[1]), int(b[0])]:
            return None
        found = window_search(self.grid.occupancy, cost, a, b, policy="igprm" if cost is not None else "prm")
        return found if found.success else None

    def _exempt(self) -> np.ndarray | None:
        """The occupancy end-point joins may cross when the clearance band is blocked (None:
        :attr:`grid`'s own)."""
        bound = self.constraints
        return bound.exempt if bound is not None and bound.exact else None

    def _edge_rule(self, cost_orig: np.ndarray | None) -> Any:
        """edge_weights' rule on the original-resolution cost map, prepared once per map (the
        refiner shares it), or None without a cost map."""
        if cost_orig is None:
            return None
        if self._orig_edge is None:
            self._orig_edge = edge_cost(cost_orig, floor=DEFAULT_FLOOR, quick=False)
        return self._orig_edge

    def _refined(self, path: np.ndarray, cost_orig: np.ndarray | None) -> np.ndarray:
        """``path`` shortcut and smoothed on the original map under the same cost rule
        (:class:`igprm.planning.smoothing.PathRefiner`, prepared once per map)."""
        if self._refiner is None:
            from igprm.planning.smoothing import PathRefiner

            self._refiner = PathRefiner(self.grid.occupancy, cost_orig, floor=DEFAULT_FLOOR,
                                        edge_rule=self._edge_rule(cost_orig))
        return self._refiner.refine(path, smooth=True)

    def _success(self, path: np.ndarray, s: np.ndarray, g: np.ndarray, coords: str, plan: PlanResult,
                 repaired: int) -> MapPlanResult:
        world = self.loaded_grid.pixel_to_world(path)
        seg = np.diff(world, axis=0)
        length = float(np.hypot(seg[:, 0], seg[:, 1]).sum())
        cost_orig = self.cost_map() if self.planner != "prm" else None
        if cost_orig is None:
            cost = length
        else:
            cost = float(self._edge_rule(cost_orig).weights(path[:-1], path[1:]).sum()) * self.grid.resolution
        msg = f"path found: {len(path)} points, {length:.2f} m"
        if self.roadmap is not None and plan.planner == "astar":
            msg += f", joined along the working grid (the {self.roadmap.n_nodes}-node roadmap did not join them)"
        if repaired:
            msg += f", {repaired} segment(s) re-planned on the original map"
        return MapPlanResult(True, msg, world, path, length, cost, s, g, coords, plan, self, repaired,
                             dict(self.timings), self.interpretation)

    # ----------------------------------------------------------------- places
    def _query_places(self, s: np.ndarray, g: np.ndarray, coords: str) -> MapPlanResult:
        """Plan through the via regions and around the avoided ones (:mod:`igprm.dropin.places`)."""
        layout_ = self.places
        assert layout_ is not None
        if layout_.mode == "impassable":
            inside = [name for name, p in (("start", s), ("goal", g)) if not check_not_inside(layout_, p)]
            bound = self.constraints
            band_first = bound is not None and bound.band is not None and bound.hard
            if not inside:
                result = self._through(self, s, g, coords)
                if result.success or band_first:  # the clearance is relaxed first (:meth:`_answer`)
                    return result
                why = result.message
            else:
                why = f"the {' and the '.join(inside)} lie{'s' if len(inside) == 1 else ''} in an avoided region"
            fallback = self._penalised()
            result = self._through(fallback, s, g, coords)
            result.notes.append(f"the avoided regions could not be made impassable ({why}); "
                                "they were strongly penalised instead")
            return result
        return self._through(self, s, g, coords)

    def _penalised(self) -> "MapRoadmap":
        """The same map without blocked regions, the avoided cells at cost 1, grid A*."""
        if self._fallback is None:
            from igprm.resample import cost_to_working

            assert self.places is not None
            loaded = self.loaded_grid
            avoid = self.places.avoid_mask()
            working = resample_grid(loaded, self.resampling)
            base = self.cost if self.cost is not None else np.zeros(working.shape, dtype=np.float32)
            cost = np.maximum(base, cost_to_working(avoid.astype(np.float32), self.resampling))
            self._fallback = MapRoadmap(grid=loaded, resampling=self.resampling, cost=cost, roadmap=None,
                                        planner="astar", map_hash=self.map_hash, instruction=self.instruction,
                                        model_name=self.model_name, model_hash=self.model_hash,
                                        cost_source=self.cost_source, default_pixels=self.default_pixels,
                                        seed=self.seed, timings=self.timings, working=working,
                                        interpretation=self.interpretation, refine=self.refine,
                                        places=penalised(self.places), notes=self.notes)
        return self._fallback

    def _through(self, planner: "MapRoadmap", s: np.ndarray, g: np.ndarray, coords: str) -> MapPlanResult:
        """Legs start -> via points (cheapest or said order) -> goal on ``planner``, joined."""
        layout_ = planner.places
        assert layout_ is not None
        stops = {"start": s, "goal": g, **layout_.via_points}
        legs: dict[tuple[str, str], MapPlanResult] = {}

        def leg(a: str, b: str) -> MapPlanResult:
            if (a, b) not in legs:
                legs[(a, b)] = planner._leg(stops[a], stops[b], coords)
            return legs[(a, b)]

        order = order_via(layout_.request.via, layout_.request.ordered,
                          lambda a, b: leg(a, b).cost if leg(a, b).success else math.inf)
        names = ("start", *order, "goal")
        pieces = []
        repaired = 0
        for a, b in zip(names[:-1], names[1:]):
            r = leg(a, b)
            if not r.success:
                place = b if b != "goal" else a
                what = (f"the via region {place!r} cannot be reached" if place in layout_.via_points
                        else "start and goal are not connected")
                out = planner._failure(s, g, coords, f"no path: {what} ({r.message})", r.plan)
                out.places = summary(layout_, None)
                return out
            pieces.append(r.path_pixels if not pieces else r.path_pixels[1:])
            repaired += r.repaired
        path = dedupe_path(np.concatenate(pieces))
        last = legs[(names[-2], names[-1])]
        out = planner._success(path, s, g, coords, last.plan, repaired)
        out.places = summary(layout_, path)
        if order and not layout_.request.ordered and len(order) > 1:
            out.message += f", via {' then '.join(order)} (the cheapest order)"
        elif order:
            out.message += f", via {' then '.join(order)}"
        return out

    def _join(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """(anchor working point, original-pixel polyline from ``p`` to the anchor), or None."""
        w = self.resampling.to_working(p)
        exempt = self._exempt()
        if exempt is None and point_free(self.working.occupancy, w):
            return w, p[None].copy()
        if exempt is not None:
            joined = self._join_kept(p, w, exempt)
            if joined is not None:
                return joined
        down = self.resampling.down
        radius = 4 * down + 2
        while True:
            found = grid_join(self.grid.occupancy if exempt is None else exempt, self.working.occupancy,
                              self.resampling.down,
                              self.resampling.up, p, radius)
            if found is not None:
                cells, anchor_cell = found
                anchor = np.array([anchor_cell[1] + 0.5, anchor_cell[0] + 0.5])
                line = np.concatenate([p[None], cells[:, ::-1] + 0.5, self.resampling.to_original(anchor)[None]])
                return anchor, dedupe_path(line)
            if radius >= MAX_JOIN_RADIUS * down:
                return None
            radius = min(2 * radius, MAX_JOIN_RADIUS * down)

    def _join_kept(self, p: np.ndarray, w: np.ndarray, exempt: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """With the clearance band blocked: ``p`` itself when its cell keeps the clearance
        and its working cell is free, else the shortest 8-connected path over ``exempt``'s
        free cells to the nearest cell that keeps it (whose working cell is free; None when
        there is none within :data:`MAX_JOIN_RADIUS` working px)."""
        r, c = int(p[1]), int(p[0])
        if not self.grid.occupancy[r, c] and point_free(self.working.occupancy, w):
            return w, p[None].copy()
        limit = MAX_JOIN_RADIUS * self.resampling.down
        radius = 4 * self.resampling.down + 2
        while True:
            found = grid_join(exempt, self.grid.occupancy, 1, 1, p, radius)
            if found is not None:
                cells, (er, ec) = found
                end = np.array([ec + 0.5, er + 0.5])
                anchor = self.resampling.to_working(end)
                if not point_free(self.working.occupancy, anchor):
                    return None
                return anchor, dedupe_path(np.concatenate([p[None], cells[:, ::-1] + 0.5]))
            if radius >= limit:
                return None
            radius = min(2 * radius, limit)

    def _plan_working(self, a: np.ndarray, b: np.ndarray) -> PlanResult:
        """Roadmap query on the working map; when the roadmap leaves two points of one free
        region unconnected, a grid search on the working map (grid A*'s graph and cost rule,
        :func:`~igprm.planning.astar.window_search`: the start-goal box widened until they
        connect) answers instead; points of two free regions fail at once."""
        if self.roadmap is None:
            return astar(self.working.occupancy, self.cost, a, b)
        plan = self.roadmap.query(a, b)
        if plan.success:
            return plan
        if self._labels is None:
            self._labels = label4(self.working.free)[0]  # 4-connected = 8 without corner cutting
        la, lb = self._labels[int(a[1]), int(a[0])], self._labels[int(b[1]), int(b[0])]
        if la != lb:
            return PlanResult.failure(
                self.planner, f"no path: start and goal are not connected on the working map "
                              f"({self.working.resolution:g} m/px; passages narrower than a working pixel "
                              "are closed, a smaller scale keeps more of them)", plan.nodes, plan.edges)
        policy = "igprm" if self.planner == "igprm" else "prm"
        logger.info("the roadmap left start and goal unconnected; joining them along the working grid")
        joined = self._grid_joined(a, b, self.cost if policy == "igprm" else None)
        if joined is not None:
            return joined
        return window_search(self.working.occupancy, self.cost if policy == "igprm" else None, a, b, policy=policy)

    def _grid_joined(self, a: np.ndarray, b: np.ndarray, cost: np.ndarray | None) -> PlanResult | None:
        """Start and goal that the roadmap leaves unconnected, joined along the working grid:
        for each end in turn, the least-cost grid path (grid A*'s graph and cost rule) in a
        window around it to a roadmap node that the other end reaches, chosen by the
        roadmap cost from the other end plus the grid cost; the cheaper of the two. The
        window (half-width :data:`JOIN_WINDOW` working px) doubles until one is found (at
        last the whole map); None when none is."""
        from scipy.sparse.csgraph import dijkstra

        from igprm.planning.astar import window_graph

        rm = self.roadmap
        assert rm is not None
        occ = self.working.occupancy
        h, w = occ.shape
        base = float(cost.min()) if cost is not None else 0.0
        nr, nc = rm.points[:, 1].astype(np.intp), rm.points[:, 0].astype(np.intp)
        reached = [rm.reach(a), rm.reach(b)]
        radius = JOIN_WINDOW
        while True:
            best = None
            for (far, near), (dist_far, path_far) in zip(((a, b), (b, a)), reached):
                r, c = int(near[1]), int(near[0])
                win = (max(0, r - radius), min(h, r + radius + 1), max(0, c - radius), min(w, c + radius + 1))
                ww = win[3] - win[2]
                idx = np.flatnonzero((nr >= win[0]) & (nr < win[1]) & (nc >= win[2]) & (nc < win[3])
                                     & np.isfinite(dist_far))
                if len(idx) == 0:
                    continue
                src = (r - win[0]) * ww + c - win[2]
                d, pred = dijkstra(window_graph(occ, cost, base, rm.floor, win), directed=False, indices=src,
                                   return_predecessors=True)
                local = (nr[idx] - win[0]) * ww + nc[idx] - win[2]
                total = dist_far[idx] + d[local]
                k = int(np.argmin(total))
                if np.isfinite(total[k]) and (best is None or total[k] < best[0]):
                    chain = [int(local[k])]
                    while chain[-1] != src:
                        chain.append(int(pred[chain[-1]]))
                    rows, cols = np.divmod(np.asarray(chain), ww)
                    grid = np.stack([cols + win[2] + 0.5, rows + win[0] + 0.5], axis=1)
                    path = dedupe_path(np.concatenate([path_far(int(idx[k])), grid, near[None]]))
                    ok, wt = rm._check_and_weigh(path[:-1], path[1:])
                    if ok.all():
                        best = (float(total[k]), path if far is a else path[::-1].copy(), float(wt.sum()))
            if best is not None:
                path = best[1]
                seg = np.diff(path, axis=0)
                length = float(np.hypot(seg[:, 0], seg[:, 1]).sum())
                return PlanResult(True, path, length, best[2], "astar", rm.n_nodes, rm.n_edges, {},
                                  f"path found: roadmap and working grid, length {length:.1f} px")
            if radius >= max(h, w):
                return None
            radius *= 2

    def _verify(self, path: np.ndarray) -> tuple[np.ndarray | None, int]:
        """Check each segment on the original map; re-plan colliding ones with grid A*."""
        maps = self._maps()
        ok = segments_free_fast(maps, path[:-1], path[1:])
        if ok.all():
            return path, 0
        pieces = [path[:1]]
        repaired = 0
        cost = self.cost_map() if self.planner != "prm" else None
        for i in range(len(path) - 1):
            if ok[i]:
                pieces.append(path[i + 1:i + 2])
                continue
            piece = repair_segment(self.grid.occupancy, cost, path[i], path[i + 1], 4 * self.resampling.down + 4)
            if piece is None:
                return None, repaired
            repaired += 1
            pieces.append(piece[1:])
        fixed = np.concatenate(pieces)
        if not segments_free_fast(maps, fixed[:-1], fixed[1:]).all():
            return None, repaired
        logger.info("re-planned %d segment(s) on the original map", repaired)
        return fixed, repaired

