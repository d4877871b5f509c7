"""Preparing a map for queries (:func:`build_map_roadmap`) and one-call planning
(:func:`plan_on_map`).

Steps: load the map (refusing maps above :func:`~igprm.dropin.inputs.max_map_pixels`);
resample it to the model's working pixel scale (:mod:`igprm.resample`); predict the cost
map over the whole working map (tiled where large), or take the given cost map, or the
expert rule of the reading (``cost_source="expert"``); compose named places; build the
roadmap on the working map, sized by free area. Predictions and roadmaps are kept per
process by what they are computed from (:mod:`igprm.costs.memo`, :func:`kept_roadmap`).
"""

from __future__ import annotations

import logging
import os
import time
from dataclasses import replace
from typing import Any, Mapping

import numpy as np

from igprm.costmap import check_cost_map
from igprm.dropin.inputs import check_map_size, default_pixels, load_planning_map, map_point
from igprm.dropin.layers import with_layers
from igprm.dropin.options import PlanOptions
from igprm.costs.network import ModelRef
from igprm.costs.places import PlaceRequest
from igprm.costs.request import Request
from igprm.dropin.constraints import (
    KEPT_NODE_DENSITY,
    Constraints,
    constraint_layout,
    planning_block,
    zone_cost,
)
from igprm.dropin.places import blocked_grid, layout
from igprm.dropin.prepared import MapRoadmap
from igprm.dropin.result import MapPlanResult
from igprm.errors import IgprmError, MapError, ParameterError
from igprm.grid import Grid
from igprm.model.resolve import model_identity, resolve_model
from igprm.kept import KeptStore, content_key
from igprm.planning.roadmap import Roadmap, build_roadmap, check_policy, derive_roadmap
from igprm.regions import as_regions
from igprm.resample import (
    choose_resampling,
    cost_to_working,
    node_count,
    resample_grid,
)

logger = logging.getLogger(__name__)


#: Bytes of roadmaps kept per process (a Willow roadmap with its cost map is about 3 MB).
ROADMAP_BYTES = 128 * 2**20
_roadmaps: KeptStore[Roadmap] = KeptStore(
    ROADMAP_BYTES, lambda rm: rm.points.nbytes + rm.edges.nbytes + rm.weights.nbytes + rm.occupancy.nbytes
    + (rm.cost.nbytes if rm.cost is not None else 0))


def kept_roadmap(occupancy: np.ndarray, cost: np.ndarray | None, *, nodes: int, policy: str, seed: Any,
                 k: int | None) -> Roadmap:
    """:func:`~igprm.planning.roadmap.build_roadmap` of the working ``occupancy`` and
    ``cost``, kept per process by everything it is built from (:mod:`igprm.kept`): the same
    reading in other words on the same map gets the same roadmap without building it
    again (roadmaps are not changed by queries, so one may serve several prepared maps). A
    seed given as a numpy Generator is not kept (its state is part of the input)."""
    if isinstance(seed, np.random.Generator):
        return build_roadmap(occupancy, cost, nodes=nodes, policy=policy, seed=seed, k=k)
    key = content_key("roadmap", np.asarray(occupancy, dtype=bool), None if cost is None else np.asarray(cost),
                      nodes, policy, seed, k)
    return _roadmaps.get_or_compute(
        key, lambda: build_roadmap(occupancy, cost, nodes=nodes, policy=policy, seed=seed, k=k))


def kept_derived(base: Roadmap, occupancy: np.ndarray, cost: np.ndarray) -> Roadmap:
    """:func:`~igprm.planning.roadmap.derive_roadmap` of ``base`` onto the working
    ``occupancy`` and ``cost``, kept like :func:`kept_roadmap`."""
    key = content_key("derived", base.points, base.edges, base.weights, np.asarray(occupancy, dtype=bool),
                      np.asarray(cost))
    return _roadmaps.get_or_compute(key, lambda: derive_roadmap(base, occupancy, cost))


def forget_roadmaps() -> None:
    """Drop every kept roadmap (benchmarks of the cold path; tests)."""
    _roadmaps.clear()


