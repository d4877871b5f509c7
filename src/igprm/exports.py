"""Results in the formats robot software reads: nav_msgs/Path (YAML or JSON), GeoJSON, a
Nav2 cost-filter mask (a map_server YAML + PGM pair), and for named regions a Nav2 keepout
mask (:func:`write_keepout_mask`) and GeoJSON of the regions with the path
(:func:`regions_geojson`); see docs/regions.md.

Paths here are **world** points: (N, 2) metres in the map frame of the map YAML's
``origin`` (convert planner pixels with :meth:`igprm.grid.Grid.pixel_to_world`).

nav_msgs/Path
    A plain dict shaped as ``ros2 topic echo`` prints the message (and as ``ros2 topic pub``
    accepts it as YAML): ``header`` {``stamp`` {``sec``, ``nanosec``}, ``frame_id``} and
    ``poses``, a list of geometry_msgs/PoseStamped, each with the path's header. The yaw of
    pose ``i`` is the heading ``atan2(dy, dx)`` of the segment leaving it; the last pose keeps
    the yaw of the segment before it, a single-pose path gets yaw 0, and a zero-length
    segment keeps the previous yaw (0 at the start). Orientation is the unit quaternion
    ``(0, 0, sin(yaw / 2), cos(yaw / 2))``.

GeoJSON
    A FeatureCollection (RFC 7946) with a LineString of the path and Point features for the
    start and goal. The coordinates are **local map-frame metres, not WGS84 longitude and
    latitude**; no ``crs`` member is written (RFC 7946 removed it), the frame is named in
    each feature's ``properties`` instead. A one-point path gives a LineString that repeats
    the point, since a LineString needs two positions.

Nav2 cost mask (mode ``scale``, ``negate 0``)
    Cell value ``v`` (the OccupancyGrid value Nav2 will see) for cost ``c`` in [0, 1]:
    ``v = 100`` on obstacle cells, else ``v = min(floor(100 c + 0.5), 99)``: free cells stay
    below lethal so that the mask's obstacles are exactly the map's. The PGM pixel is
    ``p = floor(2.55 (100 - v) + 0.5)``, the grey level Nav2's own map_saver writes for ``v``
    in scale mode. nav2_map_server reads it back (``nav2_map_server/src/map_io.cpp``,
    ``loadMapFromFile``, MapMode::Scale) as ``occ = 1 - p / 255`` and
    ``v = 100 if occ > occupied_thresh``, ``0 if occ < free_thresh``, else
    ``rint((occ - free_thresh) / (occupied_thresh - free_thresh) * 100)``; with the written
    thresholds 0.001 / 0.999 that returns every ``v`` in 0..100 exactly (white is free and
    black occupied under every map_server variant; checked for all 101 values by the tests).
    Nav2 costs from ``v``: costmap filters (KeepoutFilter, via ``Costmap2D(OccupancyGrid)``)
    use ``round(254 v / 100)``: 0..251 for free cells, 254 (lethal) on obstacles; a static
    layer with ``trinary_costmap: false`` uses ``int(254 v / lethal_cost_threshold)`` below
    the threshold (0..251) and 254 at or above it (default threshold 100). 253 (inscribed)
    only comes from inflation; 255 (unknown) never occurs. See docs/nav2.md.

Nav2 speed mask (:func:`write_speed_mask`, SpeedFilter type 1)
    The same YAML and grey levels, the value ``v`` being a speed limit in percent of the
    maximum (1..100) and 0 where there is none. Nav2's SpeedFilter reads ``v * multiplier +
    base`` (CostmapFilterInfoServer: ``type: 1``, ``base: 0.0``, ``multiplier: 1.0``), 0 as
    no limit and -1 (unknown) as invalid; :func:`load_nav2_mask` with ``kind="speed"``
    decodes a mask the same way.
"""

from __future__ import annotations

import json
import logging
import math
import os
import re
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from igprm.costmap import check_cost_map
from igprm.errors import CostMapError, MapError, ParameterError, PointError, RegionError
from igprm.grid import Grid
from igprm.mapio import read_map_values, write_pgm

logger = logging.getLogger(__name__)

PathLike = str | os.PathLike[str]

#: Path file formats and the suffixes that select them.
PATH_FORMATS: dict[str, tuple[str, ...]] = {
    "yaml": (".yaml", ".yml"),
    "json": (".json",),
    "geojson": (".geojson",),
}

