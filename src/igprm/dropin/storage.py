"""Roadmap files: a prepared map (:class:`igprm.dropin.MapRoadmap`) saved as one ``.npz``
so that later queries reuse its cost map and roadmap without the model.

Contents (format ``igprm.roadmap``, version 1, written with ``np.savez_compressed``):

* ``meta``: a JSON string with the format and version, the map's hash
  (:func:`igprm.mapio.map_hash`), shape, resolution and origin, the instruction, the
  model's name and fingerprint, the cost source, planner, seed, node count, neighbour rule,
  edge-cost parameters, resampling factors and the default coordinate frame;
* ``occupancy``: the original map's occupancy, bit-packed (rows of ``np.packbits``);
* ``cost``: float32 working cost map (absent for planner "prm" without one);
* ``points``, ``edges``, ``weights``: the working-map roadmap.

Loading checks the format, the array shapes and that the stored occupancy still has the
recorded hash; with ``map=`` it also refuses a map whose hash differs (another map, or the
same map edited), naming both.
"""

from __future__ import annotations

import json
import logging
import os
import time
import zipfile
import zlib
from pathlib import Path
from typing import Any

import numpy as np

from igprm.arraycheck import check_plain_array
from igprm.dropin.inputs import load_planning_map
from igprm.dropin.places import PlaceLayout, PlaceRequest, blocked_grid
from igprm.dropin.prepared import MapRoadmap
from igprm.errors import MapError, ParameterError
from igprm.grid import Grid
from igprm.support import to_jsonable
from igprm.planning.roadmap import Roadmap
from igprm.resample import Resampling, resample_grid

logger = logging.getLogger(__name__)
#: The note a roadmap file carries when its sentence said a clearance, margins or zones,
#: which the file does not keep (docs/dropin.md).
UNSAVED_CONSTRAINTS = ("this roadmap file does not keep the sentence's clearance, margins and zones: "
                       "queries on it plan without them")

FORMAT = "igprm.roadmap"
FORMAT_VERSION = 1
PathLike = str | os.PathLike[str]


def save_map_roadmap(prepared: Any, path: PathLike) -> Path:
    """Write a :class:`~igprm.dropin.MapRoadmap` to ``path`` (``.npz``; folders created).

    Raises:
        ParameterError: a prepared map without a roadmap (planner "astar"), or a path that
            does not end in ``.npz``.
    """
    from igprm import __version__

    out = Path(path)
    if out.suffix.lower() != ".npz":
        raise ParameterError(f"roadmap file must end in .npz, got {out}")
    rm = prepared.roadmap
    if rm is None:
        raise ParameterError(f"planner {prepared.planner!r} builds no roadmap to save; use 'igprm' or 'prm'")
    grid: Grid = prepared.loaded_grid
    meta = {
        "format": FORMAT, "format_version": FORMAT_VERSION, "igprm_version": __version__,
        "map_hash": prepared.map_hash, "map_shape": list(grid.shape), "resolution": grid.resolution,
        "origin": list(grid.origin), "instruction": prepared.instruction, "model": prepared.model_name,
        "model_hash": prepared.model_hash, "cost_source": prepared.cost_source, "planner": prepared.planner,
        "policy": rm.policy, "seed": prepared.seed, "nodes": prepared.nodes, "k": rm.k, "radius": rm.radius,
        "floor": rm.floor, "step": rm.step, "down": prepared.resampling.down, "up": prepared.resampling.up,
        "default_pixels": bool(prepared.default_pixels), "build_ms": rm.build_ms,
        "build_timings": dict(prepared.timings), "refine": bool(prepared.refine), "repair": bool(rm.repair),
        "notes": list(prepared.notes) + ([UNSAVED_CONSTRAINTS] if prepared.constraints is not None else []),
        "interpretation": prepared.interpretation,
    }
    arrays: dict[str, np.ndarray] = {
        "occupancy": np.packbits(grid.occupancy, axis=1),
        "points": rm.points, "edges": rm.edges.astype(np.int64), "weights": rm.weights,
    }
    layout_ = prepared.places
    if layout_ is not None:
        names = list(layout_.masks)
        meta["places"] = {"avoid": list(layout_.request.avoid), "via": list(layout_.request.via),
                          "ordered": layout_.request.ordered, "mode": layout_.mode, "names": names,
                          "via_points": {k: [float(v[0]), float(v[1])] for k, v in layout_.via_points.items()}}
        for i, name in enumerate(names):
            arrays[f"place_{i}"] = np.packbits(layout_.masks[name], axis=1)
    arrays["meta"] = np.array(json.dumps(to_jsonable(meta)))
    if prepared.cost is not None:
        arrays["cost"] = prepared.cost
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out, "wb") as fh:
        np.savez_compressed(fh, **arrays)
    logger.info("wrote roadmap %s (%d nodes, %d edges)", out, rm.n_nodes, rm.n_edges)
    return out


