"""Named regions on the web page: the regions file shipped with a bundled map, and regions
files uploaded for a map in this session (bounded, least recently used dropped).

Region-set ids: ``bundled-<map id>`` for a bundled map's file, ``upload-<hash>`` for
uploads (the same files on the same map give the same id). A set belongs to one map: its
regions were checked against that map (on the map, covering cells) when read.
"""

from __future__ import annotations

import hashlib
import logging
import re
import tempfile
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import yaml

from igprm.errors import RegionError
from igprm.grid import Grid
from igprm.regions import Regions, bundled_regions_path, load_regions
from igprm.serve.http_errors import ApiError, not_found
from igprm.serve.lru import LRUStore
from igprm.serve.maps import MapEntry, MapStore

logger = logging.getLogger(__name__)

#: Files one regions upload may hold: a YAML or GeoJSON file, a label image and its names
#: table, or a keepout mask YAML, its image and its names table.
MAX_REGION_FILES = 3
#: Digits kept in drawn coordinates (pixels).
DRAW_DIGITS = 2
_SAFE = re.compile(r"[^A-Za-z0-9._-]+")
_YAML = (".yaml", ".yml")
_JSON = (".geojson", ".json")
_IMAGES = (".png", ".pgm")


@dataclass(frozen=True, eq=False)
class RegionSet:
    """Regions checked against one map, with what the page draws.

    Attributes:
        id: the region-set id used in the API; map_id: the map they belong to.
        name: a label for people (the file name); source: "bundled" or "upload".
        regions: the :class:`~igprm.regions.Regions`.
        drawing: per region its name, aliases, outline rings in map pixels (x, y), the
            pixel where its label goes (inside the region), cells and area.
    """

    id: str
    map_id: str
    name: str
    source: str
    regions: Regions
    drawing: tuple[dict[str, Any], ...]

    def to_dict(self) -> dict[str, Any]:
        return {"id": self.id, "map": self.map_id, "name": self.name, "source": self.source,
                "names": list(self.regions.names), "regions": list(self.drawing)}


def _rounded(points: np.ndarray) -> list[list[float]]:
    return np.round(np.asarray(points, dtype=np.float64), DRAW_DIGITS).tolist()


def _label_point(mask: np.ndarray) -> list[float]:
    """A cell centre (x, y) well inside ``mask``: of the cells at least 80 % as deep as the
    deepest (distance to the edge), the one nearest the region's centroid."""
    from igprm.regions.geometry import mask_depth

    depth = mask_depth(mask)
    rows, cols = np.nonzero(depth >= 0.8 * depth.max())
    mr, mc = np.argwhere(mask).mean(axis=0)
    k = int(np.argmin((rows - mr) ** 2 + (cols - mc) ** 2))
    return [float(cols[k]) + 0.5, float(rows[k]) + 0.5]


def draw_regions(regions: Regions, grid: Grid) -> tuple[dict[str, Any], ...]:
    """What the page draws for each region on ``grid`` (see :class:`RegionSet`)."""
    out = []
    for region, mask in zip(regions, regions.masks(grid).values()):
        parts = [[_rounded(grid.world_to_pixel(ext)), *(_rounded(grid.world_to_pixel(h)) for h in holes)]
                 for ext, holes in region.world_parts()]
        out.append({"name": region.name, "aliases": list(region.aliases), "parts": parts,
                    "label": _label_point(mask), "cells": int(mask.sum()),
                    "free_cells": int((mask & ~grid.occupancy).sum()), "area_m2": round(region.area_m2(), 3)})
    return tuple(out)


def _public(exc: RegionError, folder: Path) -> str:
    """The error message without the private temporary folder."""
    return str(exc).replace(f"{folder}/", "").replace(str(folder), "")


def _safe_name(name: str, fallback: str) -> str:
    stem = _SAFE.sub("_", Path(name or fallback).name).strip("._")
    return stem or fallback