#: Thresholds written into a mask YAML (see the module docstring).
MASK_FREE_THRESH = 0.001
MASK_OCCUPIED_THRESH = 0.999
#: Largest mask value of a free cell (one below lethal).
MASK_MAX_FREE = 99
#: Nav2 costmap values (nav2_costmap_2d/cost_values.hpp).
NAV2_FREE, NAV2_INSCRIBED, NAV2_LETHAL, NAV2_UNKNOWN = 0, 253, 254, 255
#: Consumers whose value -> cost conversion :func:`nav2_costs` reproduces.
NAV2_CONSUMERS: tuple[str, ...] = ("filter", "static_layer")
#: The PGM grey level of each mask value 0..100 (:func:`mask_values_to_pixels`' formula).
_MASK_GREY = np.floor(2.55 * (100.0 - np.arange(101, dtype=np.float64)) + 0.5).astype(np.uint8)
#: Cells per block when a cost map becomes mask pixels: the float64 temporaries stay a few
#: megabytes on any map (a 17.6 Mpx map whole took 140 MB per temporary, and longer).
MASK_BLOCK_CELLS = 1 << 18
#: Strings PyYAML writes plain and unchanged (a conservative subset: a frame id or a file
#: name that no YAML 1.1 resolver reads as a number, bool, null or date); others go
#: through PyYAML itself.
_PLAIN_FRAME = re.compile(r"[A-Za-z_][A-Za-z0-9_/]{0,39}")
_PLAIN_FILE = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]{0,59}\.pgm")
_YAML_WORDS = frozenset({"yes", "no", "true", "false", "on", "off", "null", "y", "n"})
#: PyYAML's line width: a longer line might be folded, so the template gives way to PyYAML.
_YAML_WIDTH = 80


# --------------------------------------------------------------------------- paths
def _check_path(path_world: Any) -> np.ndarray:
    """A path as float64 (N, 2), N >= 1, finite; PointError otherwise."""
    try:
        pts = np.asarray(path_world, dtype=np.float64)
    except (TypeError, ValueError):
        raise PointError("path must be an (N, 2) array of (x, y) world points in metres") from None
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise PointError(f"path must be an (N, 2) array of (x, y) world points in metres, got shape {pts.shape}")
    if len(pts) == 0:
        raise PointError("path is empty: a path needs at least one point (x, y)")
    if not np.all(np.isfinite(pts)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(pts), axis=1))[0])
        raise PointError(f"path point {bad} is not finite: ({pts[bad, 0]}, {pts[bad, 1]})")
    return pts


def path_yaws(path_world: Any) -> np.ndarray:
    """float64 (N,) yaw in radians of each pose of a world path (N, 2) (module rule)."""
    pts = _check_path(path_world)
    n = len(pts)
    yaws = np.zeros(n)
    prev = 0.0
    for i in range(n - 1):
        dx, dy = pts[i + 1] - pts[i]
        if dx != 0.0 or dy != 0.0:
            prev = math.atan2(dy, dx)
        yaws[i] = prev
    yaws[n - 1] = prev
    return yaws


def _stamp(stamp: float | None) -> dict[str, int]:
    if stamp is None:
        return {"sec": 0, "nanosec": 0}
    try:
        t = float(stamp)
    except (TypeError, ValueError):
        raise ParameterError(f"stamp must be seconds (a number >= 0) or None, got {stamp!r}") from None
    if not math.isfinite(t) or t < 0:
        raise ParameterError(f"stamp must be seconds (a finite number >= 0) or None, got {stamp!r}")
    sec = math.floor(t)
    nanosec = int(round((t - sec) * 1e9))
    if nanosec >= 1_000_000_000:
        sec, nanosec = sec + 1, nanosec - 1_000_000_000
    return {"sec": int(sec), "nanosec": nanosec}


def _frame(frame_id: Any) -> str:
    if not isinstance(frame_id, str) or not frame_id.strip():
        raise ParameterError(f"frame_id must be a non-empty string, got {frame_id!r}")
    return frame_id


def path_to_nav_msgs(path_world: Any, *, frame_id: str = "map", stamp: float | None = None,
                     z: float = 0.0) -> dict[str, Any]:
    """A world path (N, 2) in metres as a nav_msgs/Path dict (see the module docstring).

    Args:
        path_world: (N, 2) points (x, y) in metres in ``frame_id``, N >= 1.
        frame_id: the TF frame of the points (the map YAML's frame, usually "map").
        stamp: header time in seconds; None gives time 0, which tf2 reads as "the latest
            transform", and keeps the output deterministic.
        z: height of every pose in metres.

    Raises:
        PointError: empty, wrongly shaped or non-finite path.
        ParameterError: bad frame_id, stamp or z.
    """
    pts = _check_path(path_world)
    frame = _frame(frame_id)
    try:
        zz = float(z)
    except (TypeError, ValueError):
        raise ParameterError(f"z must be a number of metres, got {z!r}") from None
    if not math.isfinite(zz):
        raise ParameterError(f"z must be finite, got {z!r}")
    header = {"stamp": _stamp(stamp), "frame_id": frame}
    poses = []
    for (x, y), yaw in zip(pts.tolist(), path_yaws(pts).tolist()):
        poses.append({
            "header": {"stamp": dict(header["stamp"]), "frame_id": frame},
            "pose": {
                "position": {"x": float(x), "y": float(y), "z": zz},
                "orientation": {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2.0), "w": math.cos(yaw / 2.0)},
            },
        })
    return {"header": header, "poses": poses}


