"""Raster regions files: a label image with a names table, and a Nav2 keepout mask.

Label image
    A grey image (8- or 16-bit PNG/PGM) of the map's size, row 0 at the top like the map
    image; each pixel holds a label number, 0 = no region. Its names table is a YAML file
    (by convention ``<image stem>.labels.yaml`` beside the image)::

        image: rooms.png              # optional when the table sits beside rooms.png
        labels:
          1: kitchen
          2: {name: lobby, aliases: [entrance hall]}
        resolution: 0.05              # optional: m/px and origin of the map; without
        origin: [0.0, 0.0, 0.0]       # them pass grid= to load_regions

    Every named label must have pixels; pixels with an unnamed label are ignored (warned).

Nav2 keepout mask
    A map_server YAML and its image, as Nav2's KeepoutFilter reads it: lethal cells
    (OccupancyGrid value 100) are kept out. Each 8-connected component of lethal cells is
    one region, numbered 1, 2, ... in the order of its first cell (row by row from the top
    left of the image) and named ``keepout_1``, ``keepout_2``, ... unless a names table
    ``<mask stem>.names.yaml`` sits beside the YAML: ``names: {1: kitchen, 2: {name: lobby,
    aliases: [...]}}`` (what :func:`igprm.exports.write_keepout_mask` writes).
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from igprm.errors import MapError, RegionError
from igprm.grid import Grid
from igprm.regions.model import Region, Regions, check_name
from igprm.regions.vector import _aliases, _regions

logger = logging.getLogger(__name__)

LABELS_SUFFIX = ".labels.yaml"
NAMES_SUFFIX = ".names.yaml"
#: OccupancyGrid value of a lethal (kept-out) mask cell.
LETHAL_VALUE = 100


def read_yaml(path: Path) -> Any:
    """A parsed YAML file; RegionError naming the file when it cannot be read or parsed."""
    from igprm.mapio import read_document

    return read_document(path, "yaml", RegionError, "the regions file")


def _names_table(table: Any, key: str, where: str) -> dict[int, tuple[str, tuple[str, ...]]]:
    """{number: (name, aliases)} from ``{1: kitchen, 2: {name: lobby, aliases: [...]}}``."""
    if not isinstance(table, Mapping) or not table:
        raise RegionError(f"{where}: '{key}' must be a non-empty mapping of numbers to names")
    out: dict[int, tuple[str, tuple[str, ...]]] = {}
    for raw, value in table.items():
        try:
            number = int(raw)
        except (TypeError, ValueError):
            raise RegionError(f"{where}: {key} key {raw!r} is not a whole number") from None
        if isinstance(raw, bool) or str(number) != str(raw).strip() or number < 1:
            raise RegionError(f"{where}: {key} key {raw!r} must be a whole number >= 1")
        label = f"{where}: {key} {number}"
        if isinstance(value, Mapping):
            if "name" not in value or set(value) - {"name", "aliases"}:
                raise RegionError(f"{label}: give a name or {{name, aliases}}")
            out[number] = (check_name(value["name"], label), _aliases(value.get("aliases"), label))
        else:
            out[number] = (check_name(value, label), ())
    return out


def _placement(doc: Mapping[str, Any], where: str) -> tuple[float, tuple[float, float, float]] | None:
    if "resolution" not in doc and "origin" not in doc:
        return None
    if "resolution" not in doc or "origin" not in doc:
        raise RegionError(f"{where}: give both 'resolution' and 'origin', or neither")
    try:
        probe = Grid(np.zeros((1, 1), dtype=bool), doc["resolution"], tuple(doc["origin"]))
    except (MapError, TypeError) as exc:
        raise RegionError(f"{where}: bad placement: {exc}") from None
    return probe.resolution, probe.origin  # type: ignore[return-value]


def _label_pixels(image: Path, where: str) -> np.ndarray:
    from igprm.mapio import read_image_pixels

    try:
        pix = read_image_pixels(image)
    except MapError as exc:
        raise RegionError(f"{where}: label image: {exc}") from None
    if pix.ndim == 3:
        if pix.shape[2] in (2, 4):
            pix = pix[..., :-1]
        if pix.shape[2] == 3 and not (np.array_equal(pix[..., 0], pix[..., 1])
                                      and np.array_equal(pix[..., 0], pix[..., 2])):
            raise RegionError(f"{where}: the label image {image.name} is in colour; "
                              "save it as grey levels (pixel value = label number)")
        pix = pix[..., 0]
    return pix.astype(np.int64)


def load_label_regions(table_path: Path, grid: Grid | None = None) -> Regions:
    """Regions of a label image and its names table (module docstring)."""
    where = str(table_path)
    doc = read_yaml(table_path)
    if not isinstance(doc, Mapping) or "labels" not in doc:
        raise RegionError(f"{where}: a label names table needs 'labels: {{1: name, ...}}'")
    extra = sorted(str(k) for k in doc if k not in ("image", "labels", "resolution", "origin", "frame_id"))
    if extra:
        logger.warning("%s: ignoring unknown key(s) %s", where, ", ".join(extra))
    names = _names_table(doc["labels"], "labels", where)
    image_name = doc.get("image")
    if image_name is None:
        stem = table_path.name[: -len(LABELS_SUFFIX)] if table_path.name.endswith(LABELS_SUFFIX) else table_path.stem
        found = [table_path.with_name(stem + s) for s in (".png", ".pgm")]
        found = [p for p in found if p.exists()]
        if not found:
            raise RegionError(f"{where}: no 'image' key and no {stem}.png or {stem}.pgm beside it")
        image = found[0]
    else:
        if not isinstance(image_name, str) or not image_name.strip():
            raise RegionError(f"{where}: 'image' must be a file name, got {image_name!r}")
        image = Path(image_name) if Path(image_name).is_absolute() else table_path.parent / image_name
    labels = _label_pixels(image, where)
    placement = _placement(doc, where)
    if grid is not None:
        if labels.shape != grid.shape:
            raise RegionError(f"{where}: the label image {image.name} is {labels.shape[1]}x{labels.shape[0]} px, "
                              f"the map is {grid.width}x{grid.height} px: it must be the map's size")
        if placement is None:
            placement = (grid.resolution, grid.origin)
    if placement is None:
        raise RegionError(f"{where}: the table gives no resolution and origin; pass the map (grid=) "
                          "or add them to the table")
    resolution, origin = placement
    placed = Grid(np.zeros(labels.shape, dtype=bool), resolution, origin)
    present = set(np.flatnonzero(np.bincount(labels.ravel())).tolist()) - {0}
    unnamed = sorted(present - set(names))
    if unnamed:
        logger.warning("%s: label(s) %s have pixels but no name: ignored", where, ", ".join(map(str, unnamed)))
    boxes = _boxes(labels)
    regions = []
    for number, (name, aliases) in sorted(names.items()):
        mask = _component(labels, boxes, number)
        if mask is None:
            raise RegionError(f"{where}: label {number} ({name!r}) has no pixels in {image.name}")
        regions.append(Region(name, aliases, (), _placed(mask, boxes[number - 1], placed), "labels"))
    frame_id = doc.get("frame_id", "map")
    return _regions(regions, frame_id if isinstance(frame_id, str) and frame_id.strip() else "map", where)


def _boxes(labels: np.ndarray) -> list[tuple[slice, slice] | None]:
    """Bounding slices of every label number 1..max (None for an absent number)."""
    from scipy import ndimage

    return ndimage.find_objects(labels) if labels.max() > 0 else []


def _component(labels: np.ndarray, boxes: list, number: int) -> np.ndarray | None:
    """bool mask of label ``number`` within its bounding box, or None when it is absent."""
    if number > len(boxes) or boxes[number - 1] is None:
        return None
    return labels[boxes[number - 1]] == number


def _placed(mask: np.ndarray, box: tuple[slice, slice], placed: Grid) -> Grid:
    """The footprint of a cropped mask whose box lies at ``box`` in the image of ``placed``."""
    rows, cols = box
    x, y = placed.pixel_to_world(np.array([float(cols.start), float(rows.stop)]))
    return Grid(mask, placed.resolution, (float(x), float(y), placed.origin[2]))


def keepout_components(lethal: np.ndarray) -> tuple[np.ndarray, int]:
    """int (H, W) component numbers (0 = none, 1.. in first-cell order) of the 8-connected
    components of a bool (H, W) mask, and their count."""
    from scipy import ndimage

    labels, count = ndimage.label(np.asarray(lethal, dtype=bool), structure=np.ones((3, 3), dtype=bool))
    return labels, int(count)


def load_keepout_regions(yaml_path: Path) -> Regions:
    """Regions of a Nav2 keepout mask (module docstring)."""
    from igprm.mapio import read_map_values

    where = str(yaml_path)
    try:
        values, meta = read_map_values(yaml_path)
    except MapError as exc:
        raise RegionError(f"keepout mask: {exc}") from None
    lethal = values == LETHAL_VALUE
    labels, count = keepout_components(lethal)
    if count == 0:
        raise RegionError(f"{where}: the keepout mask has no lethal cells: it defines no regions")
    names_path = yaml_path.with_name(yaml_path.stem + NAMES_SUFFIX)
    names: dict[int, tuple[str, tuple[str, ...]]] = {}
    if names_path.exists():
        doc = read_yaml(names_path)
        if not isinstance(doc, Mapping) or "names" not in doc:
            raise RegionError(f"{names_path}: a keepout names table needs 'names: {{1: name, ...}}'")
        names = _names_table(doc["names"], "names", str(names_path))
        beyond = sorted(n for n in names if n > count)
        if beyond:
            raise RegionError(f"{names_path}: names component(s) {', '.join(map(str, beyond))}, "
                              f"but the mask has {count} keepout component(s)")
    placed = Grid(np.zeros(labels.shape, dtype=bool), meta.resolution, meta.origin)
    boxes = _boxes(labels)
    regions = []
    for number in range(1, count + 1):
        name, aliases = names.get(number, (f"keepout_{number}", ()))
        mask = _component(labels, boxes, number)
        regions.append(Region(name, aliases, (), _placed(mask, boxes[number - 1], placed), "keepout"))
    return _regions(regions, "map", where)
