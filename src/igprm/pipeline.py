"""The drop-in global planner: one call from a map file, start, goal and sentence to a
collision-free path in world coordinates on the original map.

>>> from igprm.pipeline import plan_on_map
>>> result = plan_on_map("building.yaml", (3.2, 7.5), (21.0, 4.1), "keep the wheelchair away from every step")
>>> result.success, result.path_world          # (N, 2) metres in the map frame

Steps (:func:`build_map_roadmap`, then :meth:`MapRoadmap.query`):

1. Load the map (map_server YAML, bare image, ``.npy`` or a :class:`~igprm.grid.Grid`),
   refusing maps above :func:`max_map_pixels`.
2. Resample it to the model's working pixel scale (:mod:`igprm.resample`: integer factor,
   any-obstacle rule, so free working space is free original space).
3. Predict the cost map over the whole working map (tiled where large), or take the given
   cost map (original resolution, brought to the working scale by block maximum).
4. Build the roadmap on the working map, sized by free area (:func:`igprm.resample.node_count`).
5. Per query: check start and goal on the original map (errors name the nearest free point
   in the caller's coordinates); join each to the working map (the point itself when its
   working cell is free, else the shortest 8-connected grid path on the original map to
   the nearest original cell whose working cell is free, searched in a growing window);
   plan on the working map (when the roadmap leaves two points of one free region
   unconnected, grid A* on the working map answers instead); scale the path back; check
   every segment exactly on the original occupancy and re-plan any colliding piece with
   grid A* on the original map.

Coordinates: ``pixels=None`` means world metres for map_server YAML files and Grid
objects, pixels for bare images, ``.npy`` files and arrays (they carry no real placement).
"""

from __future__ import annotations

import hashlib
import logging
import math
import os
import time
import weakref
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy import ndimage
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from igprm.costmap import check_cost_map
from igprm.errors import MapError, ModelError, ParameterError, PointError
from igprm.grid import Grid
from igprm.planning.astar import astar
from igprm.planning.collision import (
    CollisionMaps,
    check_point,
    nearest_free_point,
    segments_free_fast,
)
from igprm.planning.edgecost import DEFAULT_FLOOR, edge_weights
from igprm.planning.result import PlanResult
from igprm.planning.roadmap import Roadmap, build_roadmap, check_policy
from igprm.resample import (
    DEFAULT_MARGIN,
    DEFAULT_NODE_DENSITY,
    DEFAULT_TILE,
    Resampling,
    choose_resampling,
    cost_to_original,
    cost_to_working,
    model_scale,
    node_count,
    predict_cost,
    resample_grid,
)

logger = logging.getLogger(__name__)

#: Environment variable holding the largest map (pixels, H * W) accepted.
MAX_MAP_PIXELS_ENV = "IGPRM_MAX_MAP_PIXELS"
DEFAULT_MAX_MAP_PIXELS = 25_000_000
PLANNERS: tuple[str, ...] = ("igprm", "prm", "astar")
#: Neighbours per roadmap node on real maps (docs/dropin.md measures the choice).
DEFAULT_MAP_K = 20
#: Largest half-width (in working pixels) of the window searched to join an end point.
MAX_JOIN_RADIUS = 64
_SQRT2 = math.sqrt(2.0)

_MODELS: dict[tuple[str, str], Any] = {}
_FINGERPRINTS: "weakref.WeakKeyDictionary[Any, str]" = weakref.WeakKeyDictionary()


# ------------------------------------------------------------------------- map input
def max_map_pixels() -> int:
    """The map size limit in pixels: ``$IGPRM_MAX_MAP_PIXELS`` or 25,000,000."""
    text = os.environ.get(MAX_MAP_PIXELS_ENV)
    if text is None or not text.strip():
        return DEFAULT_MAX_MAP_PIXELS
    try:
        value = int(text.strip().replace("_", ""))
    except ValueError:
        raise ParameterError(f"{MAX_MAP_PIXELS_ENV} must be a positive integer number of pixels, "
                             f"got {text!r}") from None
    if value < 1:
        raise ParameterError(f"{MAX_MAP_PIXELS_ENV} must be a positive integer number of pixels, got {text!r}")
    return value