def nav_msgs_yaml(doc: Mapping[str, Any]) -> str:
    """The YAML text of a :func:`path_to_nav_msgs` dict: exactly what
    ``yaml.safe_dump(doc, sort_keys=False, default_flow_style=False)`` writes (tested), each
    pose from one template instead of PyYAML's per-node emitter (about 1 ms instead of
    70 for a 50-pose path), PyYAML not even imported for a plain frame id such as ``map``.
    A frame id that PyYAML might not write plain and unchanged, or a header of another
    shape, falls back to PyYAML itself."""
    header = doc["header"]
    head = _header_yaml(header)
    if head is None or any(pose["header"] != header for pose in doc["poses"]):
        import yaml

        return yaml.safe_dump(doc, sort_keys=False, default_flow_style=False)
    lines = head.splitlines()
    pose_head = "- header:\n" + "".join("  " + line + "\n" for line in lines[1:]) + "  pose:\n    position:\n"
    parts = [head, "poses:\n"] if doc["poses"] else [head, "poses: []\n"]
    for pose in doc["poses"]:
        p, o = pose["pose"]["position"], pose["pose"]["orientation"]
        parts.append(f"{pose_head}      x: {_yaml_float(p['x'])}\n      y: {_yaml_float(p['y'])}\n"
                     f"      z: {_yaml_float(p['z'])}\n    orientation:\n      x: {_yaml_float(o['x'])}\n"
                     f"      y: {_yaml_float(o['y'])}\n      z: {_yaml_float(o['z'])}\n"
                     f"      w: {_yaml_float(o['w'])}\n")
    return "".join(parts)


def _header_yaml(header: Any) -> str | None:
    """PyYAML's block text of ``{"header": header}`` for a std_msgs/Header dict with int
    stamps and a plain frame id (:data:`_PLAIN_FRAME`), or None for any other header."""
    if not isinstance(header, dict) or list(header) != ["stamp", "frame_id"]:
        return None
    stamp, frame = header["stamp"], header["frame_id"]
    if (not isinstance(stamp, dict) or list(stamp) != ["sec", "nanosec"]
            or any(type(stamp[k]) is not int for k in stamp)):
        return None
    if not isinstance(frame, str) or not _PLAIN_FRAME.fullmatch(frame) or frame.lower() in _YAML_WORDS:
        return None
    return f"header:\n  stamp:\n    sec: {stamp['sec']}\n    nanosec: {stamp['nanosec']}\n  frame_id: {frame}\n"


def _yaml_float(value: float) -> str:
    """A finite float as PyYAML's SafeRepresenter writes it (``repr``, lower case, with
    ``.0`` before an exponent that has no decimal point)."""
    text = repr(float(value)).lower()
    if "." not in text and "e" in text:
        text = text.replace("e", ".0e", 1)
    return text


def path_to_geojson(path_world: Any, *, properties: Mapping[str, Any] | None = None,
                    frame_id: str = "map") -> dict[str, Any]:
    """A world path (N, 2) in metres as a GeoJSON FeatureCollection (see the module docstring).

    Features: the LineString (``role`` "path", ``length_m``), then Point ``start`` and Point
    ``goal``. ``properties`` (JSON-serialisable) are added to every feature; each also
    carries ``frame_id`` and ``units`` "m" because the coordinates are local, not WGS84.
    """
    pts = _check_path(path_world)
    frame = _frame(frame_id)
    extra = dict(properties or {})
    try:
        json.dumps(extra)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"properties must be JSON-serialisable: {exc}") from exc
    coords = pts.tolist()
    line = coords if len(coords) >= 2 else coords * 2
    seg = np.diff(pts, axis=0)
    length = float(np.hypot(seg[:, 0], seg[:, 1]).sum())

    def feature(geometry: dict[str, Any], role: str, **more: Any) -> dict[str, Any]:
        props = {**extra, "role": role, "frame_id": frame, "units": "m", **more}
        return {"type": "Feature", "geometry": geometry, "properties": props}

    return {
        "type": "FeatureCollection",
        "features": [
            feature({"type": "LineString", "coordinates": line}, "path", length_m=length),
            feature({"type": "Point", "coordinates": coords[0]}, "start"),
            feature({"type": "Point", "coordinates": coords[-1]}, "goal"),
        ],
    }