def _rewrite_yaml(text: bytes, image: str | None, where: str) -> tuple[dict[str, Any], str]:
    """The parsed YAML of an upload and its kind: "regions", "labels", "names" or "keepout"
    (the ``image`` key pointed at the uploaded image when there is one)."""
    from igprm.mapio import safe_load_yaml

    try:
        doc = safe_load_yaml(text.decode("utf-8"))
    except (UnicodeDecodeError, yaml.YAMLError) as exc:
        raise ApiError(400, "invalid_regions", f"{where}: malformed YAML: {' '.join(str(exc).split())[:300]}") from None
    if not isinstance(doc, dict):
        raise ApiError(400, "invalid_regions", f"{where}: not a regions file (expected a mapping with "
                                               "'regions', 'labels', 'names' or a keepout mask's 'image')")
    for kind in ("regions", "labels", "names"):
        if kind in doc:
            break
    else:
        kind = "keepout" if "image" in doc else "regions"
    if kind in ("labels", "keepout") and image is not None:
        doc["image"] = image
    return doc, kind


def read_upload(files: Mapping[str, bytes], grid: Grid) -> tuple[Regions, str]:
    """Read uploaded regions files (file name -> bytes) against ``grid``.

    One file: a YAML regions document or GeoJSON. Two or three: an image (label image or
    keepout mask) with its YAML (a label table, or a keepout mask's map YAML) and, for a
    keepout mask, optionally its names table. Returns (regions, label for people).

    Raises:
        ApiError: 400 ``invalid_regions`` naming the problem (the bad entry, as
            :func:`igprm.load_regions` names it).
    """
    if not files:
        raise ApiError(400, "invalid_regions", "send the regions as multipart/form-data file field(s) 'file'")
    if len(files) > MAX_REGION_FILES:
        raise ApiError(400, "invalid_regions", f"at most {MAX_REGION_FILES} regions files at once, got {len(files)}")
    images = [n for n in files if Path(n).suffix.lower() in _IMAGES]
    yamls = [n for n in files if Path(n).suffix.lower() in _YAML]
    jsons = [n for n in files if Path(n).suffix.lower() in _JSON]
    other = [n for n in files if n not in images + yamls + jsons]
    if other:
        raise ApiError(400, "invalid_regions", f"unknown regions file type {other[0]!r}; expected .yaml, "
                                               ".geojson, or a .png/.pgm image with its YAML")
    if len(images) > 1 or len(jsons) > 1 or (jsons and len(files) > 1):
        raise ApiError(400, "invalid_regions", "give one YAML or GeoJSON regions file, or one image with its YAML")
    with tempfile.TemporaryDirectory(prefix="igprm-regions-") as tmp:
        folder = Path(tmp)
        try:
            if jsons:
                main = folder / "regions.geojson"
                main.write_bytes(files[jsons[0]])
                label = jsons[0]
            else:
                image_name = None
                if images:
                    image_name = "regions" + Path(images[0]).suffix.lower()
                    (folder / image_name).write_bytes(files[images[0]])
                docs = {n: _rewrite_yaml(files[n], image_name, n) for n in yamls}
                kinds = {kind: n for n, (_, kind) in docs.items()}
                if len(kinds) != len(docs):
                    raise ApiError(400, "invalid_regions", "two uploaded YAML files of the same kind: give one of each")
                mains = [k for k in ("regions", "labels", "keepout") if k in kinds]
                if len(mains) != 1:
                    raise ApiError(400, "invalid_regions", "give one regions YAML, one label table, or one keepout "
                                                           "mask YAML")
                kind = mains[0]
                if images and kind == "regions":
                    raise ApiError(400, "invalid_regions", f"{images[0]!r}: an image needs a label table "
                                                           "('labels') or a keepout mask YAML, not a regions list")
                if not images and kind in ("labels", "keepout"):
                    raise ApiError(400, "invalid_regions", f"{kinds[kind]!r} names an image: upload it too")
                if "names" in kinds and kind != "keepout":
                    raise ApiError(400, "invalid_regions", "a names table goes with a keepout mask")
                main = folder / ("regions.labels.yaml" if kind == "labels" else f"{kind}.yaml")
                main.write_text(yaml.safe_dump(docs[kinds[kind]][0]), encoding="utf-8")
                if "names" in kinds:
                    (folder / "keepout.names.yaml").write_text(yaml.safe_dump(docs[kinds["names"]][0]),
                                                                encoding="utf-8")
                label = kinds[kind]
            regions = load_regions(main, grid)
        except RegionError as exc:
            raise ApiError(400, "invalid_regions", _public(exc, folder)) from None
        except RecursionError:  # JSON nested deeper than the parser's recursion limit
            raise ApiError(400, "invalid_regions", f"{label}: malformed file: nested too deeply") from None
    return regions, _safe_name(label, "regions")