def check_map_size(shape: tuple[int, int], where: str = "map") -> None:
    """Raise :class:`MapError` when ``shape`` (H, W) exceeds :func:`max_map_pixels`."""
    limit = max_map_pixels()
    h, w = int(shape[0]), int(shape[1])
    if h * w > limit:
        raise MapError(f"{where} is {w}x{h} = {h * w:,} px, above the limit of {limit:,} px; "
                       f"crop or downsample it, or raise {MAX_MAP_PIXELS_ENV}")


def _header_shape(path: Path) -> tuple[int, int] | None:
    """(H, W) of a map file read from its header only (None when it cannot be told)."""
    from PIL import Image

    from igprm.mapio import YAML_SUFFIXES, read_map_yaml

    suffix = path.suffix.lower()
    try:
        if suffix == ".npy":
            arr = np.load(path, mmap_mode="r", allow_pickle=False)
            return (int(arr.shape[0]), int(arr.shape[1])) if arr.ndim == 2 else None
        image = read_map_yaml(path).image if suffix in YAML_SUFFIXES else path
        with Image.open(image) as im:
            return int(im.size[1]), int(im.size[0])
    except MapError:
        raise
    except Exception:  # unreadable here: load_map gives the precise message
        return None


def load_planning_map(source: Any) -> tuple[Grid, str, str]:
    """(grid, kind, label) for a map path, :class:`Grid` or bool/0-1 array.

    ``kind`` is "yaml", "image", "npy", "grid" or "array". Raises :class:`MapError` for
    unreadable maps and maps above the size limit (checked from the file header first).
    """
    from igprm.mapio import YAML_SUFFIXES, load_map

    if isinstance(source, Grid):
        grid, kind, label = source, "grid", "map"
    elif isinstance(source, (str, os.PathLike)):
        path = Path(source)
        if path.is_file():
            shape = _header_shape(path)
            if shape is not None:
                check_map_size(shape, str(path))
        grid = load_map(path)
        suffix = path.suffix.lower()
        kind = "yaml" if suffix in YAML_SUFFIXES else "npy" if suffix == ".npy" else "image"
        label = str(path)
    elif isinstance(source, np.ndarray):
        grid, kind, label = Grid(source), "array", "map array"
    else:
        raise MapError(f"map must be a file path, a Grid or an (H, W) array, got {type(source).__name__}")
    check_map_size(grid.shape, label)
    return grid, kind, label


def default_pixels(kind: str) -> bool:
    """Whether points default to pixels for a map of this kind (images, .npy, arrays)."""
    return kind in ("image", "npy", "array")


# ------------------------------------------------------------------------- models
def resolve_model(model: Any) -> tuple[Any, str]:
    """(model, name): a bundled name ("indoor"), a ``.pt`` checkpoint path, or a model
    object (anything with ``embed`` and ``predict_embedded``). Loaded models are cached
    per process."""
    if isinstance(model, (str, os.PathLike)):
        from igprm.model.costmodel import CostModel

        text = str(model)
        is_file = text.endswith(".pt") or Path(text).is_file()
        key = ("file", str(Path(text).resolve())) if is_file else ("name", text)
        if key not in _MODELS:
            # runtime "auto": the fresh ONNX export beside the checkpoint, without torch
            _MODELS[key] = (CostModel.load(text, runtime="auto") if is_file
                            else CostModel.pretrained(text, runtime="auto"))
        return _MODELS[key], text
    if hasattr(model, "embed") and hasattr(model, "predict_embedded"):
        return model, str(getattr(model, "source", type(model).__name__))
    raise ModelError(f"model must be a bundled model name, a .pt checkpoint path or a CostModel, "
                     f"got {type(model).__name__}")