def _check_request(instruction: Any, cost: Any, options: PlanOptions) -> None:
    """Refuse contradictory or incomplete requests before any work is done."""
    if instruction is not None and cost is not None:
        raise ParameterError("give an instruction or a cost map, not both")
    if options.cost_source == "expert" and instruction is None:
        raise ParameterError("cost source 'expert' needs an instruction: the expert rule follows its reading")
    if options.planner != "prm" and instruction is None and cost is None:
        raise ParameterError(f"planner {options.planner!r} needs an instruction (with a model) or a cost map; "
                             "use planner 'prm' for the plain shortest roadmap path")


def build_map_roadmap(map_path_or_grid: Any, instruction: str | None = None, *, model: ModelRef = None,
                      cost: Any = None, regions: Any = None, layers: Mapping[str, Any] | None = None,
                      options: PlanOptions | None = None, **overrides: Any) -> MapRoadmap:
    """Prepare a map for queries: load, resample, cost map, places, roadmap (module docstring).

    Args:
        map_path_or_grid: map_server YAML, bare occupancy image, ``.npy`` file, a
            :class:`Grid` or a bool (H, W) array.
        instruction: the sentence the path should honour; its cost map comes from ``model``
            (or from the expert rule of its reading with ``cost_source="expert"``).
        model: bundled model name, ``.pt`` checkpoint path, or a CostModel (used only with
            an instruction); None: :data:`igprm.model.resolve.DEFAULT_MAP_MODEL`.
        cost: instead of an instruction, a cost map (float (H, W) in [0, 1] at the original
            resolution, or a file :func:`igprm.mapio.load_cost_map` reads).
        regions: named places (a regions file, or :class:`igprm.regions.Regions`) the
            sentence may name ("stay out of the kitchen", "go through the lobby").
        layers: extra map layers, name -> float (H, W) array or file
            (:mod:`igprm.dropin.layers`; ``step_height``).
        options: a :class:`PlanOptions`; ``overrides`` replace single fields of it
            (``nodes=500, seed=3``).

    Raises:
        MapError, CostMapError, ModelError, InstructionError, RegionError, ParameterError:
            bad input (an unknown place names the known ones).
        NotUnderstoodError, AmbiguousInstructionError (both RefusedInstructionError): the
            instruction was refused (unless ``force``). A refusal by the gate carries the
            sentence's reading as ``exc.reading``.
    """
    opts = PlanOptions.make(options, **overrides)
    t = time.perf_counter()
    _check_request(instruction, cost, opts)
    grid, kind, label = load_planning_map(map_path_or_grid, strict=opts.strict_map)
    return prepare(grid, kind, label, instruction, model=model, cost=cost, regions=regions, layers=layers,
                   options=opts, load_ms=(time.perf_counter() - t) * 1e3)


def cost_source_for(instruction: str | None, model: ModelRef, cost: Any, grid: Grid, options: PlanOptions
                    ) -> tuple[Any, str | None, str | None]:
    """(:class:`~igprm.costs.CostSource`, model name, model fingerprint) of a request: the
    given cost map, the expert rule of the reading (``cost_source="expert"``), or the
    learned model (resolved by :func:`igprm.model.resolve.resolve_model`) conditioned as
    ``options.conditioning`` says."""
    from igprm.costs import ExpertCost, GivenCost, LearnedCost

    if cost is not None:
        from igprm.mapio import load_cost_map

        if isinstance(cost, (str, os.PathLike)):
            return GivenCost(load_cost_map(cost, grid.shape)), None, None
        return GivenCost(check_cost_map(cost, grid.shape)), None, None
    if instruction is None:
        return None, None, None
    if options.cost_source == "expert":
        return ExpertCost(), None, None
    cost_model, name = resolve_model(model)
    return (LearnedCost(cost_model, options.conditioning, tile=options.tile, margin=options.margin,
                        progress=options.progress), name, model_identity(cost_model))


