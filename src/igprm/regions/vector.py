"""Polygon regions files: the YAML regions document and GeoJSON FeatureCollections.

YAML (DESIGN.md)::

    regions:
      - name: kitchen
        aliases: [galley, break room]     # optional
        polygon: [[x, y], [x, y], ...]     # world metres, map frame, >= 3 points
        holes: [[[x, y], ...], ...]        # optional
      - name: east wing
        polygons:                          # several parts instead of one polygon
          - polygon: [[x, y], ...]
            holes: [...]                   # optional
    frame_id: map                          # optional

GeoJSON: a FeatureCollection whose Polygon and MultiPolygon features are regions, named by
``properties.name`` (``properties.aliases`` optional); Point and LineString features (a
path, its start and goal, as :func:`igprm.exports.regions_geojson` writes) are skipped.
"""

from __future__ import annotations

import logging
from typing import Any, Mapping, Sequence

from igprm.errors import RegionError
from igprm.regions.geometry import Part, check_part, parse_ring
from igprm.regions.model import Region, Regions, check_name

logger = logging.getLogger(__name__)

_ENTRY_KEYS = frozenset({"name", "aliases", "polygon", "holes", "polygons"})
_TOP_KEYS = frozenset({"regions", "frame_id", "map"})
_SKIPPED_GEOMETRY = frozenset({"Point", "MultiPoint", "LineString", "MultiLineString"})


def _aliases(value: Any, where: str) -> tuple[str, ...]:
    if value is None:
        return ()
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, Sequence):
        raise RegionError(f"{where}: 'aliases' must be a list of names, got {value!r}")
    return tuple(check_name(a, f"{where}: alias {i}") for i, a in enumerate(value))


def _part(polygon: Any, holes: Any, where: str) -> Part:
    exterior = parse_ring(polygon, where)
    if holes is None:
        holes = []
    if isinstance(holes, (str, bytes)) or not isinstance(holes, Sequence):
        raise RegionError(f"{where}: 'holes' must be a list of polygons")
    rings = tuple(parse_ring(h, f"{where}, hole {k}") for k, h in enumerate(holes))
    return check_part(exterior, rings, where)


def _entry_label(entry: Any, index: int) -> str:
    name = entry.get("name") if isinstance(entry, Mapping) else None
    return f"region {index}" + (f" ({name!r})" if isinstance(name, str) else "")


def regions_from_mapping(doc: Any, where: str, *, source: str = "yaml") -> Regions:
    """Regions from a parsed YAML regions document (see the module docstring).

    Raises:
        RegionError: the message names the file (``where``) and the bad entry.
    """
    if not isinstance(doc, Mapping):
        raise RegionError(f"{where}: a regions file must be a mapping with a 'regions' list, "
                          f"got {type(doc).__name__}")
    if "regions" not in doc:
        raise RegionError(f"{where}: no 'regions' key (expected regions: [{{name, polygon: [[x, y], ...]}}])")
    extra = sorted(str(k) for k in doc if k not in _TOP_KEYS)
    if extra:
        logger.warning("%s: ignoring unknown key(s) %s", where, ", ".join(extra))
    entries = doc["regions"]
    if entries is None or (isinstance(entries, Sequence) and not isinstance(entries, str) and not entries):
        raise RegionError(f"{where}: the regions file defines no regions")
    if isinstance(entries, (str, bytes)) or not isinstance(entries, Sequence):
        raise RegionError(f"{where}: 'regions' must be a list of {{name, polygon}} entries")
    frame_id = doc.get("frame_id", "map")
    if not isinstance(frame_id, str) or not frame_id.strip():
        raise RegionError(f"{where}: 'frame_id' must be a non-empty string, got {frame_id!r}")
    out = []
    for i, entry in enumerate(entries):
        label = f"{where}: {_entry_label(entry, i)}"
        if not isinstance(entry, Mapping):
            raise RegionError(f"{label}: each region must be a mapping with name and polygon")
        unknown = sorted(str(k) for k in entry if k not in _ENTRY_KEYS)
        if unknown:
            raise RegionError(f"{label}: unknown key(s) {', '.join(unknown)} "
                              f"(expected {', '.join(sorted(_ENTRY_KEYS))})")
        if "name" not in entry:
            raise RegionError(f"{label}: no 'name'")
        name = check_name(entry["name"], label)
        has_one, has_many = "polygon" in entry, "polygons" in entry
        if has_one == has_many:
            raise RegionError(f"{label}: give exactly one of 'polygon' or 'polygons'")
        if has_one:
            parts: tuple[Part, ...] = (_part(entry["polygon"], entry.get("holes"), label),)
        else:
            if "holes" in entry:
                raise RegionError(f"{label}: 'holes' goes inside each item of 'polygons'")
            items = entry["polygons"]
            if isinstance(items, (str, bytes)) or not isinstance(items, Sequence) or not items:
                raise RegionError(f"{label}: 'polygons' must be a non-empty list of {{polygon, holes}}")
            parts_list = []
            for k, item in enumerate(items):
                if not isinstance(item, Mapping) or "polygon" not in item or set(item) - {"polygon", "holes"}:
                    raise RegionError(f"{label}, part {k}: each item of 'polygons' is {{polygon, holes}}")
                parts_list.append(_part(item["polygon"], item.get("holes"), f"{label}, part {k}"))
            parts = tuple(parts_list)
        out.append(Region(name, _aliases(entry.get("aliases"), label), parts, None, source))
    return _regions(out, frame_id, where)