def model_fingerprint(model: Any) -> str | None:
    """sha256 hex of a model's network config and weights (None for objects without a
    torch network); the same weights give the same fingerprint. Cached per model object.
    A model's own ``fingerprint`` (``CostModel.fingerprint``, recorded in ONNX exports) wins."""
    own = getattr(model, "fingerprint", None)
    if isinstance(own, str):
        return own
    net = getattr(model, "net", None)
    if net is None or not hasattr(net, "state_dict"):
        return None
    try:
        return _FINGERPRINTS[model]
    except (KeyError, TypeError):
        pass
    import json

    h = hashlib.sha256(b"igprm-model-v1")
    h.update(json.dumps(getattr(model, "config", {}), sort_keys=True, default=str).encode())
    for name, tensor in sorted(net.state_dict().items()):
        h.update(name.encode())
        h.update(tensor.detach().cpu().contiguous().numpy().tobytes())
    digest = h.hexdigest()
    try:
        _FINGERPRINTS[model] = digest
    except TypeError:  # not weak-referenceable: not cached
        pass
    return digest


def map_point(grid: Grid, point: Any, name: str = "point", *, pixels: bool = False) -> np.ndarray:
    """A caller's point (x, y) -> checked pixel point of ``grid``, float64 (2,).

    ``point`` is in world metres, or in pixels with ``pixels=True``.

    Raises:
        PointError: not two finite numbers, off the map, in or touching an obstacle cell;
            the message names the nearest free point in the caller's coordinates.
    """
    try:
        pt = np.asarray(point, dtype=np.float64)
    except (TypeError, ValueError):
        raise PointError(f"{name} must be two numbers (x, y), got {point!r}") from None
    if pt.shape != (2,) or not np.all(np.isfinite(pt)):
        raise PointError(f"{name} must be two finite numbers (x, y), got {point!r}")
    if pixels:
        return check_point(grid.occupancy, pt, name)
    px = grid.world_to_pixel(pt)
    try:
        return check_point(grid.occupancy, px, name)
    except PointError:
        pass
    if not bool(grid.contains(px)[0]):
        corners = grid.pixel_to_world(np.array([[0, 0], [grid.width, 0], [0, grid.height],
                                                [grid.width, grid.height]], dtype=float))
        lo, hi = corners.min(axis=0), corners.max(axis=0)
        problem = (f"is outside the map (x in [{lo[0]:g}, {hi[0]:g}], y in [{lo[1]:g}, {hi[1]:g}] m"
                   f"{', not axis-aligned' if grid.origin[2] else ''})")
    elif grid.occupancy[int(px[1]), int(px[0])]:
        problem = f"lies in an obstacle cell (row {int(px[1])}, col {int(px[0])})"
    else:
        problem = "touches the border of an obstacle cell"
    near = grid.pixel_to_world(np.asarray(nearest_free_point(grid.occupancy, px)))
    raise PointError(f"{name} ({pt[0]:g}, {pt[1]:g}) m {problem}; "
                     f"nearest free point: ({near[0]:.3f}, {near[1]:.3f}) m")