def prepare(grid: Grid, kind: str, label: str, instruction: str | None, *, model: ModelRef, cost: Any,
            options: PlanOptions, regions: Any = None, layers: Mapping[str, Any] | None = None,
            load_ms: float = 0.0) -> MapRoadmap:
    """:func:`build_map_roadmap` on a loaded map (request checked by the caller).

    The sentence is read once (:func:`igprm.costs.make_request`, with the regions' place
    names); the cost source's gate, its cost map and the reported interpretation all use
    that one reading.
    """
    from igprm.costs import make_request
    from igprm.mapio import map_hash

    opts = options
    t = time.perf_counter()
    grid = with_layers(grid, layers)
    place_set = as_regions(regions, grid)
    source, model_name, model_hash = cost_source_for(instruction, model, cost, grid, opts)
    timings = {"load_ms": load_ms + (time.perf_counter() - t) * 1e3}

    request = None
    if isinstance(instruction, Request):  # read already (a caller's own Reading): used as it is
        request = replace(instruction, regions=place_set, layers=tuple(sorted(grid.layers)),
                          force=opts.force or instruction.force)
    elif instruction is not None:
        t = time.perf_counter()
        request = make_request(instruction, regions=place_set, layers=grid.layers, force=opts.force,
                               max_speed=opts.max_speed)
        timings["read_ms"] = (time.perf_counter() - t) * 1e3
    verdict = None
    if source is not None:
        t = time.perf_counter()
        try:
            verdict = source.gate(request)
        except IgprmError as exc:  # refused: the reading made for it travels with the error
            exc.reading = request.reading if request is not None else None  # type: ignore[attr-defined]
            raise
        timings["relevance_ms"] = (time.perf_counter() - t) * 1e3
    places = verdict.places if verdict is not None else PlaceRequest()
    said = Constraints.of(request.reading, place_set) if request is not None else None
    if said is not None and said.empty:
        said = None
    if said is not None and set(said.margins) - set(places.avoid):  # a place with a margin is avoided
        places = replace(places, avoid=places.avoid + tuple(n for n in said.margins if n not in places.avoid))
    scale = opts.scale if opts.scale is not None else (source.scale if request is not None else None)

    t = time.perf_counter()
    rs = choose_resampling(grid.resolution, scale)
    check_map_size(rs.working_shape(grid.shape), f"{label} at the working scale")
    working = resample_grid(grid, rs)
    timings["resample_ms"] = (time.perf_counter() - t) * 1e3
    work_cost = None
    if source is not None:
        t = time.perf_counter()
        work_cost = source.cost(working, request, rs)
        timings["predict_ms"] = (time.perf_counter() - t) * 1e3
    predicted = work_cost                              # before places and zones
    interpretation = None
    if request is not None:
        t = time.perf_counter()
        interpretation = source.interpretation(request, verdict)
        timings["interpret_ms"] = (time.perf_counter() - t) * 1e3

    t = time.perf_counter()
    layout_ = layout(places, place_set, grid, said.margins if said else None) if not places.empty else None
    plan_grid, plan_working = grid, working
    avoid = layout_.avoid_mask() if layout_ is not None else None
    bound = constraint_layout(said, grid, place_set, avoid) if said is not None else None
    if avoid is not None:
        avoid_w = cost_to_working(avoid.astype(np.float32), rs)
        if work_cost is not None:
            work_cost = np.maximum(work_cost, avoid_w)  # composed cost: 1 in avoided regions
    if bound is not None:
        extra = zone_cost(bound, grid.layers)  # careful zones: the careful rule inside the place
        if extra is not None:
            extra_w = cost_to_working(extra, rs)
            work_cost = extra_w if work_cost is None else np.maximum(work_cost, extra_w)
    block, working_block = planning_block(bound, avoid, grid, working.occupancy, rs)
    if block is not None:
        plan_grid = blocked_grid(grid, block)
        plan_working = Grid(working_block, working.resolution, working.origin, layers=dict(working.layers))
    timings["places_ms"] = (time.perf_counter() - t) * 1e3

    t = time.perf_counter()
    free = int(plan_working.free.sum())
    if free == 0:
        raise MapError(f"{label} has no free cell at the working scale {working.resolution:g} m/px")
    # around a band or a dilated region (clearance, margins): narrow passages, denser (docs/dropin.md)
    denser = opts.density is None and bound is not None and bound.exact
    density = KEPT_NODE_DENSITY if denser else opts.density
    n = node_count(free, density, resolution=plan_working.resolution) if opts.nodes is None else opts.nodes
    roadmap = None
    if opts.planner != "astar":
        policy = check_policy(opts.planner)
        local = plan_working is not working or work_cost is not predicted   # places blocked, zones costlier
        if policy == "igprm" and predicted is not None and local and not denser:
            # The reading's own roadmap, carried over to the places and zones (docs/dropin.md).
            n_map = node_count(int(working.free.sum()), density, resolution=working.resolution) \
                if opts.nodes is None else opts.nodes
            base = kept_roadmap(working.occupancy, predicted, nodes=n_map, policy=policy, seed=opts.seed, k=opts.k)
            roadmap = kept_derived(base, plan_working.occupancy, work_cost)
            n = roadmap.n_nodes
        else:
            roadmap = kept_roadmap(plan_working.occupancy, work_cost if policy == "igprm" else None, nodes=n,
                                   policy=policy, seed=opts.seed, k=opts.k)
    timings["build_ms"] = (time.perf_counter() - t) * 1e3
    logger.info("%s: %dx%d px at %g m/px -> working %dx%d at %g m/px, %s", label, grid.width, grid.height,
                grid.resolution, working.width, working.height, working.resolution,
                f"{n} nodes" if roadmap is not None else "grid A*")
    return MapRoadmap(grid=plan_grid, resampling=rs, cost=work_cost, roadmap=roadmap, planner=opts.planner,
                      map_hash=map_hash(grid), instruction=request.text if request is not None else None,
                      model_name=model_name, model_hash=model_hash,
                      cost_source=source.name if source is not None else None, default_pixels=default_pixels(kind),
                      seed=opts.seed, nodes=int(n) if roadmap is not None else 0, timings=timings,
                      working=plan_working, interpretation=interpretation, places=layout_, regions=place_set,
                      base_grid=grid if plan_grid is not grid else None, refine=opts.refine,
                      notes=list(verdict.notes) if verdict is not None else [], constraints=bound)


