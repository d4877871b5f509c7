"""``igprm bench bigmap``: the drop-in planner end to end on a real building map.

Map: the bundled Willow Garage map at 5 cm/px (``willow-full-0.05``, 1165 x 945 px), and the
same map at four other linear scales (default 0.5, 2, 3, 4: nearest-neighbour resized images at
the same 5 cm/px, i.e. buildings 0.25 to 16 times the area). Each scale runs in a fresh
Python process, so that its peak memory (``resource.getrusage`` max RSS, which counts
torch's allocations) and its cold start are its own:

* ``e2e_s``: from before ``import igprm.dropin`` to the written outputs (path YAML and
  Nav2 mask): imports, map load, model load (torch import included), instruction embedding
  (cold), resampling, prediction, roadmap build, query, collision check on the original
  map, writing. ``import_s`` is its share before the call (numpy, scipy, igprm) and
  ``cold_call_s`` the rest.
* ``warm_s``: the same :func:`igprm.dropin.plan_on_map` call plus writing, repeated in
  that process (model and embedder loaded).
* ``peak_mb``: max RSS of the process; ``cold_peak_mb`` the same after the first call,
  what one fresh ``igprm plan`` needs (the warm call holds a second plan beside the first).
* ``fresh_command_s`` (scale 1 only): wall time of a whole fresh ``igprm plan --map ...
  --instruction ... --out path.yaml --nav2-mask mask.yaml`` process, as the console script
  runs it (interpreter start, argument parsing, everything above, exit): the median of
  ``fresh_runs`` runs after one discarded warm-up run.
* ``replan`` (scale 1 only, ``queries`` > 0): replanning on the prepared map, warm, in the
  same process: ``query_ms`` the median wall time of :meth:`MapRoadmap.query` for
  ``queries`` new start/goal pairs (seeded random free cells of the map's largest free
  region) with path refinement off, ``query_refined_ms`` the same with it on
  (:mod:`igprm.planning.smoothing`), ``query_ms_max`` and ``query_refined_ms_max`` the
  slowest pair of each, ``load_average`` (1, 5, 15 min) before and after, and ``sentence_ms`` the median time to prepare the same
  loaded map for a new sentence (:data:`REPLAN_SENTENCES`, each once, each with a reading
  none of the others and not the plan's has, so that each needs its own prediction:
  reading, gate, resampling, cost prediction, roadmap), with the median of each stage;
  ``reworded_ms`` the same for the same readings in other words
  (:data:`REWORDED_SENTENCES`: the kept prediction and roadmap are re-used,
  :mod:`igprm.costs.memo`, :func:`igprm.dropin.build.kept_roadmap`), ``places_ms`` for the
  six readings each avoiding one bundled region (:data:`PLACES`: the prediction is kept, the
  roadmap is built for the map with the region blocked), and ``dijkstra_ms`` the median time of one single-source scipy
  Dijkstra over the original map's free cells (8-connected, graph built beforehand), the
  issue's yardstick for a new sentence, timed in the same process.
* ``torch_imported``: whether the measured process imported torch at all (it does not when
  the model's ONNX export beside its checkpoint is fresh, see :mod:`igprm.model.export`).

Model: the bundled ``indoor`` weights when installed, else a random-init network of the
default backbone with the indoor layer and embedding sizes and the real sentence embedder
(speed does not depend on the weights), its pixel scale the indoor training rule's (mean
resized pixel size of the seen bundled buildings), exported to ONNX beside it as the
bundled models are. A discarded warm-up process runs first (file cache, one-time ONNX
export of the embedder).
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Sequence

import numpy as np

logger = logging.getLogger(__name__)

MAP_NAME = "willow-full-0.05"
#: Start and goal in world metres on the scale-1 map (two far corners of the corridor
#: loop); scaled with the map.
START, GOAL = (12.0, 40.0), (50.0, 8.0)
INSTRUCTION = "keep a safe distance from the walls and avoid the steps"
DEFAULT_SCALES = (0.5, 1.0, 2.0, 3.0, 4.0)
#: New sentences the replanning measurement prepares the loaded map for, one after another:
#: six readings (wide, narrow, rapid, careful+wheeled, rapid+legged, wide+rapid+wheeled),
#: none of them the plan's (wide+careful), so each needs a prediction of its own.
REPLAN_SENTENCES = ("stick to the wide corridors", "go through the narrowest passages", "hurry up",
                    "the wheelchair robot should move with care", "the robot has legs, run",
                    "speed the wheelchair along the broad halls")
#: The same six readings in other words (their predictions and roadmaps are kept).
REWORDED_SENTENCES = ("use the widest hallways", "keep to tight gaps", "as quickly as possible please",
                      "gently, it is a wheelchair", "legged robot, be quick",
                      "quick, wheelchair, wide corridors only")
#: Places avoided with the same six readings (bundled Willow regions): each prediction is
#: kept, each roadmap is built for the map with that region blocked.
PLACES = ("kitchen", "lobby", "robot lab", "west lab", "server room", "north hallway")
#: Default number of new start/goal pairs of the replanning measurement.
DEFAULT_QUERIES = 20
#: Measured fresh ``igprm plan`` processes (after one warm-up); their median is reported.
DEFAULT_FRESH_RUNS = 3

_CHILD = ("import sys, time; t0 = time.perf_counter(); "
          "from igprm.bench.bigmap import child_main; child_main(t0, sys.argv[1])")
#: What the ``igprm`` console script runs.
_COMMAND = "import sys; from igprm.cli import main; sys.exit(main(sys.argv[1:]))"


def child_main(t0: float, spec_json: str) -> None:
    """Run one scale in this (fresh) process and print its JSON line (see module doc)."""
    import resource

    from igprm.dropin.outputs import write_outputs
    from igprm.dropin import plan_on_map

    spec = json.loads(spec_json)
    out = Path(spec["out"])
    imported = time.perf_counter()

    def once(tag: str) -> Any:
        result = plan_on_map(spec["map"], spec["start"], spec["goal"], spec["instruction"], model=spec["model"],
                             seed=0)
        t = time.perf_counter()
        write_outputs(result, out=str(out / f"path_{tag}.yaml"), nav2_mask=str(out / f"mask_{tag}.yaml"))
        result.timings["write_ms"] = (time.perf_counter() - t) * 1e3
        return result

    first = once("cold")
    e2e = time.perf_counter() - t0
    cold_peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    torch_imported = "torch" in sys.modules
    t1 = time.perf_counter()
    warm = once("warm")
    warm_s = time.perf_counter() - t1
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    from igprm.model.resolve import resolve_model

    rm = warm.roadmap
    replan = replanning(spec, rm) if spec.get("queries") else None
    print(json.dumps({
        "replan": replan,
        "e2e_s": e2e, "import_s": imported - t0, "cold_call_s": e2e - (imported - t0), "warm_s": warm_s,
        "peak_mb": peak_mb, "cold_peak_mb": cold_peak_mb, "success": bool(first.success and warm.success),
        "length_m": first.length_m if first.success else None,
        "width": rm.grid.width, "height": rm.grid.height,
        "working": [rm.working.width, rm.working.height], "working_m_per_px": rm.working.resolution,
        "nodes": rm.roadmap.n_nodes if rm.roadmap else 0, "edges": rm.roadmap.n_edges if rm.roadmap else 0,
        "torch_imported": torch_imported, "runtime": getattr(resolve_model(spec["model"])[0], "runtime", None),
        "grid_fallback": bool(warm.summary()["grid_fallback"]),
        "cold_stages_ms": {k: round(v, 1) for k, v in first.timings.items()},
        "warm_stages_ms": {k: round(v, 1) for k, v in warm.timings.items()},
    }))


def replanning(spec: dict[str, Any], prepared: Any) -> dict[str, Any]:
    """The ``replan`` measurement of the module doc on a prepared (warm) map."""
    from scipy import ndimage

    from igprm.dropin.build import prepare
    from igprm.dropin.inputs import load_planning_map
    from igprm.dropin.options import PlanOptions

    grid = prepared.grid
    labels, count = ndimage.label(~grid.occupancy)
    biggest = 1 + int(np.argmax(np.bincount(labels.ravel())[1:])) if count else 0
    cells = np.argwhere(labels == biggest)
    rng = np.random.default_rng(0)
    pairs = cells[rng.integers(len(cells), size=(int(spec["queries"]), 2))]
    times, refined, found, found_runs = [], [], 0, []
    load_before = [round(v, 2) for v in os.getloadavg()]
    # The raw roadmap path and the refined one, on the prepared map as plan_on_map returned
    # it (its tables built on first use, such as the refiner's, kept: they belong to the map).
    refine = getattr(prepared, "refine", None)
    for a, b in pairs:
        s, g = (float(a[1]) + 0.5, float(a[0]) + 0.5), (float(b[1]) + 0.5, float(b[0]) + 0.5)
        if refine is not None:
            prepared.refine = False
        t = time.perf_counter()
        res = prepared.query(s, g, pixels=True)
        times.append((time.perf_counter() - t) * 1e3)
        found += bool(res.success)
        found_runs.append(bool(res.success))
        if refine is not None:
            prepared.refine = True
            t = time.perf_counter()
            prepared.query(s, g, pixels=True)
            refined.append((time.perf_counter() - t) * 1e3)
    if refine is not None:
        prepared.refine = refine
    load_queries = [round(v, 2) for v in os.getloadavg()]
    loaded, kind, label = load_planning_map(spec["map"])
    options = PlanOptions.make(force=True)

    regions = _bundled_regions()                       # replanning runs on the bundled map (scale 1)

    def prepare_each(texts: Sequence[str], places: Any = None) -> tuple[list[float], dict[str, list[float]]]:
        times_ms: list[float] = []
        stages: dict[str, list[float]] = {}
        for text in texts:
            t = time.perf_counter()
            new = prepare(loaded, kind, label, text, model=spec["model"], cost=None, options=options,
                          regions=places)
            times_ms.append((time.perf_counter() - t) * 1e3)
            for key, value in new.timings.items():
                stages.setdefault(key, []).append(value)
        return times_ms, stages

    sentence_ms, stages = prepare_each(REPLAN_SENTENCES)
    reworded_ms, reworded_stages = prepare_each(REWORDED_SENTENCES)
    places_ms, places_stages = (prepare_each([f"{t}, and stay out of the {p}" for t, p in zip(REPLAN_SENTENCES, PLACES)],
                                             regions) if regions is not None else ([], {}))
    dijkstra = _dijkstra_ms(loaded.occupancy, pairs[0][0])
    return {"queries": len(times), "query_ms": float(np.median(times)), "query_ms_max": float(np.max(times)),
            "query_found": found / max(len(times), 1), "query_found_runs": found_runs,
            "query_refined_ms": float(np.median(refined)) if refined else None,
            "query_refined_ms_max": float(np.max(refined)) if refined else None,
            "query_ms_runs": [round(v, 2) for v in times], "query_refined_ms_runs": [round(v, 2) for v in refined],
            "load_average": {"before": load_before, "after_queries": load_queries,
                             "after": [round(v, 2) for v in os.getloadavg()]},
            "sentences": len(sentence_ms), "sentence_ms": float(np.median(sentence_ms)),
            "sentence_ms_runs": [round(v, 1) for v in sentence_ms],
            "sentence_stages_ms": {k: round(float(np.median(v)), 1) for k, v in stages.items()},
            "reworded_ms": float(np.median(reworded_ms)), "reworded_ms_runs": [round(v, 1) for v in reworded_ms],
            "reworded_stages_ms": {k: round(float(np.median(v)), 1) for k, v in reworded_stages.items()},
            "places_ms": float(np.median(places_ms)) if places_ms else None,
            "places_ms_runs": [round(v, 1) for v in places_ms],
            "places_stages_ms": {k: round(float(np.median(v)), 1) for k, v in places_stages.items()},
            "dijkstra_ms": dijkstra,
            "nodes": prepared.roadmap.n_nodes if prepared.roadmap is not None else 0}


def _dijkstra_ms(occupancy: np.ndarray, cell: np.ndarray, runs: int = 3) -> float:
    """Median ms of one single-source scipy Dijkstra from ``cell`` (row, col) over the free
    cells of ``occupancy`` (8-connected, no corner cutting; the graph built beforehand)."""
    from scipy.sparse.csgraph import dijkstra

    from igprm.planning.gridgraph import grid_graph

    graph = grid_graph(~occupancy)
    source = int(cell[0]) * occupancy.shape[1] + int(cell[1])
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        dijkstra(graph, directed=False, indices=source)
        times.append((time.perf_counter() - t) * 1e3)
    return float(np.median(times))


def _indoor_scale() -> float:
    """The pixel scale an indoor checkpoint records for the bundled maps (training rule)."""
    from igprm.envs.indoor import load_source_maps, split_buildings
    from igprm.model.train import pixel_scale

    seen, _ = split_buildings(load_source_maps())
    scale, _ = pixel_scale({"maps": [m.describe() for m in seen], "seen_buildings": sorted({m.building for m in seen})})
    return scale


def _stand_in_model(folder: Path) -> tuple[str, str]:
    """A random-init default-backbone checkpoint with the real embedder: (path, description)."""
    import torch

    from igprm.embed import Projection
    from igprm.embed.minilm import MODEL_DIM, MODEL_NAME
    from igprm.model.backbones import DEFAULT_BACKBONE
    from igprm.model.checkpoint import make_checkpoint, save_checkpoint
    from igprm.model.export import export_onnx
    from igprm.model.network import CostNet

    torch.manual_seed(0)
    net = CostNet(DEFAULT_BACKBONE, 128, layer_names=["step_height"]).eval()
    payload = make_checkpoint(net, embedder_name=MODEL_NAME, embedder_dim=MODEL_DIM,
                              projection_state=Projection(MODEL_DIM, 128, seed=0).to_state(),
                              data={"env": "indoor", "intents": [], "manifest_hash": "bench",
                                    "pixel_scale_m": _indoor_scale(), "pixel_scale_source": "manifest"},
                              training={"epochs": 0, "best_epoch": 0, "val_loss": math.nan, "seed": 0})
    path = save_checkpoint(folder / "stand_in.pt", payload)
    export_onnx(path)
    return str(path), f"random-init {DEFAULT_BACKBONE} (no bundled indoor weights)"


#: The bundled region the regions timing avoids (igprm.regions.bundled_regions_path(MAP_NAME)).
REGION = "kitchen"


def _bundled_regions() -> Path | None:
    from igprm.regions import bundled_regions_path

    return bundled_regions_path(MAP_NAME)


def _scaled_map(folder: Path, factor: float) -> Path:
    """The bundled map resized by ``factor`` (nearest neighbour) at the same m/px."""
    from PIL import Image

    from igprm.grid import Grid
    from igprm.mapio import bundled_map_path, load_map, save_map

    grid = load_map(bundled_map_path(MAP_NAME))
    if factor == 1.0:
        return bundled_map_path(MAP_NAME)
    size = (max(1, round(grid.width * factor)), max(1, round(grid.height * factor)))

    def resize(arr: np.ndarray) -> np.ndarray:
        return np.asarray(Image.fromarray(arr.astype(np.uint8) * 255).resize(size, Image.Resampling.NEAREST)) > 127

    layers = {"unknown": resize(grid.layers["unknown"] > 0.5).astype(np.float32)} if "unknown" in grid.layers else {}
    scaled = Grid(resize(grid.occupancy), grid.resolution, grid.origin, layers)
    return save_map(scaled, folder / f"{MAP_NAME}-x{factor:g}.yaml")


def _free_near(path: Path, point: tuple[float, float]) -> list[float]:
    """``point`` (world m) on the map at ``path``, moved to the nearest free cell centre if needed."""
    from igprm.errors import PointError
    from igprm.mapio import load_map
    from igprm.dropin import map_point
    from igprm.planning.collision import nearest_free_point

    grid = load_map(path)
    try:
        map_point(grid, point, "point")
        return [float(point[0]), float(point[1])]
    except PointError:
        px = nearest_free_point(grid.occupancy, grid.world_to_pixel(np.asarray(point, dtype=float)))
        return [float(v) for v in grid.pixel_to_world(np.asarray(px))]


def _run_child(spec: dict[str, Any], timeout: float, threads: int | None = None) -> dict[str, Any]:
    proc = subprocess.run([sys.executable, "-c", _CHILD, json.dumps(spec)], capture_output=True, text=True,
                          timeout=timeout, env=_env(threads))
    lines = proc.stdout.strip().splitlines()
    if proc.returncode != 0 or not lines:
        raise RuntimeError(f"bigmap child failed (exit {proc.returncode}): {proc.stderr.strip()[-2000:]}")
    return json.loads(lines[-1])


def _env(threads: int | None) -> dict[str, str]:
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    if threads is not None:
        env["OMP_NUM_THREADS"] = str(threads)
    return env


def fresh_command_seconds(spec: dict[str, Any], runs: int, timeout: float, threads: int | None = None,
                          extra: Sequence[str] = ()) -> list[float]:
    """Wall seconds of ``runs`` fresh ``igprm plan`` processes on ``spec``'s map (after one
    discarded warm-up), writing the path YAML and the Nav2 mask; ``extra`` arguments are
    appended (``--regions FILE``)."""
    out = Path(spec["out"])
    argv = [sys.executable, "-c", _COMMAND, "plan", "--map", spec["map"], *extra,
            "--start", ",".join(f"{v:.6f}" for v in spec["start"]),
            "--goal", ",".join(f"{v:.6f}" for v in spec["goal"]), "--instruction", spec["instruction"],
            "--model", spec["model"], "--out", str(out / "fresh.yaml"), "--nav2-mask", str(out / "fresh_mask.yaml")]
    seconds = []
    for i in range(runs + 1):
        t = time.perf_counter()
        proc = subprocess.run(argv, capture_output=True, text=True, timeout=timeout, env=_env(threads))
        elapsed = time.perf_counter() - t
        if proc.returncode != 0:
            raise RuntimeError(f"fresh igprm plan failed (exit {proc.returncode}): {proc.stderr.strip()[-2000:]}")
        if i:
            seconds.append(elapsed)
    return seconds


def run_bigmap_benchmark(*, scales: Sequence[float] = DEFAULT_SCALES, model: str | None = None,
                         instruction: str = INSTRUCTION, timeout: float = 600.0, threads: int | None = None,
                         fresh_runs: int = DEFAULT_FRESH_RUNS, queries: int = DEFAULT_QUERIES,
                         progress: bool = True) -> dict[str, Any]:
    """End-to-end time and peak memory per map scale (module docstring).

    Returns:
        ``{"e2e_s", "warm_s", "peak_mb"`` (at scale 1, or the first scale when 1 is not
        run), ``"fresh_command_s"`` (median fresh ``igprm plan`` seconds at scale 1, None
        when scale 1 is not run or ``fresh_runs`` is 0) and ``"fresh_command_runs_s"``,
        ``"scales": [{"scale", "pixels", "e2e_s", "warm_s", "peak_mb", ...}]``,
        ``"warm_s_area_slope"`` (log-log slope of warm time against map area),
        ``"replan"`` (scale 1's replanning measurement, None without scale 1 or queries),
        ``"model"``, ``"settings"``, ``"load_average"`` (before and after)}.
    """
    from tqdm.auto import tqdm

    from igprm.errors import ParameterError
    from igprm.model.costmodel import CostModel

    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int) or threads < 1):
        raise ParameterError(f"threads must be a positive integer, got {threads!r}")
    if isinstance(fresh_runs, bool) or not isinstance(fresh_runs, int) or fresh_runs < 0:
        raise ParameterError(f"fresh_runs must be an integer >= 0, got {fresh_runs!r}")
    if isinstance(queries, bool) or not isinstance(queries, int) or queries < 0:
        raise ParameterError(f"queries must be an integer >= 0, got {queries!r}")
    load_before = [round(v, 2) for v in os.getloadavg()]
    scales = [float(s) for s in scales]
    if not scales or any(not (math.isfinite(s) and 0.05 <= s <= 8) for s in scales):
        raise ParameterError(f"scales must be numbers in [0.05, 8], got {scales}")
    with tempfile.TemporaryDirectory(prefix="igprm-bigmap-") as tmp:
        folder = Path(tmp)
        from igprm.model.resolve import DEFAULT_MAP_MODEL

        if model is None and DEFAULT_MAP_MODEL in CostModel.available_pretrained():
            model, described = DEFAULT_MAP_MODEL, f"bundled {DEFAULT_MAP_MODEL} weights (the map-file default)"
        elif model is None and "indoor" in CostModel.available_pretrained():
            model, described = "indoor", "bundled indoor weights"
        elif model is None:
            model, described = _stand_in_model(folder)
        else:
            described = str(model)
        rows = []
        fresh: list[float] = []
        fresh_regions: list[float] = []
        warmed = False
        for factor in tqdm(scales, desc="bigmap scales", unit="scale", disable=not progress):
            path = _scaled_map(folder, factor)
            out = folder / f"out-{factor:g}"
            out.mkdir()
            spec = {"map": str(path), "start": _free_near(path, (START[0] * factor, START[1] * factor)),
                    "goal": _free_near(path, (GOAL[0] * factor, GOAL[1] * factor)), "instruction": instruction,
                    "model": model, "out": str(out), "queries": queries if factor == 1.0 else 0}
            if not warmed:
                _run_child({**spec, "queries": 0}, timeout, threads)  # discarded: file cache, embedder export
                warmed = True
            row = _run_child(spec, timeout, threads)
            row = {"scale": factor, "pixels": row["width"] * row["height"], **row}
            rows.append(row)
            if factor == 1.0 and fresh_runs:
                fresh = fresh_command_seconds(spec, fresh_runs, timeout, threads)
                regions_file = _bundled_regions()
                if regions_file is not None:  # the same plan, its sentence naming a place to avoid
                    placed = {**spec, "instruction": f"{instruction}, and stay out of the {REGION}"}
                    fresh_regions = fresh_command_seconds(placed, fresh_runs, timeout, threads,
                                                          ("--regions", str(regions_file)))
            logger.info("scale %g: %s", factor, row)
    ref = next((r for r in rows if r["scale"] == 1.0), rows[0])
    slope = None
    if len(rows) >= 2:
        area = np.log([r["pixels"] for r in rows])
        slope = float(np.polyfit(area, np.log([r["warm_s"] for r in rows]), 1)[0])
    return {
        "e2e_s": ref["e2e_s"], "warm_s": ref["warm_s"], "peak_mb": ref["peak_mb"],
        "fresh_command_s": float(np.median(fresh)) if fresh else None, "fresh_command_runs_s": fresh,
        "fresh_regions_command_s": float(np.median(fresh_regions)) if fresh_regions else None,
        "fresh_regions_command_runs_s": fresh_regions,
        "regions_overhead": (float(np.median(fresh_regions)) / float(np.median(fresh)) - 1.0
                             if fresh and fresh_regions else None),
        "torch_imported": ref["torch_imported"], "map": MAP_NAME,
        "map_px": [ref["width"], ref["height"]], "success": all(r["success"] for r in rows),
        "scales": rows, "warm_s_area_slope": slope, "model": described,
        "replan": next((r["replan"] for r in rows if r["scale"] == 1.0), None),
        "settings": {"instruction": instruction, "start": START, "goal": GOAL, "seed": 0,
                     "threads": threads, "fresh_runs": fresh_runs, "queries": queries, "cpus": os.cpu_count()},
        "load_average": {"before": load_before, "after": [round(v, 2) for v in os.getloadavg()]},
    }


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("bigmap", help="end-to-end time and peak memory on the 1165x945 Willow map")
    p.add_argument("--scales", default=",".join(f"{s:g}" for s in DEFAULT_SCALES),
                   help="comma-separated linear map scales (default 0.5,1,2,3,4)")
    p.add_argument("--model", help="bundled model name or .pt checkpoint (default: the map-file model, "
                                   "else indoor, else a stand-in)")
    p.add_argument("--instruction", default=INSTRUCTION, help="the sentence to plan with")
    p.add_argument("--threads", type=int, help="OMP_NUM_THREADS for the measured processes (default: unset)")
    p.add_argument("--fresh-runs", type=int, default=DEFAULT_FRESH_RUNS,
                   help=f"fresh 'igprm plan' processes timed on the scale-1 map, after one warm-up "
                        f"(default {DEFAULT_FRESH_RUNS}; 0 skips them)")
    p.add_argument("--queries", type=int, default=DEFAULT_QUERIES,
                   help=f"new start/goal pairs of the replanning measurement on the scale-1 map "
                        f"(default {DEFAULT_QUERIES}; 0 skips it and the new-sentence timing)")
    p.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from igprm.support import print_json_line
    from igprm.errors import ParameterError

    try:
        scales = [float(s) for s in args.scales.split(",") if s.strip()]
    except ValueError:
        raise ParameterError(f"--scales must be comma-separated numbers, got {args.scales!r}") from None
    report = run_bigmap_benchmark(scales=scales, model=args.model, instruction=args.instruction,
                                  threads=args.threads, fresh_runs=args.fresh_runs, queries=args.queries,
                                  progress=not args.json)
    if args.json:
        print_json_line(report)
        return 0
    print(f"{report['map']} ({report['map_px'][0]}x{report['map_px'][1]} px), model: {report['model']}, "
          f"load average before {report['load_average']['before']}, after {report['load_average']['after']}")
    print(f"{'scale':>6} {'pixels':>11} {'working':>10} {'nodes':>6} {'e2e s':>7} {'warm s':>7} {'peak MB':>8}")
    for r in report["scales"]:
        print(f"{r['scale']:>6g} {r['pixels']:>11,} {r['working'][0]:>4}x{r['working'][1]:<5} {r['nodes']:>6} "
              f"{r['e2e_s']:>7.2f} {r['warm_s']:>7.2f} {r['peak_mb']:>8.0f}")
    if report["fresh_command_s"] is not None:
        runs = ", ".join(f"{v:.2f}" for v in report["fresh_command_runs_s"])
        print(f"fresh 'igprm plan' command at scale 1: {report['fresh_command_s']:.2f} s (median of {runs}); "
              f"torch imported: {report['torch_imported']}")
    if report["fresh_regions_command_s"] is not None:
        print(f"the same with --regions and '... stay out of the {REGION}': {report['fresh_regions_command_s']:.2f} s "
              f"({100 * report['regions_overhead']:+.0f} %)")
    rp = report["replan"]
    if rp is not None:
        refined = (f", {rp['query_refined_ms']:.1f} ms with refinement (max {rp['query_refined_ms_max']:.1f})"
                   if rp["query_refined_ms"] is not None else "")
        print(f"replanning at scale 1 ({rp['nodes']} nodes): new start/goal {rp['query_ms']:.1f} ms median "
              f"(max {rp['query_ms_max']:.1f}, {rp['queries']} pairs, found {rp['query_found']:.2f}){refined}; "
              f"new sentence {rp['sentence_ms']:.0f} ms median over {rp['sentences']} "
              f"(stages: {', '.join(f'{k} {v:g}' for k, v in rp['sentence_stages_ms'].items())}); "
              f"the same readings reworded {rp['reworded_ms']:.0f} ms, with a place avoided "
              f"{rp['places_ms'] or float('nan'):.0f} ms; one Dijkstra over the map's free cells "
              f"{rp['dijkstra_ms']:.0f} ms")
    if report["warm_s_area_slope"] is not None:
        print(f"warm time vs area, log-log slope: {report['warm_s_area_slope']:.2f}")
    return 0
