"""The maps the server plans on: the bundled building maps, a few synthetic
walls-and-passages scenes, and maps uploaded in this session (bounded, least recently used
dropped).

Map ids: a bundled map's name (``willow-full``), ``synthetic-<seed>`` for the synthetic
scenes, ``upload-<hash>`` for uploads (the same files give the same id).
"""

from __future__ import annotations

import hashlib
import io
import logging
import re
import tempfile
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np
import yaml
from PIL import Image, UnidentifiedImageError

from igprm.errors import MapError
from igprm.grid import Grid
from igprm.model.resolve import DEFAULT_MAP_MODEL
from igprm.serve.http_errors import ApiError, from_library_error, not_found, too_large
from igprm.serve.lru import LRUStore

logger = logging.getLogger(__name__)

#: Seeds of the synthetic scenes offered as maps (the synthetic model's own kind of map).
SYNTHETIC_SEEDS: tuple[int, ...] = (7, 12, 31)
#: Grey levels of the drawn map: free, obstacle, unknown (as map_saver writes them).
FREE_GREY, OBSTACLE_GREY, UNKNOWN_GREY = 254, 0, 205
_SAFE_NAME = re.compile(r"[^A-Za-z0-9._-]+")


@dataclass(eq=False)
class MapEntry:
    """One map the server knows.

    Attributes:
        id: the map id used in the API.
        name: a label for people.
        source: "bundled", "synthetic" or "upload".
        width, height: pixels; resolution: m/px; origin: (x, y, yaw) as in map_server YAML.
        model: the bundled model that suits the map: the map-file model
            (:data:`igprm.model.resolve.DEFAULT_MAP_MODEL`) or "synthetic" for scenes in pixels.
    """

    id: str
    name: str
    source: str
    width: int
    height: int
    resolution: float
    origin: tuple[float, float, float]
    model: str
    loader: Callable[[], Grid] | None = None
    _grid: Grid | None = field(default=None, repr=False)
    _png: bytes | None = field(default=None, repr=False)
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    @property
    def pixels(self) -> int:
        return self.width * self.height

    def grid(self) -> Grid:
        """The map as a :class:`Grid` (loaded on first use)."""
        with self._lock:
            if self._grid is None:
                if self.loader is None:
                    raise MapError(f"map {self.id!r} has no data")
                self._grid = self.loader()
            return self._grid

    def png(self) -> bytes:
        """The map drawn as an 8-bit grey PNG (H, W): free 254, obstacle 0, unknown 205."""
        if self._png is None:
            self._png = render_map_png(self.grid())
        return self._png

    def to_dict(self) -> dict[str, Any]:
        return {"id": self.id, "name": self.name, "source": self.source, "width": self.width,
                "height": self.height, "resolution": self.resolution, "origin": list(self.origin),
                "model": self.model, "image": f"/api/maps/{self.id}/image"}


def render_map_png(grid: Grid) -> bytes:
    """PNG bytes of ``grid`` drawn in grey (see :meth:`MapEntry.png`)."""
    grey = np.full(grid.shape, FREE_GREY, dtype=np.uint8)
    unknown = grid.layers.get("unknown")
    grey[grid.occupancy] = OBSTACLE_GREY
    if unknown is not None:
        grey[unknown > 0] = UNKNOWN_GREY
    buf = io.BytesIO()
    Image.fromarray(grey).save(buf, format="PNG")
    return buf.getvalue()


def _entry_from_grid(map_id: str, name: str, source: str, grid: Grid, model: str) -> MapEntry:
    return MapEntry(map_id, name, source, grid.width, grid.height, grid.resolution,
                    tuple(grid.origin), model, None, grid)  # type: ignore[arg-type]


def _bundled_entries() -> list[MapEntry]:
    from igprm.mapio import bundled_maps, load_map, read_map_yaml

    out = []
    for name, path in bundled_maps().items():
        meta = read_map_yaml(path)
        with Image.open(meta.image) as im:
            w, h = im.size
        out.append(MapEntry(name, name, "bundled", int(w), int(h), float(meta.resolution),
                            tuple(float(v) for v in meta.origin), DEFAULT_MAP_MODEL,  # type: ignore[arg-type]
                            loader=lambda p=path: load_map(p)))
    return out


def _synthetic_entry(seed: int) -> MapEntry:
    from igprm.envs.synthetic import SIZE, generate_scene

    def load() -> Grid:
        return Grid(generate_scene(seed).occupancy)

    return MapEntry(f"synthetic-{seed}", f"synthetic scene {seed}", "synthetic", SIZE, SIZE, 1.0,
                    (0.0, 0.0, 0.0), "synthetic", loader=load)


