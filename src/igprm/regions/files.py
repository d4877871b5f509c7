"""Reading and writing regions files: :func:`load_regions` tells the format from the
file, :func:`save_regions` writes YAML or GeoJSON.

Formats (docs/regions.md): the YAML regions document (``regions: [...]``), GeoJSON, a label
image with its names table (``labels: {...}``), and a Nav2 keepout mask (a map_server YAML
with ``image``, ``resolution``, ``origin``).
"""

from __future__ import annotations

import json
import logging
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping

from igprm.errors import ParameterError, RegionError

if TYPE_CHECKING:
    from igprm.grid import Grid
    from igprm.regions.model import Regions

# The readers (and PyYAML) are imported when a file is read: a plan without --regions
# asks only ``as_regions(None)``.

logger = logging.getLogger(__name__)

PathLike = str | os.PathLike[str]
YAML_SUFFIXES = (".yaml", ".yml")
JSON_SUFFIXES = (".geojson", ".json")
IMAGE_SUFFIXES = (".png", ".pgm")
#: Regions files of bundled maps: ``data/maps/regions/<map name>.regions.yaml`` (a subfolder,
#: so that :func:`igprm.mapio.bundled_maps`, which lists ``data/maps/*.yaml``, skips them).
REGIONS_SUFFIX = ".regions.yaml"
BUNDLED_REGIONS_DIR = Path(__file__).resolve().parents[1] / "data" / "maps" / "regions"


def _read_json(path: Path) -> Any:
    from igprm.mapio import read_document

    return read_document(path, "json", RegionError, "the GeoJSON file", "GeoJSON")


def as_regions(regions: Any, grid: Grid | None = None) -> Regions | None:
    """:class:`Regions` from a regions file (:func:`load_regions`) or a Regions object, checked
    to lie on ``grid`` when one is given; None stays None.

    Raises:
        RegionError: a bad file or a region off the map.
        ParameterError: an object of another type.
    """
    if regions is None:
        return None
    from igprm.regions.model import Regions

    if isinstance(regions, (str, os.PathLike)):
        return load_regions(regions, grid)
    if isinstance(regions, Regions):
        return regions.check_on(grid) if grid is not None else regions
    raise ParameterError(f"regions must be a regions file or igprm.regions.Regions, got {type(regions).__name__}")


def load_regions(path: PathLike, grid: Grid | None = None) -> Regions:
    """Read a regions file; with ``grid`` (the map) also check that each region lies on it.

    The format follows from the file: ``.geojson``/``.json`` is GeoJSON; a YAML with
    ``regions`` is the regions document, with ``labels`` a label-image names table, with
    ``image`` a Nav2 keepout mask; a ``.png``/``.pgm`` is a label image whose table
    ``<stem>.labels.yaml`` sits beside it.

    Raises:
        RegionError: unreadable or malformed file, a bad entry (named), duplicate names,
            no regions, a label image of another size than ``grid``, or (with ``grid``) a
            region off the map.
    """
    from igprm.regions.raster import LABELS_SUFFIX, load_keepout_regions, load_label_regions, read_yaml
    from igprm.regions.vector import regions_from_geojson, regions_from_mapping

    where = Path(path)
    if not where.exists():
        raise RegionError(f"regions file not found: {where}")
    if not where.is_file():
        raise RegionError(f"regions file is not a file: {where}")
    suffix = where.suffix.lower()
    if suffix in JSON_SUFFIXES:
        regions = regions_from_geojson(_read_json(where), str(where))
    elif suffix in IMAGE_SUFFIXES:
        table = where.with_name(where.stem + LABELS_SUFFIX)
        if not table.exists():
            raise RegionError(f"{where}: a label image needs its names table {table.name} beside it "
                              "(labels: {1: name, ...}); a keepout mask is read from its map YAML")
        regions = load_label_regions(table, grid)
    elif suffix in YAML_SUFFIXES:
        doc = read_yaml(where)
        if doc is None:
            raise RegionError(f"{where}: the regions file is empty: it defines no regions")
        if isinstance(doc, Mapping) and "regions" in doc:
            regions = regions_from_mapping(doc, str(where))
        elif isinstance(doc, Mapping) and "labels" in doc:
            regions = load_label_regions(where, grid)
        elif isinstance(doc, Mapping) and "image" in doc:
            regions = load_keepout_regions(where)
        else:
            raise RegionError(f"{where}: not a regions file: expected a 'regions' list, a label table "
                              "('labels') or a Nav2 keepout mask YAML ('image', 'resolution', 'origin')")
    else:
        raise RegionError(f"{where}: unknown regions file type {suffix or '(none)'}; expected "
                          ".yaml/.yml, .geojson/.json, or a .png/.pgm label image")
    if grid is not None:
        try:
            regions.check_on(grid)
        except RegionError as exc:
            raise RegionError(f"{where}: {exc}") from None
    logger.info("read %d region(s) from %s: %s", len(regions), where, ", ".join(regions.names))
    return regions


def save_regions(regions: Regions, path: PathLike) -> Path:
    """Write ``regions`` as the YAML regions document (.yaml/.yml) or GeoJSON
    (.geojson/.json); raster footprints are written as their outlines. Folders are created."""
    from igprm.regions.model import Regions

    if not isinstance(regions, Regions):
        raise RegionError(f"regions must be igprm Regions, got {type(regions).__name__}")
    out = Path(path)
    suffix = out.suffix.lower()
    if suffix in YAML_SUFFIXES:
        import yaml

        text = yaml.safe_dump(regions.to_mapping(), sort_keys=False, default_flow_style=None, width=100)
    elif suffix in JSON_SUFFIXES:
        text = json.dumps(regions.to_geojson()) + "\n"
    else:
        raise RegionError(f"cannot tell the regions format from {out}: use .yaml, .yml, .geojson or .json")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text, encoding="utf-8")
    logger.info("wrote %d region(s) to %s", len(regions), out)
    return out


def bundled_regions_path(map_name: str) -> Path | None:
    """The regions file shipped beside bundled map ``map_name``, or None when it has none."""
    candidate = BUNDLED_REGIONS_DIR / f"{map_name}{REGIONS_SUFFIX}"
    return candidate if candidate.is_file() else None