def _read(path: Path) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    from igprm.mapio import DECODE_ERRORS

    if not path.exists():
        raise ParameterError(f"roadmap file not found: {path}")
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except (*DECODE_ERRORS, zipfile.BadZipFile, zlib.error, NotImplementedError) as exc:  # damaged zip/deflate/headers
        raise ParameterError(f"{path}: not a readable roadmap .npz file ({exc})") from exc
    if "meta" not in arrays:
        raise ParameterError(f"{path}: not an igprm roadmap file (no 'meta' entry)")
    for key, arr in arrays.items():
        if key != "meta":
            check_plain_array(arr.dtype, arr.shape, f"{path}: roadmap entry {key!r}", ParameterError)
    try:
        meta = json.loads(str(arrays["meta"]))
    except ValueError as exc:
        raise ParameterError(f"{path}: roadmap metadata is not valid JSON ({exc})") from exc
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise ParameterError(f"{path}: not an igprm roadmap file (format {meta.get('format')!r})"
                             if isinstance(meta, dict) else f"{path}: not an igprm roadmap file")
    if meta.get("format_version") != FORMAT_VERSION:
        raise ParameterError(f"{path}: roadmap format version {meta.get('format_version')!r}; "
                             f"this igprm reads version {FORMAT_VERSION}")
    missing = [k for k in ("occupancy", "points", "edges", "weights") if k not in arrays]
    if missing:
        raise ParameterError(f"{path}: roadmap file lacks {', '.join(missing)}")
    return meta, arrays