class MapStore:
    """Bundled and synthetic maps (always there) plus the uploads of this session.

    Args:
        max_map_pixels: maps above this many pixels are refused (413).
        capacity: uploads kept; the least recently used is dropped beyond it.
    """

    def __init__(self, max_map_pixels: int, capacity: int) -> None:
        self.max_map_pixels = int(max_map_pixels)
        fixed = [_synthetic_entry(s) for s in SYNTHETIC_SEEDS] + _bundled_entries()
        self._fixed = {e.id: e for e in fixed}
        self._uploads: LRUStore[str, MapEntry] = LRUStore(capacity)

    def list(self) -> list[MapEntry]:
        """Synthetic scenes, bundled maps, then uploads (oldest first)."""
        uploads = [e for e in (self._uploads.get(k) for k in self._uploads.keys()) if e is not None]
        return [*self._fixed.values(), *uploads]

    def get(self, map_id: str) -> MapEntry:
        """The map ``map_id``; 404 when unknown, 413 when above the pixel cap."""
        entry = self._fixed.get(map_id) or self._uploads.get(map_id)
        if entry is None:
            raise not_found("map", f"unknown map id {map_id!r}; GET /api/maps lists the maps "
                                   "(uploads are kept for this server session only)")
        self.check_size(entry.width, entry.height, entry.id)
        return entry

    def check_size(self, width: int, height: int, what: str) -> None:
        """413 when a ``width`` x ``height`` map exceeds the pixel cap."""
        if width * height > self.max_map_pixels:
            raise too_large(f"{what} is {width}x{height} = {width * height:,} px, above the server's "
                            f"map limit of {self.max_map_pixels:,} px (igprm serve --max-map-pixels)")

    def add_upload(self, image: bytes, image_name: str, yaml_text: bytes | None = None,
                   resolution: float | None = None) -> MapEntry:
        """Read an uploaded map: an image alone (map_server defaults, ``resolution`` m/px or
        1 m/px) or a map_server YAML with its image. Returns the stored entry.

        Raises:
            ApiError: 400 for unreadable files (not an image, malformed YAML), 413 for
                maps above the pixel cap.
        """
        digest = hashlib.sha256()
        for part in (image, b"\0", yaml_text or b"", b"\0", repr(resolution).encode()):
            digest.update(part)
        map_id = f"upload-{digest.hexdigest()[:16]}"
        known = self._uploads.get(map_id)
        if known is not None:
            return known
        if not image:
            raise ApiError(400, "invalid_map", "the uploaded image file is empty")
        width, height, fmt = image_header(image)
        self.check_size(width, height, f"uploaded image {image_name!r}")
        grid = _read_upload(image, image_name, fmt, yaml_text, resolution)
        label = Path(image_name).name or "uploaded map"
        metric = yaml_text is not None or resolution is not None
        entry = _entry_from_grid(map_id, label, "upload", grid, DEFAULT_MAP_MODEL if metric else "synthetic")
        self._uploads.put(map_id, entry)
        logger.info("stored upload %s: %dx%d px at %g m/px", map_id, grid.width, grid.height, grid.resolution)
        return entry


def image_header(data: bytes) -> tuple[int, int, str]:
    """(width, height, Pillow format) read from an image's header without decoding it.

    Raises:
        ApiError: 400 when the bytes are not an image Pillow knows, 413 for images so large
            that Pillow refuses to open them.
    """
    try:
        with Image.open(io.BytesIO(data)) as im:
            return int(im.size[0]), int(im.size[1]), str(im.format or "")
    except Image.DecompressionBombError as exc:
        raise too_large(f"the uploaded image is too large: {exc}") from None
    except (UnidentifiedImageError, OSError, SyntaxError, ValueError):
        raise ApiError(400, "invalid_map", "the uploaded file is not an image (expected PGM or PNG, "
                                           "or another format Pillow reads)") from None


_FORMAT_SUFFIX = {"PPM": ".pgm", "PNG": ".png", "JPEG": ".jpg", "BMP": ".bmp", "TIFF": ".tif", "GIF": ".gif"}


def _safe_name(name: str, fmt: str) -> str:
    """A plain file name for an upload (at most 100 characters before the suffix: file
    systems refuse names past 255 bytes), with a suffix Pillow's format agrees with."""
    stem = _SAFE_NAME.sub("_", Path(name or "map").stem).strip("._")[:100] or "map"
    suffix = Path(name or "").suffix.lower()
    from igprm.mapio import image_suffixes

    if suffix not in image_suffixes():
        suffix = _FORMAT_SUFFIX.get(fmt, ".png")
    return stem + suffix


def _read_upload(image: bytes, image_name: str, fmt: str, yaml_text: bytes | None,
                 resolution: float | None) -> Grid:
    """Write the upload into a private temporary folder and read it with igprm.load_map."""
    from igprm.mapio import load_map

    with tempfile.TemporaryDirectory(prefix="igprm-upload-") as tmp:
        folder = Path(tmp)
        fname = _safe_name(image_name, fmt)
        (folder / fname).write_bytes(image)
        try:
            if yaml_text is None:
                grid = load_map(folder / fname)
                if resolution is not None:
                    grid = Grid(grid.occupancy, resolution, grid.origin, grid.layers)
            else:
                meta = _parse_yaml(yaml_text)
                meta["image"] = fname  # the uploaded image, whatever name the YAML gives
                (folder / "map.yaml").write_text(yaml.safe_dump(meta), encoding="utf-8")
                grid = load_map(folder / "map.yaml")
        except MapError as exc:
            raise from_library_error(MapError(str(exc).replace(f"{folder}/", "").replace(str(folder), ""))) from None
    return grid


def _parse_yaml(text: bytes) -> dict[str, Any]:
    from igprm.mapio import safe_load_yaml

    try:
        meta = safe_load_yaml(text.decode("utf-8"))
    except (UnicodeDecodeError, yaml.YAMLError) as exc:
        raise ApiError(400, "invalid_map", f"the map YAML cannot be parsed: {' '.join(str(exc).split())[:300]}") from None
    if not isinstance(meta, dict):
        raise ApiError(400, "invalid_map", "the map YAML must be a mapping with image, resolution and origin")
    if "image" not in meta:
        raise ApiError(400, "invalid_map", "the map YAML has no 'image' key")
    return meta