# ------------------------------------------------------------------------- results
@dataclass(eq=False)
class MapPlanResult:
    """One query on a real map.

    Attributes:
        success: True when a path was found and checked on the original map.
        message: a plain sentence (why not, when no path).
        path_world: float64 (N, 2) metres in the map frame; (0, 2) on failure.
        path_pixels: float64 (N, 2) pixel points (x, y) of the original map.
        length_m: path length in metres (inf on failure).
        cost: ``sum (floor + c) ds`` along the path over the original-resolution cost
            map, in metres (the length for planner "prm"); inf on failure.
        start, goal: the end points as pixel points (x, y) of the original map.
        coordinates: "world" or "pixels", the frame the caller's points were given in.
        plan: the working-map :class:`~igprm.planning.result.PlanResult`.
        roadmap: the :class:`MapRoadmap` (map, cost map, roadmap) that answered.
        repaired: segments re-planned on the original map after a collision check failed.
        timings: milliseconds per stage (load, resample, model, predict, build, query, ...).
        interpretation: what the model read from the instruction, with its "relevance"
            verdict (None without a model).
    """

    success: bool
    message: str
    path_world: np.ndarray
    path_pixels: np.ndarray
    length_m: float
    cost: float
    start: np.ndarray
    goal: np.ndarray
    coordinates: str
    plan: PlanResult
    roadmap: "MapRoadmap"
    repaired: int = 0
    timings: dict[str, float] = field(default_factory=dict)
    interpretation: Any = None

    @property
    def grid(self) -> Grid:
        """The original map."""
        return self.roadmap.grid

    @property
    def cost_map(self) -> np.ndarray | None:
        """float32 (H, W) cost map at the original resolution (None without one)."""
        return self.roadmap.cost_map()

    def summary(self) -> dict[str, Any]:
        """A JSON-ready dict: success, message, path (world and pixels), lengths (``length``
        in original-map pixels, ``length_m`` in metres), roadmap
        size, working scale, timings."""
        rm = self.roadmap
        return {
            "success": bool(self.success),
            "message": self.message,
            "planner": rm.planner,
            "coordinates": self.coordinates,
            "path": {"world": self.path_world.tolist(), "pixels": self.path_pixels.tolist()},
            "length": self.length_m / rm.grid.resolution if self.success else None,
            "length_m": self.length_m if self.success else None,
            "cost": self.cost if self.success else None,
            "repaired_segments": int(self.repaired),
            "grid_fallback": bool(self.success and rm.roadmap is not None and self.plan.planner == "astar"),
            "map": {"width": rm.grid.width, "height": rm.grid.height, "resolution": rm.grid.resolution,
                    "origin": list(rm.grid.origin), "hash": rm.map_hash},
            "working": {"width": rm.working.width, "height": rm.working.height,
                        "resolution": rm.working.resolution, "down": rm.resampling.down,
                        "up": rm.resampling.up},
            "roadmap": {"nodes": rm.roadmap.n_nodes if rm.roadmap else 0,
                        "edges": rm.roadmap.n_edges if rm.roadmap else 0},
            "instruction": rm.instruction,
            "model": rm.model_name,
            "interpretation": self.interpretation,
            "timings": {k: round(float(v), 3) for k, v in self.timings.items()},
        }