def _places(doc: Any, arrays: dict[str, np.ndarray], shape: tuple[int, int]) -> PlaceLayout | None:
    """The :class:`PlaceLayout` stored by :func:`save_map_roadmap` (None without one)."""
    if doc is None:
        return None
    h, w = shape
    masks = {}
    for i, name in enumerate(doc["names"]):
        packed = arrays[f"place_{i}"]
        if packed.dtype != np.uint8 or packed.shape != (h, (w + 7) // 8):
            raise ValueError(f"place mask {i} has shape {packed.shape}, expected {(h, (w + 7) // 8)}")
        masks[str(name)] = np.unpackbits(packed, axis=1, count=w).astype(bool)
    request = PlaceRequest(tuple(doc["avoid"]), tuple(doc["via"]), bool(doc["ordered"]))
    missing = [n for n in request.avoid + request.via if n not in masks]
    if missing or doc["mode"] not in ("none", "impassable", "penalised"):
        raise ValueError("place records do not match their masks")
    points = {str(k): np.asarray(v, dtype=np.float64).reshape(2) for k, v in doc["via_points"].items()}
    return PlaceLayout(request, masks, str(doc["mode"]), points)


def _check_arrays(arrays: dict[str, np.ndarray], working_shape: tuple[int, int]) -> None:
    """ValueError unless the roadmap's points lie on the working map, its edges are integer
    indices and its weights finite and >= 0 (a damaged file could load and then fail in
    the first query)."""
    points, edges, weights = arrays["points"], arrays["edges"], arrays["weights"]
    if points.dtype.kind not in "fiu" or weights.dtype.kind not in "fiu" or edges.dtype.kind not in "iu":
        raise ValueError(f"points, edges and weights must be numbers, got {points.dtype}, {edges.dtype}, "
                         f"{weights.dtype}")
    if not np.isfinite(points).all() or not np.isfinite(weights).all():
        raise ValueError("roadmap points and edge weights must be finite")
    if (weights < 0).any():
        raise ValueError("roadmap edge weights must be >= 0")
    h, w = working_shape
    if points.ndim == 2 and points.shape[1] == 2 and points.size and (
            (points < 0).any() or (points[:, 0] >= w).any() or (points[:, 1] >= h).any()):
        raise ValueError(f"roadmap points must lie on the {w}x{h} px working map")


def _describe(grid: Grid, digest: str) -> str:
    return f"{grid.width}x{grid.height} px at {grid.resolution:g} m/px, origin {list(grid.origin)}, hash {digest[:12]}"


def load_map_roadmap(path: PathLike, *, map: Any = None) -> Any:
    """Read a roadmap file written by :func:`save_map_roadmap` as a
    :class:`~igprm.dropin.MapRoadmap` ready for ``query``.

    Args:
        path: the ``.npz`` file.
        map: optionally the map it must belong to (a path or a :class:`Grid`); its hash
            must equal the recorded one.

    Raises:
        ParameterError: missing, unreadable, foreign or damaged roadmap file.
        MapError: ``map`` is not the map the roadmap was built on.
    """
    from igprm.mapio import map_hash

    t0 = time.perf_counter()
    src = Path(path)
    meta, arrays = _read(src)
    try:
        h, w = (int(v) for v in meta["map_shape"])
        packed = arrays["occupancy"]
        if packed.dtype != np.uint8 or packed.shape != (h, (w + 7) // 8):
            raise ValueError(f"occupancy has shape {packed.shape}, expected {(h, (w + 7) // 8)}")
        occ = np.unpackbits(packed, axis=1, count=w).astype(bool)
        grid = Grid(occ, float(meta["resolution"]), tuple(meta["origin"]))
        digest = map_hash(grid)
        if digest != meta["map_hash"]:
            raise ValueError("the stored map does not have the recorded hash (file damaged)")
        rs = Resampling(down=int(meta["down"]), up=int(meta["up"]))
        cost = arrays.get("cost")
        working_shape = rs.working_shape(grid.shape)
        layout_ = _places(meta.get("places"), arrays, (h, w))
        plan_grid = grid
        if layout_ is not None and layout_.mode == "impassable":
            plan_grid = blocked_grid(grid, layout_.avoid_mask())
        working = resample_grid(plan_grid, rs)
        _check_arrays(arrays, working_shape)
        k, radius = meta["k"], meta["radius"]
        if k is not None and (isinstance(k, bool) or not isinstance(k, int) or k < 1):
            raise ValueError(f"'k' must be a positive integer or null, got {k!r}")
        if radius is not None and (isinstance(radius, bool) or not isinstance(radius, (int, float))
                                   or not radius > 0 or radius == float("inf")):
            raise ValueError(f"'radius' must be a positive number or null, got {radius!r}")
        roadmap = Roadmap(arrays["points"], arrays["edges"], arrays["weights"], working.occupancy, cost, meta["policy"], k, radius,
                          float(meta["floor"]), float(meta["step"]), float(meta.get("build_ms", 0.0)),
                          repair=bool(meta.get("repair", False)))
        if roadmap.occupancy.shape != working_shape:
            raise ValueError("working map shape mismatch")
        prepared = MapRoadmap(grid=plan_grid, resampling=rs, cost=cost, roadmap=roadmap, planner=meta["planner"],
                              map_hash=digest, instruction=meta.get("instruction"), model_name=meta.get("model"),
                              model_hash=meta.get("model_hash"), cost_source=meta.get("cost_source"),
                              default_pixels=bool(meta.get("default_pixels", False)),
                              seed=int(meta.get("seed", 0)), nodes=int(meta.get("nodes", roadmap.n_nodes)),
                              timings={}, working=working, refine=bool(meta.get("refine", False)),
                              notes=[str(n) for n in meta.get("notes", [])],
                              interpretation=meta.get("interpretation"), places=layout_,
                              base_grid=grid if plan_grid is not grid else None)
    except MapError:
        raise
    except (KeyError, TypeError, ValueError, IndexError, ArithmeticError) as exc:
        raise ParameterError(f"{src}: damaged roadmap file: {type(exc).__name__}: {exc}") from exc
    if map is not None:
        other, _, label = load_planning_map(map)
        other_hash = map_hash(other)
        if other_hash != digest:
            raise MapError(f"roadmap {src} was built on another map ({_describe(grid, digest)}); "
                           f"{label} is {_describe(other, other_hash)}")
    prepared.timings["roadmap_load_ms"] = (time.perf_counter() - t0) * 1e3
    logger.info("read roadmap %s: %d nodes, instruction %r", src, prepared.roadmap.n_nodes, prepared.instruction)
    return prepared

