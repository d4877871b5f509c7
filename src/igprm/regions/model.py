"""Named regions of a map: :class:`Region` (a name, aliases and a polygon or raster
footprint) and :class:`Regions` (a checked set with case-insensitive lookup, Grid-aligned
masks and GeoJSON).

Geometry is in world metres of the map frame (the map YAML's ``origin``, y up), as ROS
map_server defines it. A region read from an image (label image, Nav2 keepout mask) keeps
that image as its footprint: a :class:`~igprm.grid.Grid` whose occupancy is True inside.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import Any, Iterator, Mapping, Sequence

import numpy as np

from igprm.errors import RegionError
from igprm.grid import Grid
from igprm.regions.geometry import Part, mask_outline, part_area, parts_mask

logger = logging.getLogger(__name__)

#: Where a region came from.
SOURCES: tuple[str, ...] = ("yaml", "geojson", "labels", "keepout", "python")
#: Longest accepted region name or alias (characters).
MAX_NAME = 100
#: Decimals (metres) kept in the outline of a raster footprint.
OUTLINE_DECIMALS = 9


def name_key(name: str) -> str:
    """The lookup key of a place name: case-folded, ``_``/``-`` as spaces, spaces collapsed."""
    return " ".join(name.casefold().replace("_", " ").replace("-", " ").split())


def check_name(name: Any, where: str) -> str:
    """A region name or alias, stripped; RegionError naming ``where`` when not usable."""
    if not isinstance(name, str):
        raise RegionError(f"{where}: a region name must be a string, got {name!r}")
    text = " ".join(name.split())
    if not name_key(text):
        raise RegionError(f"{where}: a region name must not be empty")
    if len(text) > MAX_NAME:
        raise RegionError(f"{where}: region name {text[:20]!r}... is longer than {MAX_NAME} characters")
    return text


@dataclass(frozen=True, eq=False)
class Region:
    """One named place.

    Attributes:
        name: canonical name ("kitchen").
        aliases: other names the region answers to ("galley", ...).
        parts: polygon geometry in world metres: ``(exterior (N, 2), holes)`` per part;
            empty for a raster region.
        raster: raster footprint (occupancy True = inside, with its own resolution and
            origin), or None for a polygon region.
        source: "yaml", "geojson", "labels", "keepout" or "python".
    """

    name: str
    aliases: tuple[str, ...] = ()
    parts: tuple[Part, ...] = ()
    raster: Grid | None = None
    source: str = "python"

    def __post_init__(self) -> None:
        if (not self.parts) == (self.raster is None):
            raise RegionError(f"region {self.name!r}: give either polygon parts or a raster footprint")
        if self.source not in SOURCES:
            raise RegionError(f"region {self.name!r}: unknown source {self.source!r}")

    @property
    def polygon(self) -> np.ndarray | None:
        """The outline (N, 2) in world metres of a one-part polygon region without holes,
        else None (raster, multi-part or holed regions: see ``parts``)."""
        if len(self.parts) == 1 and not self.parts[0][1]:
            return self.parts[0][0]
        return None

    @property
    def names(self) -> tuple[str, ...]:
        """The name followed by the aliases."""
        return (self.name, *self.aliases)

    def mask(self, grid: Grid) -> np.ndarray:
        """bool (H, W) of ``grid``: True where the cell centre lies in the region.

        A raster footprint is sampled at each cell centre (nearest cell of the footprint,
        through world coordinates), so it aligns to any grid covering the same place."""
        if self.raster is None:
            return parts_mask(self.parts, grid)
        src = self.raster
        out = np.zeros(grid.shape, dtype=bool)
        if src.shape == grid.shape and src.resolution == grid.resolution and src.origin == grid.origin:
            out[:] = src.occupancy
            return out
        # only the cells of grid within the footprint's bounding box are sampled
        corners = np.array([[0.0, 0.0], [src.width, 0.0], [src.width, src.height], [0.0, src.height]])
        box = grid.world_to_pixel(src.pixel_to_world(corners))
        c0, r0 = np.maximum(np.floor(box.min(axis=0)).astype(int) - 1, 0)
        c1, r1 = np.minimum(np.ceil(box.max(axis=0)).astype(int) + 1, [grid.width, grid.height])
        if c0 >= c1 or r0 >= r1:
            return out
        rows, cols = np.mgrid[r0:r1, c0:c1]
        centres = np.column_stack([cols.ravel() + 0.5, rows.ravel() + 0.5])
        pix = src.world_to_pixel(grid.pixel_to_world(centres))
        inside = src.contains(pix)
        window = np.zeros(len(pix), dtype=bool)
        window[inside] = src.occupancy[np.floor(pix[inside, 1]).astype(np.intp), np.floor(pix[inside, 0]).astype(np.intp)]
        out[r0:r1, c0:c1] = window.reshape(r1 - r0, c1 - c0)
        return out

    def world_parts(self) -> tuple[Part, ...]:
        """Polygon parts in world metres; a raster footprint is outlined first (its
        outline runs between cell centres, see :func:`~igprm.regions.geometry.mask_outline`)."""
        if self.raster is None:
            return self.parts
        src = self.raster

        def world(ring: np.ndarray) -> np.ndarray:  # nm rounding: the outline is >= 0.4 cell from any centre
            return np.round(src.pixel_to_world(ring), OUTLINE_DECIMALS)

        return tuple((world(ext), tuple(world(h) for h in holes)) for ext, holes in mask_outline(src.occupancy))

    def area_m2(self) -> float:
        """Area in square metres (cells times cell area for a raster footprint)."""
        if self.raster is not None:
            return float(self.raster.occupancy.sum()) * self.raster.resolution ** 2
        return float(sum(part_area(p) for p in self.parts))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Region):
            return NotImplemented
        if (self.name, self.aliases) != (other.name, other.aliases):
            return False
        if (self.raster is None) != (other.raster is None):
            return False
        if self.raster is not None and other.raster is not None:
            a, b = self.raster, other.raster
            return (a.resolution == b.resolution and a.origin == b.origin
                    and np.array_equal(a.occupancy, b.occupancy))
        if len(self.parts) != len(other.parts):
            return False
        for (e1, h1), (e2, h2) in zip(self.parts, other.parts):
            if not np.array_equal(e1, e2) or len(h1) != len(h2):
                return False
            if not all(np.array_equal(a, b) for a, b in zip(h1, h2)):
                return False
        return True

    __hash__ = None  # type: ignore[assignment]


@dataclass(frozen=True, eq=False)
class Regions:
    """A checked set of named regions: names and aliases unique (case-insensitive).

    Attributes:
        regions: the regions in file order.
        frame_id: the TF frame of the coordinates (written into GeoJSON).
        path: the file they were read from, if any.
    """

    regions: tuple[Region, ...]
    frame_id: str = "map"
    path: str | None = None
    _index: dict[str, int] = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self) -> None:
        regions = tuple(self.regions)
        object.__setattr__(self, "regions", regions)
        if not regions:
            where = f"{self.path}: " if self.path else ""
            raise RegionError(f"{where}the regions file defines no regions")
        for k, region in enumerate(regions):
            if not isinstance(region, Region):
                raise RegionError(f"region {k} must be a Region, got {type(region).__name__}")
            for n in region.names:
                key = name_key(n)
                if key in self._index:
                    first = regions[self._index[key]].name
                    what = "name" if n == region.name else "alias"
                    raise RegionError(f"region {region.name!r}: {what} {n!r} is already used by region {first!r}"
                                      if first != region.name else
                                      f"region {region.name!r}: {what} {n!r} repeats one of its own names")
                self._index[key] = k

    def __iter__(self) -> Iterator[Region]:
        return iter(self.regions)

    def __len__(self) -> int:
        return len(self.regions)

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and name_key(name) in self._index

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Regions):
            return NotImplemented
        return self.frame_id == other.frame_id and self.regions == other.regions

    __hash__ = None  # type: ignore[assignment]

    @property
    def names(self) -> tuple[str, ...]:
        """Canonical names in file order."""
        return tuple(r.name for r in self.regions)

    def place_names(self) -> dict[str, tuple[str, ...]]:
        """Canonical name -> aliases, in file order (what the sentence reader matches)."""
        return {r.name: r.aliases for r in self.regions}

    def get(self, name: str) -> Region:
        """The region called ``name`` or one of its aliases (case, ``_``/``-`` and spacing
        ignored). Raises RegionError listing the known names when there is none."""
        if not isinstance(name, str):
            raise RegionError(f"a place name must be a string, got {name!r}")
        k = self._index.get(name_key(name))
        if k is None:
            raise RegionError(f"unknown place {name!r}; the regions file names {', '.join(self.names)}")
        return self.regions[k]

    def masks(self, grid: Grid, names: Sequence[str] | None = None) -> dict[str, np.ndarray]:
        """Canonical name -> bool (H, W) mask on ``grid`` (cell centre inside), for
        ``names`` (looked up with :meth:`get`) or every region."""
        chosen = self.regions if names is None else tuple(self.get(n) for n in names)
        return {r.name: r.mask(grid) for r in chosen}

    def check_on(self, grid: Grid) -> "Regions":
        """These regions once each lies on ``grid``: every polygon vertex within half a cell
        of the map's edge and at least one cell centre inside; RegionError naming the
        region otherwise. Returns self."""
        h, w = grid.shape
        for region in self.regions:
            for p, (exterior, holes) in enumerate(region.parts):
                px = grid.world_to_pixel(exterior)
                out = np.flatnonzero((px[:, 0] < -0.5) | (px[:, 0] > w + 0.5) | (px[:, 1] < -0.5) | (px[:, 1] > h + 0.5))
                if len(out):
                    x, y = exterior[out[0]]
                    extent = grid.pixel_to_world(np.array([[0.0, h], [w, 0.0]]))
                    raise RegionError(
                        f"region {region.name!r}: point {int(out[0])} ({x:g}, {y:g}) lies outside the map "
                        f"(x {extent[0, 0]:g}..{extent[1, 0]:g} m, y {extent[0, 1]:g}..{extent[1, 1]:g} m)"
                        + (f" in part {p}" if len(region.parts) > 1 else ""))
            if not region.mask(grid).any():
                raise RegionError(f"region {region.name!r} covers no cell of the map "
                                  f"({grid.width}x{grid.height} px at {grid.resolution:g} m/px)")
        return self

    def to_geojson(self, grid: Grid | None = None) -> dict[str, Any]:
        """A GeoJSON FeatureCollection of the regions: one Polygon (or MultiPolygon)
        feature each, in local map-frame metres (not WGS84); properties ``name``,
        ``aliases``, ``role`` "region", ``frame_id``, ``units`` "m", ``area_m2`` and, with
        ``grid``, ``cells`` (cell centres inside on that grid). :func:`load_regions` reads
        it back."""
        features = []
        for region in self.regions:
            polys = [[_ring_coords(ext), *(_ring_coords(h) for h in holes)] for ext, holes in region.world_parts()]
            geometry = ({"type": "Polygon", "coordinates": polys[0]} if len(polys) == 1
                        else {"type": "MultiPolygon", "coordinates": polys})
            props: dict[str, Any] = {"name": region.name, "aliases": list(region.aliases), "role": "region",
                                     "frame_id": self.frame_id, "units": "m", "area_m2": region.area_m2()}
            if region.source in ("labels", "keepout"):
                props["source"] = region.source
            if grid is not None:
                props["cells"] = int(region.mask(grid).sum())
            features.append({"type": "Feature", "geometry": geometry, "properties": props})
        return {"type": "FeatureCollection", "features": features}

    def to_mapping(self) -> dict[str, Any]:
        """The YAML regions document (``regions: [{name, aliases, polygon, ...}]``) of
        these regions; raster footprints are outlined (see :meth:`Region.world_parts`)."""
        entries = []
        for region in self.regions:
            entry: dict[str, Any] = {"name": region.name}
            if region.aliases:
                entry["aliases"] = list(region.aliases)
            parts = region.world_parts()
            if len(parts) == 1:
                entry["polygon"] = _ring_coords(parts[0][0], close=False)
                if parts[0][1]:
                    entry["holes"] = [_ring_coords(h, close=False) for h in parts[0][1]]
            else:
                entry["polygons"] = [{"polygon": _ring_coords(e, close=False),
                                      **({"holes": [_ring_coords(h, close=False) for h in hs]} if hs else {})}
                                     for e, hs in parts]
            entries.append(entry)
        doc: dict[str, Any] = {"regions": entries}
        if self.frame_id != "map":
            doc["frame_id"] = self.frame_id
        return doc


def _ring_coords(ring: np.ndarray, close: bool = True) -> list[list[float]]:
    """A ring as [[x, y], ...] of Python floats, closed (first point repeated) for GeoJSON."""
    coords = [[float(x), float(y)] for x, y in ring]
    return coords + coords[:1] if close else coords


def footprint(mask: np.ndarray, grid: Grid) -> Grid:
    """The raster footprint of a bool (H, W) mask aligned to ``grid``: the mask cropped to
    its bounding box, placed where that box lies in the map frame."""
    rows, cols = np.nonzero(mask)
    r0, r1, c0, c1 = rows.min(), rows.max() + 1, cols.min(), cols.max() + 1
    x, y = grid.pixel_to_world(np.array([float(c0), float(r1)]))  # the box's lower-left corner
    return Grid(np.asarray(mask[r0:r1, c0:c1], dtype=bool), grid.resolution, (float(x), float(y), grid.origin[2]))


def regions_from_masks(masks: Mapping[str, np.ndarray], grid: Grid, source: str = "python",
                       aliases: Mapping[str, Sequence[str]] | None = None) -> Regions:
    """Raster regions from named bool (H, W) masks aligned to ``grid``."""
    out = []
    for name, mask in masks.items():
        m = np.asarray(mask, dtype=bool)
        if m.shape != grid.shape:
            raise RegionError(f"region {name!r}: mask has shape {m.shape}, the map has {grid.shape}")
        if not m.any():
            raise RegionError(f"region {name!r}: mask covers no cell")
        out.append(Region(check_name(name, "region"), tuple((aliases or {}).get(name, ())), (), footprint(m, grid),
                          source))
    return Regions(tuple(out))
