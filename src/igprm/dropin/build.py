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
from typing import Any, Mapping

import numpy as np

from igprm.costmap import check_cost_map
from igprm.dropin.inputs import check_map_size, default_pixels, load_planning_map, map_point
from igprm.dropin.layers import with_layers
from igprm.dropin.options import PlanOptions
from igprm.dropin.places import PlaceRequest, blocked_grid, layout, place_request
from igprm.dropin.prepared import MapRoadmap
from igprm.dropin.result import MapPlanResult
from igprm.errors import MapError, ParameterError
from igprm.grid import Grid
from igprm.model.anchored import condition
from igprm.model.resolve import model_identity, reads_fields, resolve_model
from igprm.planning.roadmap import build_roadmap, check_policy
from igprm.reading.fields import INTENT_READINGS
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
    if options.cost_source == "expert" and instruction is None:
        raise ParameterError("cost source 'expert' needs an instruction: the expert rule follows its reading")
    if options.planner != "prm" and instruction is None and cost is None:
        raise ParameterError(f"planner {options.planner!r} needs an instruction (with a model) or a cost map; "
                             "use planner 'prm' for the plain shortest roadmap path")


def build_map_roadmap(map_path_or_grid: Any, instruction: str | None = None, *, model: Any = None,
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
        IrrelevantInstructionError, AmbiguousInstructionError (both InstructionError): the
            instruction was refused (unless ``force``).
    """
    opts = PlanOptions.make(options, **overrides)
    t = time.perf_counter()
    _check_request(instruction, cost, opts)
    grid, kind, label = load_planning_map(map_path_or_grid, strict=opts.strict_map)
    return prepare(grid, kind, label, instruction, model=model, cost=cost, regions=regions, layers=layers,
                   options=opts, load_ms=(time.perf_counter() - t) * 1e3)


def _load_regions(regions: Any, grid: Grid) -> Any:
    """:class:`igprm.regions.Regions` from a file or object, checked to lie on ``grid``."""
    if regions is None:
        return None
    from igprm.regions import Regions, load_regions

    if isinstance(regions, (str, os.PathLike)):
        return load_regions(regions, grid)
    if isinstance(regions, Regions):
        return regions.check_on(grid)
    raise ParameterError(f"regions must be a regions file or igprm.regions.Regions, got {type(regions).__name__}")


#: A field read at least this confidently lets a paper model plan by the reading without the
#: embedding relevance check; weaker cues alone (a load noun: "tea", "the tray") are judged.
READ_CONFIDENCE = 0.85


def read_clearly(reading: Any) -> bool:
    """Whether the structured reading sets some field with confidence >= :data:`READ_CONFIDENCE`."""
    if reading is None:
        return False
    conf = getattr(reading, "confidence", {}) or {}
    return any(v is not None and conf.get(f, 0.0) >= READ_CONFIDENCE for f, v in reading.fields().items())


def _field_notes(reading: Any, grid: Grid) -> list[str]:
    """Plain sentences about reading fields the map cannot honour."""
    notes = []
    if getattr(reading, "robot", None) is not None and "step_height" not in grid.layers:
        notes.append(f"robot {reading.robot}: the map has no step_height layer, so the robot type "
                     "changes nothing (give --layer step_height=FILE)")
    return notes


def prepare(grid: Grid, kind: str, label: str, instruction: str | None, *, model: Any, cost: Any,
            options: PlanOptions, regions: Any = None, layers: Mapping[str, Any] | None = None,
            load_ms: float = 0.0) -> MapRoadmap:
    """:func:`build_map_roadmap` on a loaded map (request checked by the caller)."""
    from igprm.mapio import load_cost_map, map_hash

    opts = options
    t = time.perf_counter()
    grid = with_layers(grid, layers)
    cost_orig = None
    if cost is not None:
        if isinstance(cost, (str, os.PathLike)):
            cost_orig = load_cost_map(cost, grid.shape)
        else:
            cost_orig = check_cost_map(cost, grid.shape)
    place_set = _load_regions(regions, grid)
    timings = {"load_ms": load_ms + (time.perf_counter() - t) * 1e3}

    cost_model, model_name, model_hash = None, None, None
    scale = opts.scale
    reading, request, notes = None, PlaceRequest(), []
    if instruction is not None:
        from igprm.embed import check_instruction
        from igprm.reading import read

        instruction = check_instruction(instruction)
        t = time.perf_counter()
        reading = read(instruction, places=place_set.place_names() if place_set is not None else None)
        request = place_request(reading, place_set, instruction)
        notes = _field_notes(reading, grid)
        timings["read_ms"] = (time.perf_counter() - t) * 1e3
        t = time.perf_counter()
        cost_model, model_name = resolve_model(model)
        model_hash = model_identity(cost_model)
        cost_model = condition(cost_model, opts.conditioning)
        timings["model_ms"] = (time.perf_counter() - t) * 1e3
        if scale is None:
            scale = model_scale(cost_model)
    relevance = None
    if cost_model is not None:
        t = time.perf_counter()
        relevance = _check_sentence(instruction, reading, cost_model, request,
                                    opts.force or opts.cost_source == "expert")
        timings["relevance_ms"] = (time.perf_counter() - t) * 1e3
    t = time.perf_counter()
    rs = choose_resampling(grid.resolution, scale)
    check_map_size(rs.working_shape(grid.shape), f"{label} at the working scale")
    working = resample_grid(grid, rs)
    work_cost = cost_to_working(cost_orig, rs) if cost_orig is not None else None
    timings["resample_ms"] = (time.perf_counter() - t) * 1e3
    source = "cost map" if cost_orig is not None else None
    if cost_model is not None:
        t = time.perf_counter()
        if opts.cost_source == "expert":
            from igprm.envs.building import expert_cost_for_grid

            work_cost = expert_cost_for_grid(working, reading.fields())
            source = "expert"
        else:
            work_cost = predict_cost(cost_model, working, instruction, tile=opts.tile, margin=opts.margin,
                                     progress=opts.progress)
            source = "model"
        timings["predict_ms"] = (time.perf_counter() - t) * 1e3
    interpretation = None
    if cost_model is not None:
        t = time.perf_counter()
        interpretation = _interpretation(cost_model, instruction, reading, relevance)
        timings["interpret_ms"] = (time.perf_counter() - t) * 1e3

    t = time.perf_counter()
    layout_ = layout(request, place_set, grid) if not request.empty else None
    plan_grid, plan_working = grid, working
    if layout_ is not None and layout_.request.avoid:
        avoid = layout_.avoid_mask()
        avoid_w = cost_to_working(avoid.astype(np.float32), rs)
        if work_cost is not None:
            work_cost = np.maximum(work_cost, avoid_w)  # composed cost: 1 in avoided regions
        plan_grid = blocked_grid(grid, avoid)
        # the working map of the blocked map: the any-cell rule of resample_grid is the block max
        plan_working = Grid(working.occupancy | (avoid_w > 0), working.resolution, working.origin,
                            layers=dict(working.layers))
    timings["places_ms"] = (time.perf_counter() - t) * 1e3

    t = time.perf_counter()
    free = int(plan_working.free.sum())
    if free == 0:
        raise MapError(f"{label} has no free cell at the working scale {working.resolution:g} m/px")
    n = node_count(free, opts.density, resolution=plan_working.resolution) if opts.nodes is None else opts.nodes
    roadmap = None
    if opts.planner != "astar":
        policy = check_policy(opts.planner)
        roadmap = build_roadmap(plan_working.occupancy, work_cost if policy == "igprm" else None, nodes=n,
                                policy=policy, seed=opts.seed, k=opts.k)
    timings["build_ms"] = (time.perf_counter() - t) * 1e3
    logger.info("%s: %dx%d px at %g m/px -> working %dx%d at %g m/px, %s", label, grid.width, grid.height,
                grid.resolution, working.width, working.height, working.resolution,
                f"{n} nodes" if roadmap is not None else "grid A*")
    return MapRoadmap(grid=plan_grid, resampling=rs, cost=work_cost, roadmap=roadmap, planner=opts.planner,
                      map_hash=map_hash(grid), instruction=instruction, model_name=model_name,
                      model_hash=model_hash, cost_source=source, default_pixels=default_pixels(kind),
                      seed=opts.seed, nodes=int(n) if roadmap is not None else 0, timings=timings,
                      working=plan_working, interpretation=interpretation, places=layout_, regions=place_set,
                      base_grid=grid if plan_grid is not grid else None, refine=opts.refine, notes=notes)


def _check_sentence(text: str, reading: Any, model: Any, request: PlaceRequest, force: bool) -> Any:
    """Refuse a sentence the model cannot plan by, before any work (unless ``force``).

    Every model: a field said both ways ("take the narrow gaps, stay in wide corridors") is
    ambiguous. The paper's embedding-conditioned models also run their calibrated relevance
    check (:func:`igprm.understanding.relevance.check_relevance`) on sentences the structured
    reader finds no clear field in (:func:`read_clearly`) and that name no place: those are
    refused as unrelated unless the embedding space knows them. Returns the relevance verdict
    (None where none was run).
    """
    if reading is not None and reading.ambiguous and not force:
        from igprm.errors import AmbiguousInstructionError

        fields = ", ".join(reading.ambiguous)
        raise AmbiguousInstructionError(f"instruction {text!r} asks for opposite things in {fields}; "
                                        "say one (or plan anyway with --force / force=True)")
    if reads_fields(model) or not hasattr(model, "interpret") or not request.empty or read_clearly(reading):
        return None
    from igprm.understanding.relevance import check_relevance

    return check_relevance(text, model, force=force)


def _interpretation(model: Any, text: str, reading: Any, relevance: Any) -> dict[str, Any]:
    """What the model understood: the structured reading for every model; for the paper's
    models also the intent derived from it (:func:`igprm.understanding.ensemble.paper_intent`:
    the reading, the embedding readout deciding only unsaid fields; ``intent_source``
    says which), the embedding readout's own guess (``embedding_intent``) and what the
    network was conditioned on (``conditioning``)."""
    out: dict[str, Any]
    if hasattr(model, "interpret"):
        out = dict(model.interpret(text).to_dict())
    else:
        out = {"text": text}
    out["reading"] = reading.to_dict()
    env = getattr(model, "env", None)
    if not reads_fields(model) and env in INTENT_READINGS:
        from igprm.understanding.ensemble import paper_intent

        intent, probabilities, source = paper_intent(reading, env)
        if "intent" in out:
            out["embedding_intent"] = out["intent"]
        out["intent"], out["probabilities"], out["intent_source"] = intent, probabilities, source
        out["conditioning"] = getattr(model, "conditioning", "sentence")
    if relevance is not None:
        out["relevance"] = relevance.summary()
    return out


def plan_on_map(map_path_or_grid: Any, start: Any, goal: Any, instruction: str | None = None, *,
                model: Any = None, cost: Any = None, pixels: bool | None = None, regions: Any = None,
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
