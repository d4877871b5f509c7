"""Preparing a map for queries (:func:`build_map_roadmap`) and one-call planning
(:func:`plan_on_map`).

Steps: load the map (refusing maps above :func:`~igprm.dropin.inputs.max_map_pixels`);
resample it to the model's working pixel scale (:mod:`igprm.resample`); predict the cost
map over the whole working map (tiled where large), or take the given cost map, or the
expert rule of the reading (``cost_source="expert"``); compose named places; build the
roadmap on the working map, sized by free area.
"""

from __future__ import annotations

import logging
import os
import time
from typing import Any

from igprm.costmap import check_cost_map
from igprm.dropin.inputs import check_map_size, default_pixels, load_planning_map, map_point
from igprm.dropin.options import PlanOptions
from igprm.dropin.prepared import MapRoadmap
from igprm.dropin.result import MapPlanResult
from igprm.errors import MapError, ParameterError
from igprm.grid import Grid
from igprm.model.resolve import model_identity, resolve_model
from igprm.planning.roadmap import build_roadmap, check_policy
from igprm.resample import (
    choose_resampling,
    cost_to_working,
    model_scale,
    node_count,
    predict_cost,
    resample_grid,
)

logger = logging.getLogger(__name__)


def _check_request(instruction: Any, cost: Any, options: PlanOptions) -> None:
    """Refuse contradictory or incomplete requests before any work is done."""
    if instruction is not None and cost is not None:
        raise ParameterError("give an instruction or a cost map, not both")
    if options.planner != "prm" and instruction is None and cost is None:
        raise ParameterError(f"planner {options.planner!r} needs an instruction (with a model) or a cost map; "
                             "use planner 'prm' for the plain shortest roadmap path")


def build_map_roadmap(map_path_or_grid: Any, instruction: str | None = None, *, model: Any = None,
                      cost: Any = None, options: PlanOptions | None = None, **overrides: Any) -> MapRoadmap:
    """Prepare a map for queries: load, resample, cost map, roadmap (module docstring).

    Args:
        map_path_or_grid: map_server YAML, bare occupancy image, ``.npy`` file, a
            :class:`Grid` or a bool (H, W) array.
        instruction: the sentence the path should honour; its cost map comes from ``model``.
        model: bundled model name, ``.pt`` checkpoint path, or a CostModel (used only with
            an instruction); None: :data:`igprm.model.resolve.DEFAULT_MAP_MODEL`.
        cost: instead of an instruction, a cost map (float (H, W) in [0, 1] at the original
            resolution, or a file :func:`igprm.mapio.load_cost_map` reads).
        options: a :class:`PlanOptions`; ``overrides`` replace single fields of it
            (``nodes=500, seed=3``).

    Raises:
        MapError, CostMapError, ModelError, InstructionError, ParameterError: bad input.
        IrrelevantInstructionError, AmbiguousInstructionError (both InstructionError): the
            instruction was refused (unless ``force``).
    """
    opts = PlanOptions.make(options, **overrides)
    t = time.perf_counter()
    _check_request(instruction, cost, opts)
    grid, kind, label = load_planning_map(map_path_or_grid)
    return prepare(grid, kind, label, instruction, model=model, cost=cost, options=opts,
                   load_ms=(time.perf_counter() - t) * 1e3)