def plan_on_map(map_path_or_grid: Any, start: Any, goal: Any, instruction: str | None = None, *,
                model: ModelRef = None, cost: Any = None, pixels: bool | None = None, regions: Any = None,
                layers: Mapping[str, Any] | None = None, options: PlanOptions | None = None,
                **overrides: Any) -> MapPlanResult:
    """Plan one path on a map: :func:`build_map_roadmap` then :meth:`MapRoadmap.query`.

    ``start``, ``goal``: (x, y) in world metres, or original-map pixels with
    ``pixels=True`` (None: world for YAML files and Grids, pixels for images and arrays).
    Returns a :class:`MapPlanResult`; ``success`` False (not an exception) when start and
    goal are valid but not connected (or a via region cannot be reached). Other arguments:
    see :func:`build_map_roadmap`.
    """
    t0 = time.perf_counter()
    opts = PlanOptions.make(options, **overrides)
    _check_request(instruction, cost, opts)
    grid, kind, label = load_planning_map(map_path_or_grid, strict=opts.strict_map)
    use_pixels = default_pixels(kind) if pixels is None else bool(pixels)
    map_point(grid, start, "start", pixels=use_pixels)  # fail fast, before the model and roadmap
    map_point(grid, goal, "goal", pixels=use_pixels)
    prepared = prepare(grid, kind, label, instruction, model=model, cost=cost, regions=regions, layers=layers,
                       options=opts, load_ms=(time.perf_counter() - t0) * 1e3)
    result = prepared.query(start, goal, pixels=use_pixels)
    result.timings["total_ms"] = (time.perf_counter() - t0) * 1e3
    return result