class RegionStore:
    """Bundled region sets (read on first use) and the uploads of this session.

    Args:
        maps: the server's maps (region sets are checked against them).
        capacity: uploads kept; the least recently used is dropped beyond it.
    """

    def __init__(self, maps: MapStore, capacity: int) -> None:
        self.maps = maps
        self._bundled: dict[str, RegionSet] = {}
        self._lock = threading.Lock()
        self._uploads: LRUStore[str, RegionSet] = LRUStore(capacity)

    def bundled_for(self, entry: MapEntry) -> RegionSet | None:
        """The region set shipped with bundled map ``entry``, or None when it has none."""
        if entry.source != "bundled":
            return None
        path = bundled_regions_path(entry.id)
        if path is None:
            return None
        with self._lock:
            known = self._bundled.get(entry.id)
            if known is None:
                grid = entry.grid()
                regions = load_regions(path, grid)
                known = RegionSet(f"bundled-{entry.id}", entry.id, path.name, "bundled", regions,
                                  draw_regions(regions, grid))
                self._bundled[entry.id] = known
            return known

    def for_map(self, map_id: str) -> list[RegionSet]:
        """Region sets of map ``map_id``: the bundled one, then uploads (oldest first)."""
        entry = self.maps.get(map_id)
        bundled = self.bundled_for(entry)
        uploads = [s for s in (self._uploads.get(k) for k in self._uploads.keys()) if s is not None]
        return [*([bundled] if bundled else []), *(s for s in uploads if s.map_id == map_id)]

    def get(self, regions_id: str) -> RegionSet:
        """The region set ``regions_id``; 404 when unknown."""
        if regions_id.startswith("bundled-"):
            map_id = regions_id[len("bundled-"):]
            try:
                entry = self.maps.get(map_id)
            except ApiError:
                entry = None
            found = self.bundled_for(entry) if entry is not None else None
        else:
            found = self._uploads.get(regions_id)
        if found is None:
            raise not_found("regions", f"unknown regions id {regions_id!r}; GET /api/maps/{{map}}/regions lists "
                                       "a map's regions (uploads are kept for this server session only)")
        return found

    def add_upload(self, map_id: str, files: Mapping[str, bytes]) -> RegionSet:
        """Read uploaded regions files for map ``map_id`` and keep them (see :func:`read_upload`)."""
        entry = self.maps.get(map_id)
        digest = hashlib.sha256(map_id.encode())
        for name in sorted(files):
            digest.update(b"\0" + name.encode() + b"\0" + files[name])
        regions_id = f"upload-{digest.hexdigest()[:16]}"
        known = self._uploads.get(regions_id)
        if known is not None:
            return known
        grid = entry.grid()
        regions, label = read_upload(files, grid)
        found = RegionSet(regions_id, map_id, label, "upload", regions, draw_regions(regions, grid))
        self._uploads.put(regions_id, found)
        logger.info("stored regions %s for %s: %s", regions_id, map_id, ", ".join(regions.names))
        return found