@dataclass(eq=False)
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
    _orig_maps: CollisionMaps | None = field(default=None, init=False, repr=False)
    _labels: np.ndarray | None = field(default=None, init=False, repr=False)
    _orig_cost: np.ndarray | None = field(default=None, init=False, repr=False)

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
        s = map_point(self.grid, start, "start", pixels=use_pixels)
        g = map_point(self.grid, goal, "goal", pixels=use_pixels)
        timings = dict(self.timings)

        def failure(message: str, plan: PlanResult | None = None) -> MapPlanResult:
            timings["query_ms"] = (time.perf_counter() - t0) * 1e3
            plan = plan or PlanResult.failure(self.planner, message)
            logger.info("no path: %s", message)
            return MapPlanResult(False, message, np.zeros((0, 2)), np.zeros((0, 2)), math.inf, math.inf,
                                 s, g, coords, plan, self, 0, timings, self.interpretation)

        join_s = self._join(s)
        join_g = self._join(g)
        for name, join in (("start", join_s), ("goal", join_g)):
            if join is None:
                return failure(f"no path: the {name} lies in free space that the working map "
                               f"({self.working.resolution:g} m/px) closes off within "
                               f"{MAX_JOIN_RADIUS} working px")
        (a_s, pre), (a_g, post) = join_s, join_g  # type: ignore[misc]
        plan = self._plan_working(a_s, a_g)
        if not plan.success:
            return failure(plan.message, plan)
        middle = self.resampling.to_original(plan.path)
        path = _dedupe(np.concatenate([pre[:-1], middle, post[::-1][1:]]))
        path[0], path[-1] = s, g
        path, repaired = self._verify(path)
        if path is None:
            return failure(f"no path: a segment collides with the original map after "
                           f"resampling and grid A* could not repair it ({repaired} repaired)", plan)
        world = self.grid.pixel_to_world(path)
        seg = np.diff(world, axis=0)
        length = float(np.hypot(seg[:, 0], seg[:, 1]).sum())
        cost_orig = self.cost_map() if self.planner != "prm" else None
        if cost_orig is None:
            cost = length
        else:
            cost = float(edge_weights(path[:-1], path[1:], cost_orig, floor=DEFAULT_FLOOR).sum()) * self.grid.resolution
        timings["query_ms"] = (time.perf_counter() - t0) * 1e3
        msg = f"path found: {len(path)} points, {length:.2f} m"
        if self.roadmap is not None and plan.planner == "astar":
            msg += f", by grid A* on the working map (the {self.roadmap.n_nodes}-node roadmap did not join them)"
        if repaired:
            msg += f", {repaired} segment(s) re-planned on the original map"
        return MapPlanResult(True, msg, world, path, length, cost, s, g, coords, plan, self, repaired, timings,
                             self.interpretation)

    def _join(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """(anchor working point, original-pixel polyline from ``p`` to the anchor), or None."""
        w = self.resampling.to_working(p)
        try:
            check_point(self.working.occupancy, w, "point")
            return w, p[None].copy()
        except PointError:
            pass
        down = self.resampling.down
        radius = 4 * down + 2
        while True:
            found = _grid_join(self.grid.occupancy, self.working.occupancy, self.resampling, p, radius)
            if found is not None:
                cells, anchor_cell = found
                anchor = np.array([anchor_cell[1] + 0.5, anchor_cell[0] + 0.5])
                line = np.concatenate([p[None], cells[:, ::-1] + 0.5, self.resampling.to_original(anchor)[None]])
                return anchor, _dedupe(line)
            if radius >= MAX_JOIN_RADIUS * down:
                return None
            radius = min(2 * radius, MAX_JOIN_RADIUS * down)

    def _plan_working(self, a: np.ndarray, b: np.ndarray) -> PlanResult:
        """Roadmap query on the working map; when the roadmap leaves two points of one free
        region unconnected, grid A* on the working map (same cost rule) answers instead."""
        if self.roadmap is None:
            return astar(self.working.occupancy, self.cost, a, b)
        plan = self.roadmap.query(a, b)
        if plan.success:
            return plan
        if self._labels is None:
            self._labels = ndimage.label(self.working.free)[0]  # 4-connected = 8 without corner cutting
        la, lb = self._labels[int(a[1]), int(a[0])], self._labels[int(b[1]), int(b[0])]
        if la != lb:
            return PlanResult.failure(
                self.planner, f"no path: start and goal are not connected on the working map "
                              f"({self.working.resolution:g} m/px; passages narrower than a working pixel "
                              "are closed, a smaller scale keeps more of them)", plan.nodes, plan.edges)
        policy = "igprm" if self.planner == "igprm" else "prm"
        logger.info("the roadmap left start and goal unconnected; grid A* on the working map")
        return astar(self.working.occupancy, self.cost if policy == "igprm" else None, a, b, policy=policy)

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
            piece = _repair(self.grid.occupancy, cost, path[i], path[i + 1], 4 * self.resampling.down + 4)
            if piece is None:
                return None, repaired
            repaired += 1
            pieces.append(piece[1:])
        fixed = np.concatenate(pieces)
        if not segments_free_fast(maps, fixed[:-1], fixed[1:]).all():
            return None, repaired
        logger.info("re-planned %d segment(s) on the original map", repaired)
        return fixed, repaired


def exact_maps(occupancy: np.ndarray) -> CollisionMaps:
    """:class:`~igprm.planning.collision.CollisionMaps` for exact segment checks only:
    the grid-line tables as :func:`~igprm.planning.collision.collision_maps` builds them,
    with a zero clearance (no quick accept), which skips the distance transform of the
    whole map (about 1 s at 17 Mpx) for the few segments of one path."""
    h, w = occupancy.shape
    pad = np.zeros((h + 2, w + 2), dtype=bool)
    pad[1:-1, 1:-1] = occupancy
    return CollisionMaps((h, w), pad, pad[:, :-1] | pad[:, 1:], pad[:-1, :] | pad[1:, :],
                         np.broadcast_to(np.float64(0.0), (h, w)))


def _dedupe(points: np.ndarray) -> np.ndarray:
    """``points`` without consecutive duplicates (float64 (N, 2), a copy)."""
    pts = np.asarray(points, dtype=np.float64)
    if len(pts) < 2:
        return pts.copy()
    keep = np.concatenate([[True], np.any(np.diff(pts, axis=0) != 0, axis=1)])
    return pts[keep].copy()


def _grid_graph(free: np.ndarray) -> csr_matrix:
    """8-connected graph over the cells of ``free`` (bool (h, w)); diagonal moves need both
    side cells free (no corner cutting); weights 1 and sqrt(2)."""
    h, w = free.shape
    idx = np.arange(h * w).reshape(h, w)
    src, dst, wt = [], [], []
    for dr, dc, length in ((0, 1, 1.0), (1, 0, 1.0), (1, 1, _SQRT2), (1, -1, _SQRT2)):
        ra, rb = slice(0, h - dr), slice(dr, h)
        ca, cb = (slice(0, w - dc), slice(dc, w)) if dc >= 0 else (slice(1, w), slice(0, w - 1))
        ok = free[ra, ca] & free[rb, cb]
        if dr and dc:
            ok &= free[ra, cb] & free[rb, ca]
        src.append(idx[ra, ca][ok])
        dst.append(idx[rb, cb][ok])
        wt.append(np.full(int(ok.sum()), length))
    s, d, ww = np.concatenate(src), np.concatenate(dst), np.concatenate(wt)
    return csr_matrix((ww, (s, d)), shape=(h * w, h * w))


def _grid_join(occ: np.ndarray, working_occ: np.ndarray, rs: Resampling, p: np.ndarray,
               radius: int) -> tuple[np.ndarray, tuple[int, int]] | None:
    """Shortest 8-connected path over free original cells within ``radius`` px of ``p``'s
    cell to the nearest cell whose working cell is free.

    Returns ((K, 2) original (row, col) cells from p's cell to that cell, working
    (row, col) of its (first) working cell), or None when no such cell is reachable in
    the window.
    """
    h, w = occ.shape
    r, c = int(p[1]), int(p[0])
    r0, r1, c0, c1 = max(0, r - radius), min(h, r + radius + 1), max(0, c - radius), min(w, c + radius + 1)
    free = ~occ[r0:r1, c0:c1]
    rows = np.arange(r0, r1) * rs.up // rs.down
    cols = np.arange(c0, c1) * rs.up // rs.down
    target = free & ~working_occ[rows[:, None], cols[None, :]]
    ww = c1 - c0
    src = (r - r0) * ww + (c - c0)
    dist, pred = dijkstra(_grid_graph(free), directed=False, indices=src, return_predecessors=True)
    dist = np.where(target.ravel(), dist, np.inf)
    best = int(np.argmin(dist))
    if not np.isfinite(dist[best]):
        return None
    chain = [best]
    while chain[-1] != src:
        chain.append(int(pred[chain[-1]]))
    cells = np.array(np.divmod(np.asarray(chain[::-1]), ww)).T + np.array([r0, c0])
    br, bc = cells[-1]
    return cells, (int(br * rs.up // rs.down), int(bc * rs.up // rs.down))


def _repair(occ: np.ndarray, cost: np.ndarray | None, a: np.ndarray, b: np.ndarray,
            margin: int) -> np.ndarray | None:
    """Grid A* from ``a`` to ``b`` (original px) on a window around them, then on one four
    times wider; None when both fail."""
    h, w = occ.shape
    for m in (margin, 4 * margin):
        x0 = max(0, int(min(a[0], b[0])) - m)
        x1 = min(w, int(max(a[0], b[0])) + m + 1)
        y0 = max(0, int(min(a[1], b[1])) - m)
        y1 = min(h, int(max(a[1], b[1])) + m + 1)
        off = np.array([x0, y0], dtype=np.float64)
        sub_cost = None if cost is None else cost[y0:y1, x0:x1]
        try:
            res = astar(occ[y0:y1, x0:x1], sub_cost, a - off, b - off,
                        policy="prm" if cost is None else "igprm")
        except PointError:
            return None
        if res.success:
            return res.path + off
    return None


# ------------------------------------------------------------------------- building
def _check_seed(seed: Any) -> int:
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError(f"seed must be an integer >= 0, got {seed!r}")
    return int(seed)


def build_map_roadmap(map_path_or_grid: Any, instruction: str | None = None, *, model: Any = "indoor",
                      cost: Any = None, nodes: int | None = None, seed: int = 0, planner: str = "igprm",
                      scale: float | None = None, density: float = DEFAULT_NODE_DENSITY,
                      k: int | None = DEFAULT_MAP_K, tile: int = DEFAULT_TILE, margin: int = DEFAULT_MARGIN,
                      force: bool = False, progress: bool = False) -> MapRoadmap:
    """Prepare a map for queries: load, resample, cost map, roadmap (module docstring).

    Args:
        map_path_or_grid: map_server YAML, bare occupancy image, ``.npy`` file, a
            :class:`Grid` or a bool (H, W) array.
        instruction: the sentence the path should honour; its cost map comes from ``model``.
        model: bundled model name, ``.pt`` checkpoint path, or a CostModel (used only with
            an instruction).
        cost: instead of an instruction, a cost map (float (H, W) in [0, 1] at the original
            resolution, or a file :func:`igprm.mapio.load_cost_map` reads).
        nodes: roadmap nodes; None sizes it by free area (``density`` nodes per free
            working px, see :func:`igprm.resample.node_count`).
        seed: roadmap seed (same seed, same roadmap).
        planner: "igprm" (cost-guided roadmap), "prm" (uniform, shortest) or "astar" (grid
            A* on the working map).
        scale: working pixel size in m/px; None: the model's training scale with an
            instruction, the map's own resolution with a cost map or none.
        k: neighbours per roadmap node.
        tile, margin: tiled prediction window and context (working px).
        force: plan even when the instruction looks unrelated or ambiguous
            (:func:`igprm.understanding.relevance.check_relevance`; skipped with a cost map).
        progress: show a progress bar while predicting tiles.

    Raises:
        MapError, CostMapError, ModelError, InstructionError, ParameterError: bad input.
        IrrelevantInstructionError, AmbiguousInstructionError (both InstructionError): the
            instruction was refused by the relevance check (unless ``force``).
    """
    t = time.perf_counter()
    _check_request(instruction, cost, planner, seed)
    grid, kind, label = load_planning_map(map_path_or_grid)
    load_ms = (time.perf_counter() - t) * 1e3
    return _prepare(grid, kind, label, instruction, model=model, cost=cost, nodes=nodes, seed=seed,
                    planner=planner, scale=scale, density=density, k=k, tile=tile, margin=margin,
                    force=force, progress=progress, load_ms=load_ms)


def _check_request(instruction: Any, cost: Any, planner: str, seed: Any) -> None:
    """Refuse contradictory or incomplete requests before any work is done."""
    if planner not in PLANNERS:
        raise ParameterError(f"unknown planner {planner!r}; expected one of {', '.join(PLANNERS)}")
    _check_seed(seed)
    if instruction is not None and cost is not None:
        raise ParameterError("give an instruction or a cost map, not both")
    if planner != "prm" and instruction is None and cost is None:
        raise ParameterError(f"planner {planner!r} needs an instruction (with a model) or a cost map; "
                             "use planner 'prm' for the plain shortest roadmap path")


def _prepare(grid: Grid, kind: str, label: str, instruction: str | None, *, model: Any, cost: Any,
             nodes: int | None, seed: int, planner: str, scale: float | None, density: float,
             k: int | None, tile: int, margin: int, force: bool, progress: bool, load_ms: float) -> MapRoadmap:
    """:func:`build_map_roadmap` on a loaded map (arguments checked by :func:`_check_request`)."""
    from igprm.mapio import load_cost_map, map_hash

    seed = int(seed)
    t = time.perf_counter()
    cost_orig = None
    if cost is not None:
        if isinstance(cost, (str, os.PathLike)):
            cost_orig = load_cost_map(cost, grid.shape)
        else:
            cost_orig = check_cost_map(cost, grid.shape)
    timings = {"load_ms": load_ms + (time.perf_counter() - t) * 1e3}

    cost_model, model_name, model_hash = None, None, None
    if instruction is not None:
        from igprm.embed import check_instruction

        instruction = check_instruction(instruction)
        t = time.perf_counter()
        cost_model, model_name = resolve_model(model)
        model_hash = model_fingerprint(cost_model)
        timings["model_ms"] = (time.perf_counter() - t) * 1e3
        if scale is None:
            scale = model_scale(cost_model)
    relevance = None
    if cost_model is not None and hasattr(cost_model, "interpret"):
        from igprm.understanding.relevance import check_relevance

        t = time.perf_counter()
        relevance = check_relevance(instruction, cost_model, force=force)  # refuses before any work
        timings["relevance_ms"] = (time.perf_counter() - t) * 1e3
    t = time.perf_counter()
    rs = choose_resampling(grid.resolution, scale)
    working_shape = rs.working_shape(grid.shape)
    check_map_size(working_shape, f"{label} at the working scale")
    working = resample_grid(grid, rs)
    work_cost = cost_to_working(cost_orig, rs) if cost_orig is not None else None
    timings["resample_ms"] = (time.perf_counter() - t) * 1e3
    if cost_model is not None:
        t = time.perf_counter()
        work_cost = predict_cost(cost_model, working, instruction, tile=tile, margin=margin, progress=progress)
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
    n = node_count(free, density) if nodes is None else nodes
    roadmap = None
    if planner != "astar":
        policy = check_policy(planner)
        roadmap = build_roadmap(working.occupancy, work_cost if policy == "igprm" else None, nodes=n,
                                policy=policy, seed=seed, k=k)
    timings["build_ms"] = (time.perf_counter() - t) * 1e3
    logger.info("%s: %dx%d px at %g m/px -> working %dx%d at %g m/px, %s", label, grid.width, grid.height,
                grid.resolution, working.width, working.height, working.resolution,
                f"{n} nodes" if roadmap is not None else "grid A*")
    return MapRoadmap(grid, rs, work_cost, roadmap, planner, map_hash(grid), instruction, model_name,
                      model_hash, "model" if cost_model is not None else ("cost map" if cost_orig is not None
                                                                          else None),
                      default_pixels(kind), seed, int(n) if roadmap is not None else 0, timings,
                      working, interpretation)


def plan_on_map(map_path_or_grid: Any, start: Any, goal: Any, instruction: str | None = None, *,
                model: Any = "indoor", cost: Any = None, nodes: int | None = None, seed: int = 0,
                pixels: bool | None = None, planner: str = "igprm", scale: float | None = None,
                density: float = DEFAULT_NODE_DENSITY, k: int | None = DEFAULT_MAP_K,
                tile: int = DEFAULT_TILE, margin: int = DEFAULT_MARGIN, force: bool = False,
                progress: bool = False) -> MapPlanResult:
    """Plan one path on a map: :func:`build_map_roadmap` then :meth:`MapRoadmap.query`.

    ``start``, ``goal``: (x, y) in world metres, or original-map pixels with
    ``pixels=True`` (None: world for YAML files and Grids, pixels for images and arrays).
    Returns a :class:`MapPlanResult`; ``success`` False (not an exception) when start and
    goal are valid but not connected. Other arguments: see :func:`build_map_roadmap`.
    """
    t0 = time.perf_counter()
    _check_request(instruction, cost, planner, seed)
    grid, kind, label = load_planning_map(map_path_or_grid)
    use_pixels = default_pixels(kind) if pixels is None else bool(pixels)
    map_point(grid, start, "start", pixels=use_pixels)  # fail fast, before the model and roadmap
    map_point(grid, goal, "goal", pixels=use_pixels)
    load_ms = (time.perf_counter() - t0) * 1e3
    prepared = _prepare(grid, kind, label, instruction, model=model, cost=cost, nodes=nodes, seed=seed,
                        planner=planner, scale=scale, density=density, k=k, tile=tile, margin=margin,
                        force=force, progress=progress, load_ms=load_ms)
    result = prepared.query(start, goal, pixels=use_pixels)
    result.timings["total_ms"] = (time.perf_counter() - t0) * 1e3
    return result