def prepare(grid: Grid, kind: str, label: str, instruction: str | None, *, model: Any, cost: Any,
            options: PlanOptions, load_ms: float = 0.0) -> MapRoadmap:
    """:func:`build_map_roadmap` on a loaded map (request checked by the caller)."""
    from igprm.mapio import load_cost_map, map_hash

    opts = options
    t = time.perf_counter()
    cost_orig = None
    if cost is not None:
        if isinstance(cost, (str, os.PathLike)):
            cost_orig = load_cost_map(cost, grid.shape)
        else:
            cost_orig = check_cost_map(cost, grid.shape)
    timings = {"load_ms": load_ms + (time.perf_counter() - t) * 1e3}

    cost_model, model_name, model_hash = None, None, None
    scale = opts.scale
    if instruction is not None:
        from igprm.embed import check_instruction

        instruction = check_instruction(instruction)
        t = time.perf_counter()
        cost_model, model_name = resolve_model(model)
        model_hash = model_identity(cost_model)
        timings["model_ms"] = (time.perf_counter() - t) * 1e3
        if scale is None:
            scale = model_scale(cost_model)
    relevance = None
    if cost_model is not None and hasattr(cost_model, "interpret"):
        from igprm.understanding.relevance import check_relevance

        t = time.perf_counter()
        relevance = check_relevance(instruction, cost_model, force=opts.force)  # refuses before any work
        timings["relevance_ms"] = (time.perf_counter() - t) * 1e3
    t = time.perf_counter()
    rs = choose_resampling(grid.resolution, scale)
    check_map_size(rs.working_shape(grid.shape), f"{label} at the working scale")
    working = resample_grid(grid, rs)
    work_cost = cost_to_working(cost_orig, rs) if cost_orig is not None else None
    timings["resample_ms"] = (time.perf_counter() - t) * 1e3
    if cost_model is not None:
        t = time.perf_counter()
        work_cost = predict_cost(cost_model, working, instruction, tile=opts.tile, margin=opts.margin,
                                 progress=opts.progress)
        timings["predict_ms"] = (time.perf_counter() - t) * 1e3
    interpretation = None
    if cost_model is not None and hasattr(cost_model, "interpret"):
        t = time.perf_counter()
        interpretation = cost_model.interpret(instruction).to_dict()
        timings["interpret_ms"] = (time.perf_counter() - t) * 1e3
        if relevance is not None:
            interpretation["relevance"] = relevance.summary()

    t = time.perf_counter()
    free = int(working.free.sum())
    if free == 0:
        raise MapError(f"{label} has no free cell at the working scale {working.resolution:g} m/px")
    n = node_count(free, opts.density) if opts.nodes is None else opts.nodes
    roadmap = None
    if opts.planner != "astar":
        policy = check_policy(opts.planner)
        roadmap = build_roadmap(working.occupancy, work_cost if policy == "igprm" else None, nodes=n,
                                policy=policy, seed=opts.seed, k=opts.k)
    timings["build_ms"] = (time.perf_counter() - t) * 1e3
    logger.info("%s: %dx%d px at %g m/px -> working %dx%d at %g m/px, %s", label, grid.width, grid.height,
                grid.resolution, working.width, working.height, working.resolution,
                f"{n} nodes" if roadmap is not None else "grid A*")
    source = "model" if cost_model is not None else ("cost map" if cost_orig is not None else None)
    return MapRoadmap(grid=grid, resampling=rs, cost=work_cost, roadmap=roadmap, planner=opts.planner,
                      map_hash=map_hash(grid), instruction=instruction, model_name=model_name,
                      model_hash=model_hash, cost_source=source, default_pixels=default_pixels(kind),
                      seed=opts.seed, nodes=int(n) if roadmap is not None else 0, timings=timings,
                      working=working, interpretation=interpretation)


def plan_on_map(map_path_or_grid: Any, start: Any, goal: Any, instruction: str | None = None, *,
                model: Any = None, cost: Any = None, pixels: bool | None = None,
                options: PlanOptions | None = None, **overrides: Any) -> MapPlanResult:
    """Plan one path on a map: :func:`build_map_roadmap` then :meth:`MapRoadmap.query`.

    ``start``, ``goal``: (x, y) in world metres, or original-map pixels with
    ``pixels=True`` (None: world for YAML files and Grids, pixels for images and arrays).
    Returns a :class:`MapPlanResult`; ``success`` False (not an exception) when start and
    goal are valid but not connected. Other arguments: see :func:`build_map_roadmap`.
    """
    t0 = time.perf_counter()
    opts = PlanOptions.make(options, **overrides)
    _check_request(instruction, cost, opts)
    grid, kind, label = load_planning_map(map_path_or_grid)
    use_pixels = default_pixels(kind) if pixels is None else bool(pixels)
    map_point(grid, start, "start", pixels=use_pixels)  # fail fast, before the model and roadmap
    map_point(grid, goal, "goal", pixels=use_pixels)
    prepared = prepare(grid, kind, label, instruction, model=model, cost=cost, options=opts,
                       load_ms=(time.perf_counter() - t0) * 1e3)
    result = prepared.query(start, goal, pixels=use_pixels)
    result.timings["total_ms"] = (time.perf_counter() - t0) * 1e3
    return result