def path_format(out_path: PathLike, format: str | None = None) -> str:
    """The path file format: ``format`` if given, else the one its suffix names."""
    if format is not None:
        fmt = str(format).lower()
        if fmt not in PATH_FORMATS:
            raise ParameterError(f"unknown path format {format!r}; expected one of {', '.join(PATH_FORMATS)}")
        return fmt
    suffix = Path(out_path).suffix.lower()
    for fmt, suffixes in PATH_FORMATS.items():
        if suffix in suffixes:
            return fmt
    known = ", ".join(s for group in PATH_FORMATS.values() for s in group)
    raise ParameterError(f"cannot tell the path format from {str(out_path)!r}: use a suffix "
                         f"({known}) or pass format=")


def write_path(path_world: Any, out_path: PathLike, *, format: str | None = None,
               frame_id: str = "map", stamp: float | None = None, z: float = 0.0) -> Path:
    """Write a world path (N, 2) in metres to ``out_path`` and return that path.

    ``format``: "yaml" or "json" (the nav_msgs/Path dict of :func:`path_to_nav_msgs`) or
    "geojson" (:func:`path_to_geojson`; ``stamp`` and ``z`` unused); None picks it from the
    suffix (.yaml/.yml, .json, .geojson). Folders are created.
    """
    fmt = path_format(out_path, format)
    n = len(_check_path(path_world))
    if fmt == "geojson":
        doc = path_to_geojson(path_world, frame_id=frame_id)
    else:
        doc = path_to_nav_msgs(path_world, frame_id=frame_id, stamp=stamp, z=z)
    out = Path(out_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    if fmt == "yaml":
        text = nav_msgs_yaml(doc)
    else:
        text = json.dumps(doc, indent=2) + "\n"
    out.write_text(text, encoding="utf-8")
    logger.info("wrote %d-pose path to %s (%s)", n, out, fmt)
    return out


# ----------------------------------------------------------------------- Nav2 mask
def _check_occupancy(occupancy: Any, shape: tuple[int, int]) -> np.ndarray:
    try:
        occ = np.asarray(occupancy)
    except (TypeError, ValueError) as exc:
        raise MapError(f"occupancy must be a bool (H, W) array: {exc}") from exc
    if occ.shape != shape:
        raise MapError(f"occupancy has shape {occ.shape}, the cost map has {shape}")
    if occ.dtype != bool:
        if not np.issubdtype(occ.dtype, np.number) or not np.all(np.isin(occ, (0, 1))):
            raise MapError("occupancy must be bool (True = obstacle) or hold only 0 and 1")
        occ = occ != 0
    return occ


def cost_to_mask_values(cost: Any, occupancy: Any | None = None) -> np.ndarray:
    """uint8 (H, W) OccupancyGrid values 0..100 of a cost map (image row order).

    ``v = min(floor(100 c + 0.5), 99)`` on free cells, 100 on ``occupancy`` (bool (H, W),
    True = obstacle) cells. Raises CostMapError / MapError for bad inputs.
    """
    c = check_cost_map(cost)
    occ = None if occupancy is None else _check_occupancy(occupancy, c.shape)
    return _cost_blocks(c, occ, grey=False)


def _cost_blocks(cost: np.ndarray, occupancy: np.ndarray | None, *, grey: bool) -> np.ndarray:
    """uint8 (H, W): the mask values of a checked float32 cost map (``grey`` False), or
    their PGM grey levels (``grey`` True), obstacle cells of the bool ``occupancy`` (or
    none) at value 100 / grey 0. The float64 formulas of :func:`cost_to_mask_values` and
    :func:`mask_values_to_pixels`, evaluated in place on blocks of
    :data:`MASK_BLOCK_CELLS` cells: the same bytes as on the whole array at once."""
    h, w = cost.shape
    out = np.empty((h, w), dtype=np.uint8)
    rows = max(1, MASK_BLOCK_CELLS // max(w, 1))
    buf = np.empty((min(rows, h), w), dtype=np.float64)
    for r0 in range(0, h, rows):
        c = cost[r0:r0 + rows]
        b = buf[:len(c)]
        np.multiply(c, 100.0, out=b, dtype=np.float64)  # float64 arithmetic, as c.astype(np.float64) * 100
        b += 0.5
        np.floor(b, out=b)
        np.minimum(b, MASK_MAX_FREE, out=b)
        if grey:  # floor(2.55 (100 - v) + 0.5)
            np.subtract(100.0, b, out=b)
            b *= 2.55
            b += 0.5
            np.floor(b, out=b)
        block = out[r0:r0 + rows]
        block[...] = b
        if occupancy is not None:
            np.putmask(block, occupancy[r0:r0 + rows], 0 if grey else 100)
    return out


def mask_values_to_pixels(values: Any) -> np.ndarray:
    """uint8 (H, W) PGM grey levels ``floor(2.55 (100 - v) + 0.5)`` for values 0..100."""
    v = np.asarray(values)
    if v.ndim != 2 or not np.issubdtype(v.dtype, np.integer) or v.size == 0:
        raise MapError(f"mask values must be a non-empty integer (H, W) array, got {v.dtype} {v.shape}")
    if v.min() < 0 or v.max() > 100:
        raise MapError(f"mask values must lie in 0..100, found range [{int(v.min())}, {int(v.max())}]")
    return _MASK_GREY[v]


def cost_to_nav2_mask(cost: Any, occupancy: Any | None = None) -> np.ndarray:
    """uint8 (H, W) PGM pixels of a Nav2 cost mask (mode scale, negate 0; module docstring).

    Args:
        cost: float (H, W) in [0, 1], 1 = avoid.
        occupancy: bool (H, W), True = obstacle (written lethal, value 100), or None.

    Returns:
        Grey levels 0..255 that nav2_map_server turns into the OccupancyGrid values of
        :func:`cost_to_mask_values` when read with the thresholds of :func:`write_nav2_mask`.
    """
    c = check_cost_map(cost)
    occ = None if occupancy is None else _check_occupancy(occupancy, c.shape)
    return _cost_blocks(c, occ, grey=True)


def nav2_costs(values: Any, consumer: str = "filter", *, lethal_cost_threshold: int = 100) -> np.ndarray:
    """uint8 Nav2 costmap costs for OccupancyGrid values (int array, -1 unknown, 0..100).

    ``consumer``: "filter" (KeepoutFilter: ``round(254 v / 100)``, unknown -> 255) or
    "static_layer" (StaticLayer with ``trinary_costmap: false``, ``track_unknown_space:
    true``: 254 at ``v >= lethal_cost_threshold``, else ``int(254 v / threshold)``, unknown
    -> 255). Mirrors nav2_costmap_2d so the numbers in docs/nav2.md can be checked.
    """
    if consumer not in NAV2_CONSUMERS:
        raise ParameterError(f"unknown consumer {consumer!r}; expected one of {', '.join(NAV2_CONSUMERS)}")
    v = np.asarray(values)
    if not np.issubdtype(v.dtype, np.integer):
        raise MapError(f"OccupancyGrid values must be integers, got dtype {v.dtype}")
    if v.size and (v.min() < -1 or v.max() > 100):
        raise MapError(f"OccupancyGrid values must lie in -1..100, found range [{int(v.min())}, {int(v.max())}]")
    thr = int(lethal_cost_threshold)
    if not 1 <= thr <= 100:
        raise ParameterError(f"lethal_cost_threshold must lie in 1..100, got {lethal_cost_threshold!r}")
    vf = v.astype(np.float64)
    if consumer == "filter":
        out = np.floor(vf * NAV2_LETHAL / 100.0 + 0.5)
    else:
        out = np.where(vf >= thr, NAV2_LETHAL, np.trunc(vf / thr * NAV2_LETHAL))
    out = np.where(v == -1, NAV2_UNKNOWN, out)
    return out.astype(np.uint8)


def _write_mask(out: Path, pixels: np.ndarray, grid: Grid) -> Path:
    """Write a mask image (uint8 (H, W) pixels, beside ``out`` as PGM) and its map_server
    YAML ``out`` (mode scale, the mask thresholds, every key Nav2 requires); returns the
    image path."""
    image_path = out.with_suffix(".pgm")
    out.parent.mkdir(parents=True, exist_ok=True)
    write_pgm(image_path, pixels)
    out.write_text(mask_yaml(image_path.name, grid), encoding="utf-8")
    return image_path


def mask_yaml(image: str, grid: Grid) -> str:
    """The map_server YAML of a mask image named ``image`` on ``grid``: byte for byte what
    ``yaml.safe_dump(meta, sort_keys=False, default_flow_style=None)`` writes for it
    (tested), from a template when the name is plain and no line is longer than PyYAML's
    width, else by PyYAML."""
    meta = {
        "image": image,
        "mode": "scale",
        "resolution": float(grid.resolution),
        "origin": [float(v) for v in grid.origin],
        "negate": 0,
        "occupied_thresh": MASK_OCCUPIED_THRESH,
        "free_thresh": MASK_FREE_THRESH,
    }
    if _PLAIN_FILE.fullmatch(image):
        origin = ", ".join(_yaml_float(v) for v in meta["origin"])
        text = (f"image: {image}\nmode: scale\nresolution: {_yaml_float(meta['resolution'])}\n"
                f"origin: [{origin}]\nnegate: 0\noccupied_thresh: {_yaml_float(MASK_OCCUPIED_THRESH)}\n"
                f"free_thresh: {_yaml_float(MASK_FREE_THRESH)}\n")
        if max(len(line) for line in text.splitlines()) <= _YAML_WIDTH:
            return text
    import yaml

    return yaml.safe_dump(meta, sort_keys=False, default_flow_style=None)


def write_nav2_mask(cost: Any, grid: Grid, yaml_path: PathLike) -> Path:
    """Write a cost map as a Nav2 filter mask: ``yaml_path`` and a binary PGM beside it.

    The YAML carries the grid's resolution and origin, ``mode: scale``, ``negate: 0``,
    ``free_thresh`` 0.001 and ``occupied_thresh`` 0.999; cells that are obstacles in
    ``grid`` get value 100 (see the module docstring). ``igprm.load_map`` reads it back with
    the same obstacles, :func:`load_nav2_mask` with the cost within 0.01.

    Args:
        cost: float (H, W) in [0, 1], same shape as ``grid``.
        grid: the map the cost belongs to.
        yaml_path: output path ending in .yaml or .yml; folders are created.

    Returns:
        The YAML path.
    """
    if not isinstance(grid, Grid):
        raise MapError(f"grid must be an igprm Grid, got {type(grid).__name__}")
    c = check_cost_map(cost)
    if c.shape != grid.shape:
        raise CostMapError(f"cost map has shape {c.shape}, the map has shape {grid.shape}")
    out = Path(yaml_path)
    if out.suffix.lower() not in (".yaml", ".yml"):
        raise ParameterError(f"yaml_path must end in .yaml or .yml, got {out}")
    image_path = _write_mask(out, _cost_blocks(c, grid.occupancy, grey=True), grid)
    logger.info("wrote Nav2 cost mask %s + %s (%dx%d)", out, image_path.name, grid.width, grid.height)
    return out


#: Kinds of mask :func:`load_nav2_mask` decodes.
MASK_KINDS: tuple[str, ...] = ("cost", "speed")
#: Nav2 costmap filter types (nav2_costmap_2d/costmap_filters/filter_values.hpp).
SPEED_FILTER_PERCENT, SPEED_FILTER_ABSOLUTE = 1, 2
#: SpeedFilter: mask value 0 is "no limit", -1 (unknown) is refused; and the limit it
#: publishes for "no limit" (nav2_msgs/SpeedLimit: 0 = no limit).
SPEED_MASK_NO_LIMIT, SPEED_MASK_UNKNOWN, NO_SPEED_LIMIT = 0, -1, 0.0


def speed_limits_of(values: Any, *, base: float = 0.0, multiplier: float = 1.0,
                    percentage: bool = True) -> np.ndarray:
    """float32 speed limits Nav2's SpeedFilter decodes from OccupancyGrid mask values (int,
    -1..100), with the CostmapFilterInfoServer's ``base`` and ``multiplier`` and its type
    (``percentage``: type 1, percent of the maximum; else type 2, m/s).

    Value 0 -> :data:`NO_SPEED_LIMIT` (0.0: no limit); -1 (unknown, which the filter
    reports as invalid and ignores) -> NaN; else ``v * multiplier + base``, and a limit
    out of [0, 100] percent (type 1) or below 0 m/s (type 2) -> 0.0, no limit, as the
    filter does (nav2_costmap_2d/plugins/costmap_filters/speed_filter.cpp,
    ``getSpeedLimitAtPose``)."""
    v = np.asarray(values)
    if not np.issubdtype(v.dtype, np.integer):
        raise MapError(f"OccupancyGrid values must be integers, got dtype {v.dtype}")
    limit = v.astype(np.float64) * float(multiplier) + float(base)
    bad = (limit < 0.0) | (limit > 100.0) if percentage else limit < 0.0
    limit = np.where(bad, NO_SPEED_LIMIT, limit)
    limit = np.where(v == SPEED_MASK_NO_LIMIT, NO_SPEED_LIMIT, limit)
    return np.where(v == SPEED_MASK_UNKNOWN, np.nan, limit).astype(np.float32)


def load_nav2_mask(yaml_path: PathLike, kind: str = "cost", *, base: float = 0.0, multiplier: float = 1.0,
                   percentage: bool = True) -> np.ndarray:
    """float32 (H, W) from a mask YAML, read as nav2_map_server reads it.

    ``kind="cost"`` (default): ``cost = v / 100`` of the OccupancyGrid values (obstacles
    read 1.0; unknown cells, which igprm's masks never contain, also read 1.0); inverse of
    :func:`write_nav2_mask` within 0.01 on free cells.

    ``kind="speed"``: the speed limits Nav2's SpeedFilter takes from the mask
    (:func:`speed_limits_of` with ``base``, ``multiplier`` and ``percentage``, the
    CostmapFilterInfoServer's parameters: type 1, base 0, multiplier 1 for the masks
    :func:`write_speed_mask` writes): percent of the maximum speed, 0.0 = no limit.

    Raises MapError for unreadable or malformed files, ParameterError for an unknown kind.
    """
    if kind not in MASK_KINDS:
        raise ParameterError(f"unknown mask kind {kind!r}; expected one of {', '.join(MASK_KINDS)}")
    values, meta = read_map_values(Path(yaml_path))
    if kind == "speed":
        return speed_limits_of(values, base=base, multiplier=multiplier, percentage=percentage)
    unknown = values < 0
    if unknown.any():
        logger.warning("%s: %d unknown cell(s) read as cost 1", yaml_path, int(unknown.sum()))
    cost = np.where(unknown, 100, values).astype(np.float32) / 100.0
    return cost


def write_speed_mask(yaml_path: PathLike, grid: Grid, percent: Any) -> Path:
    """Write a Nav2 SpeedFilter mask (filter type 1, percent): ``yaml_path`` and a PGM beside it.

    ``percent``: int (H, W) of ``grid``'s shape, the speed limit of each cell in percent of
    the maximum, 1..100, and 0 where there is no limit. The cell's OccupancyGrid value is
    the percent itself (the PGM grey level of :func:`mask_values_to_pixels`, the YAML of
    :func:`write_nav2_mask`: mode scale, thresholds 0.001 / 0.999, which map_server reads
    back exactly), so with a CostmapFilterInfoServer of ``type: 1``, ``base: 0.0``,
    ``multiplier: 1.0`` Nav2 limits the speed to the written percent and lifts the limit on
    0 (docs/nav2.md). :func:`load_nav2_mask` with ``kind="speed"`` reads it back.

    Returns:
        The YAML path.
    """
    if not isinstance(grid, Grid):
        raise MapError(f"grid must be an igprm Grid, got {type(grid).__name__}")
    out = Path(yaml_path)
    if out.suffix.lower() not in (".yaml", ".yml"):
        raise ParameterError(f"yaml_path must end in .yaml or .yml, got {out}")
    v = np.asarray(percent)
    if v.shape != grid.shape:
        raise MapError(f"speed mask has shape {v.shape}, the map has shape {grid.shape}")
    if not np.issubdtype(v.dtype, np.integer) or (v.size and (v.min() < 0 or v.max() > 100)):
        raise MapError("speed mask values must be whole percents 0..100 (0 = no limit)")
    image_path = _write_mask(out, mask_values_to_pixels(v.astype(np.int64)), grid)
    logger.info("wrote Nav2 speed mask %s + %s (%d limited cells)", out, image_path.name, int((v > 0).sum()))
    return out


# ---------------------------------------------------------------------- named regions
def keepout_masks(grid: Grid, regions: Any, names: Any = None) -> dict[str, np.ndarray]:
    """bool (H, W) cell masks of ``grid`` (True where the cell centre lies inside) of the
    regions ``names`` to keep out (every region when None; looked up as
    :meth:`igprm.regions.Regions.get` does).

    Raises:
        MapError, ParameterError: not a Grid, not Regions, no name given.
        RegionError: an unknown name, or a region that covers no cell of the map.
    """
    from igprm.regions import Regions

    if not isinstance(grid, Grid):
        raise MapError(f"grid must be an igprm Grid, got {type(grid).__name__}")
    if not isinstance(regions, Regions):
        raise ParameterError(f"regions must be igprm Regions, got {type(regions).__name__}")
    if isinstance(names, str):
        names = [names]
    masks = regions.masks(grid, None if names is None else list(names))
    if not masks:
        raise ParameterError("names is empty: give at least one region to keep out")
    empty = [name for name, mask in masks.items() if not mask.any()]
    if empty:
        raise RegionError(f"region {empty[0]!r} covers no cell of the map: nothing to keep out")
    return masks


def keepout_values(masks: Mapping[str, np.ndarray]) -> np.ndarray:
    """uint8 (H, W) OccupancyGrid values of a keepout mask (image row order): 100 (lethal)
    in any of ``masks`` (:func:`keepout_masks`), 0 elsewhere."""
    union = np.logical_or.reduce([np.asarray(m, dtype=bool) for m in masks.values()])
    return np.where(union, 100, 0).astype(np.uint8)


def write_keepout_mask(yaml_path: PathLike, grid: Grid, regions: Any,
                       names: Any = None) -> Path:
    """Write the named regions as a Nav2 keepout filter mask: ``yaml_path``, a PGM beside it
    and a names table ``<stem>.names.yaml``.

    Cells of ``grid`` whose centre lies in one of the regions ``names`` (every region when
    None; looked up as :meth:`igprm.regions.Regions.get` does) get OccupancyGrid value 100
    (black, lethal: the KeepoutFilter keeps the robot out), every other cell 0 (white). The
    YAML is the one :func:`write_nav2_mask` writes (mode scale, thresholds 0.001 / 0.999),
    so ``igprm.load_map`` reads the zones as obstacles and :func:`igprm.load_regions` reads
    them back as named regions (regions that touch merge into one zone named
    ``"a+b"``; a warning says so).

    Returns:
        The YAML path.
    """
    from igprm.regions.raster import NAMES_SUFFIX, keepout_components

    out = Path(yaml_path)
    if out.suffix.lower() not in (".yaml", ".yml"):
        raise ParameterError(f"yaml_path must end in .yaml or .yml, got {out}")
    masks = keepout_masks(grid, regions, names)
    values = keepout_values(masks)
    labels, count = keepout_components(values == 100)
    members: dict[int, list[str]] = {n: [] for n in range(1, count + 1)}
    for name, mask in masks.items():
        for number in np.unique(labels[mask]).tolist():
            members[int(number)].append(name)
    table: dict[int, str] = {}
    for number, inside in members.items():
        table[number] = "+".join(inside)
        if len(inside) > 1:
            logger.warning("keepout mask %s: regions %s touch and form one zone %r", out, ", ".join(inside),
                           table[number])
    image_path = _write_mask(out, mask_values_to_pixels(values), grid)
    names_path = out.with_name(out.stem + NAMES_SUFFIX)
    import yaml

    names_path.write_text(yaml.safe_dump({"names": table}, sort_keys=False, allow_unicode=True), encoding="utf-8")
    logger.info("wrote Nav2 keepout mask %s + %s (%d zone(s): %s)", out, image_path.name, count,
                ", ".join(table.values()))
    return out


def regions_geojson(regions: Any, grid: Grid | None = None, path_world: Any = None, *,
                    properties: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """A GeoJSON FeatureCollection of named regions and, optionally, a path.

    Region features come first (:meth:`igprm.regions.Regions.to_geojson`: Polygon or
    MultiPolygon, ``role`` "region", ``name``, ``aliases``, ``area_m2``, with ``grid`` also
    ``cells``); with ``path_world`` ((N, 2) world metres) the LineString and start/goal
    Points of :func:`path_to_geojson` follow, the LineString carrying ``regions_entered``
    (names of the regions whose cells on ``grid`` the path passes through, sampled every
    quarter cell; needs ``grid``). :func:`igprm.load_regions` reads the file back (it skips
    the path features).
    """
    from igprm.regions import Regions

    if not isinstance(regions, Regions):
        raise ParameterError(f"regions must be igprm Regions, got {type(regions).__name__}")
    if grid is not None and not isinstance(grid, Grid):
        raise MapError(f"grid must be an igprm Grid, got {type(grid).__name__}")
    doc = regions.to_geojson(grid)
    if path_world is None:
        return doc
    path_doc = path_to_geojson(path_world, properties=properties, frame_id=regions.frame_id)
    if grid is not None:
        entered = regions_entered(path_world, grid, regions)
        path_doc["features"][0]["properties"]["regions_entered"] = entered
    doc["features"].extend(path_doc["features"])
    return doc


def regions_entered(path_world: Any, grid: Grid, regions: Any) -> list[str]:
    """Names of the regions (in file order) with a cell that the world path (N, 2) passes
    through, checked at points every quarter cell along it."""
    pts = _check_path(path_world)
    pix = grid.world_to_pixel(pts)
    samples = [pix[:1]]
    for a, b in zip(pix[:-1], pix[1:]):
        n = max(1, int(np.ceil(np.hypot(*(b - a)) * 4)))
        t = np.arange(1, n + 1)[:, None] / n
        samples.append(a + t * (b - a))
    s = np.concatenate(samples)
    s = s[grid.contains(s)]
    rows, cols = np.floor(s[:, 1]).astype(np.intp), np.floor(s[:, 0]).astype(np.intp)
    return [name for name, mask in regions.masks(grid).items() if mask[rows, cols].any()]