def _regions(regions: list[Region], frame_id: str, where: str) -> Regions:
    try:
        return Regions(tuple(regions), frame_id, where)
    except RegionError as exc:
        msg = str(exc)
        raise RegionError(msg if msg.startswith(where) else f"{where}: {msg}") from None


def regions_from_geojson(doc: Any, where: str) -> Regions:
    """Regions from a parsed GeoJSON FeatureCollection (see the module docstring)."""
    if not isinstance(doc, Mapping) or doc.get("type") != "FeatureCollection":
        got = doc.get("type") if isinstance(doc, Mapping) else type(doc).__name__
        raise RegionError(f"{where}: GeoJSON regions must be a FeatureCollection, got {got!r}")
    features = doc.get("features")
    if not isinstance(features, Sequence) or isinstance(features, str):
        raise RegionError(f"{where}: 'features' must be a list")
    out = []
    frame_ids = set()
    for i, feat in enumerate(features):
        label = f"{where}: feature {i}"
        if not isinstance(feat, Mapping) or feat.get("type") != "Feature":
            raise RegionError(f"{label}: not a GeoJSON Feature")
        geom = feat.get("geometry")
        props = feat.get("properties") or {}
        if not isinstance(geom, Mapping) or not isinstance(props, Mapping):
            raise RegionError(f"{label}: 'geometry' and 'properties' must be objects")
        kind = geom.get("type")
        if kind in _SKIPPED_GEOMETRY:
            continue
        if kind not in ("Polygon", "MultiPolygon"):
            raise RegionError(f"{label}: geometry {kind!r} is not a Polygon or MultiPolygon")
        if "name" not in props:
            raise RegionError(f"{label}: a region feature needs properties.name")
        label = f"{where}: feature {i} ({props.get('name')!r})"
        name = check_name(props["name"], label)
        coords = geom.get("coordinates")
        polys = [coords] if kind == "Polygon" else coords
        if isinstance(polys, (str, bytes)) or not isinstance(polys, Sequence) or not polys:
            raise RegionError(f"{label}: {kind} needs coordinates")
        parts = []
        for k, rings in enumerate(polys):
            where_part = label if kind == "Polygon" else f"{label}, part {k}"
            if isinstance(rings, (str, bytes)) or not isinstance(rings, Sequence) or not rings:
                raise RegionError(f"{where_part}: a polygon needs at least its outer ring")
            parts.append(_part(rings[0], list(rings[1:]), where_part))
        if isinstance(props.get("frame_id"), str):
            frame_ids.add(props["frame_id"])
        out.append(Region(name, _aliases(props.get("aliases"), label), tuple(parts), None, "geojson"))
    if not out:
        raise RegionError(f"{where}: the GeoJSON has no Polygon or MultiPolygon features: it defines no regions")
    if len(frame_ids) > 1:
        raise RegionError(f"{where}: features name several frames ({', '.join(sorted(frame_ids))}); use one")
    return _regions(out, frame_ids.pop() if frame_ids else "map", where)
