"""Map files: ROS map_server YAML + image pairs, bare occupancy images, ``.npy`` arrays,
and cost-map files.

Reading follows ROS map_server's image interpretation as documented on the ROS wiki
(http://wiki.ros.org/map_server, "Value Interpretation") and implemented by ROS 1
``map_server/src/image_loader.cpp`` (ros-planning/navigation) and Nav2
``nav2_map_server/src/map_io.cpp`` (ros-navigation/navigation2, the per-pixel loader used up
to ROS 2 Jazzy). For a pixel with colour mean ``x`` over its channels (``maxval`` = 255 for
8-bit, 65535 for 16-bit images):

* ``p = (maxval - x) / maxval``, or ``p = x / maxval`` when ``negate`` is set (computed as
  the wiki and ROS 1 write it; Nav2's ``1 - x / maxval`` can differ in the last bit, which
  matters only when ``p`` equals a threshold exactly, e.g. x = 204 and free_thresh 0.2);
* ``trinary`` (default): occupied (100) if ``p > occupied_thresh``, free (0) if
  ``p < free_thresh``, else unknown (-1). When the image has an alpha channel, the alpha
  value is averaged in with R, G and B (both implementations do this "to preserve existing
  behaviour"); an opaque pixel therefore reads a little lighter.
* ``scale``: alpha is not averaged in; any pixel that is not fully opaque is unknown;
  otherwise 100 / 0 as above and in between ``rint((p - free) / (occ - free) * 100)``
  (Nav2's formula; ROS 1 writes ``1 + 98 * ratio``).
* ``raw``: ``v = round(x / maxval * 255)``; ``0 <= v <= 100`` is the occupancy value,
  anything else (e.g. 255) unknown. As in Nav2, ``negate`` does not apply in raw mode
  (ROS 1 applies it).

Differences from the Nav2 loader on its ``main`` branch since PR #5071 (2025): that one
converts colour with GraphicsMagick's luma weights instead of the mean, uses ``>=`` / ``<=``
at the thresholds, and treats non-opaque pixels as unknown in trinary mode too. They agree
on grey images without alpha, which is what map_saver writes and what every bundled map is
except ``cic.png`` (whose alpha is fully opaque).

A :class:`~igprm.grid.Grid` built from those values has ``occupancy = value == 100``
(Nav2's static layer default ``lethal_cost_threshold`` of 100), plus unknown cells when
``unknown_is_obstacle``. Layers: ``"unknown"`` (float32, 1.0 where unknown), present only
when some cell is unknown; ``"occupancy_prob"`` (float32 value / 100, 0 where unknown),
present only when a scale or raw map holds values strictly between 0 and 100. Rows stay
in image order (row 0 at the top); map_server's OccupancyGrid flips them, the Grid's
pixel/world conversion accounts for that.
"""

from __future__ import annotations

import difflib
import functools
import hashlib
import logging
import math
import os
import re
import reprlib
import struct
import sys
import tokenize
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from igprm.arraycheck import check_plain_array
from igprm.costmap import check_cost_map
from igprm.errors import CostMapError, IgprmError, MapError, ParameterError
from igprm.grid import Grid
from igprm.maplimits import MAX_MAP_PIXELS_ENV, check_map_size, max_map_pixels

if TYPE_CHECKING:
    from PIL import Image

logger = logging.getLogger(__name__)

PathLike = str | os.PathLike[str]

MODES: tuple[str, ...] = ("trinary", "scale", "raw")
#: map_server's defaults for a bare image (ROS 1 ``map_server <image> <resolution>``).
DEFAULT_NEGATE = False
DEFAULT_OCCUPIED_THRESH = 0.65
DEFAULT_FREE_THRESH = 0.196
#: OccupancyGrid cell values.
UNKNOWN, FREE, OCCUPIED = -1, 0, 100
#: Pixel values written by map_saver in trinary mode.
SAVER_FREE, SAVER_OCCUPIED, SAVER_UNKNOWN = 254, 0, 205

YAML_SUFFIXES = (".yaml", ".yml")
#: The keys Nav2's ``loadMapYaml`` (nav2_map_server/src/map_io.cpp) reads without a default,
#: in its order; only ``mode`` has one (trinary).
REQUIRED_KEYS: tuple[str, ...] = ("image", "resolution", "origin", "free_thresh", "occupied_thresh",
                                  "negate")
#: Required keys that ``strict=False`` fills with map_server's bare-image defaults.
LENIENT_DEFAULTS: dict[str, Any] = {"free_thresh": DEFAULT_FREE_THRESH,
                                    "occupied_thresh": DEFAULT_OCCUPIED_THRESH, "negate": DEFAULT_NEGATE}
_KNOWN_KEYS = frozenset({*REQUIRED_KEYS, "mode"})
#: A decimal number as yaml-cpp's ``as<double>`` reads a (quoted) string scalar.
_DECIMAL = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")
#: yaml-cpp's spellings of a bool (lower, capitalised and upper case of each).
_YAML_TRUE = frozenset(v for w in ("y", "yes", "true", "on") for v in (w, w.capitalize(), w.upper()))
_YAML_FALSE = frozenset(v for w in ("n", "no", "false", "off") for v in (w, w.capitalize(), w.upper()))
_MAPS_DIR = Path(__file__).resolve().parent / "data" / "maps"
#: Bounded reprs of YAML values for messages.
_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxlist, _REPR.maxdict, _REPR.maxstring, _REPR.maxother = 2, 4, 4, 40, 40


#: Suffixes Pillow opens that are known without asking it (asking loads every Pillow
#: plugin): map_saver's PGM and PNG (tests/test_fast_map_io.py checks them against Pillow).
COMMON_IMAGE_SUFFIXES = frozenset({".pgm", ".pbm", ".ppm", ".pnm", ".png"})
#: Pillow's default decompression-bomb limit (``Image.MAX_IMAGE_PIXELS``), for images read
#: without Pillow: larger ones go through Pillow, which warns or refuses.
PILLOW_MAX_IMAGE_PIXELS = int(1024 * 1024 * 1024 // 4 // 3)
#: Bytes of a PGM file in which :func:`read_pgm` looks for the whole header.
PGM_HEADER_BYTES = 4096
_PGM_WHITESPACE = b" \t\n\x0b\x0c\r"


def _pil_image() -> Any:
    """Pillow's ``Image`` module, imported on first use: an 8-bit binary PGM (what
    map_saver writes) is read and written without Pillow."""
    from PIL import Image

    return Image


@functools.cache
def image_suffixes() -> frozenset[str]:
    """Lower-case file suffixes Pillow can open (write-only formats left out)."""
    pil = _pil_image()
    exts = pil.registered_extensions()  # loads every Pillow plugin once: done lazily
    return frozenset(ext for ext, fmt in exts.items() if fmt in pil.OPEN)


def is_image_suffix(suffix: str) -> bool:
    """Whether Pillow opens files with this lower-case suffix (:func:`image_suffixes`),
    answered without loading Pillow's plugins for :data:`COMMON_IMAGE_SUFFIXES`."""
    return suffix in COMMON_IMAGE_SUFFIXES or suffix in image_suffixes()


@dataclass(frozen=True)
class MapMetadata:
    """The fields of a map_server YAML (defaults are map_server's bare-image defaults).

    Attributes:
        image: path of the occupancy image (resolved against the YAML's folder).
        resolution: metres per pixel.
        origin: (x, y, yaw) of the lower-left pixel in the map frame (m, m, rad).
        negate: True when black means free.
        occupied_thresh: occupancy probability above which a pixel is occupied.
        free_thresh: occupancy probability below which a pixel is free.
        mode: "trinary", "scale" or "raw".
    """

    image: Path
    resolution: float = 1.0
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)
    negate: bool = DEFAULT_NEGATE
    occupied_thresh: float = DEFAULT_OCCUPIED_THRESH
    free_thresh: float = DEFAULT_FREE_THRESH
    mode: str = "trinary"


# ------------------------------------------------------------------------- YAML fields
def _number(value: Any, key: str, where: Path) -> float:
    """A finite float from a YAML scalar (decimal strings accepted, as yaml-cpp reads them)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise MapError(f"{where}: '{key}' must be a number, got {_short(value)}")
    if isinstance(value, str) and not _DECIMAL.fullmatch(value):
        raise MapError(f"{where}: '{key}' must be a number, got {_short(value)}")
    try:
        out = float(value)
    except OverflowError as exc:  # an int beyond float range
        raise MapError(f"{where}: '{key}' must be finite, got {_short(value)}") from exc
    if not math.isfinite(out):
        raise MapError(f"{where}: '{key}' must be finite, got {_short(value)}")
    return out


def _short(value: Any) -> str:
    """A bounded ``repr`` of a YAML value for messages (a value built from YAML aliases can
    stand for billions of elements: plain ``repr`` would expand them all)."""
    return _REPR.repr(value)


def _negate(value: Any, where: Path) -> bool:
    """``negate`` as Nav2 reads it: an int (non-zero = true), else a bool (yaml-cpp's
    y/yes/true/on and n/no/false/off, in lower, capitalised or upper case)."""
    if isinstance(value, bool):
        return value
    if isinstance(value, int):
        return value != 0
    if isinstance(value, str):
        if value in _YAML_TRUE:
            return True
        if value in _YAML_FALSE:
            return False
        if re.fullmatch(r"[-+]?\d+", value):
            return int(value) != 0
    raise MapError(f"{where}: 'negate' must be 0, 1, true or false, got {_short(value)}")


def check_mode(mode: Any, where: str = "mode") -> str:
    """Return ``mode`` lower-cased if it names a map_server mode, else raise MapError."""
    if not isinstance(mode, str) or mode.strip().lower() not in MODES:
        raise MapError(f"{where}: unknown mode {_short(mode)}; expected one of {', '.join(MODES)}")
    return mode.strip().lower()


def _check_thresholds(occ: float, free: float, mode: str, where: Path) -> None:
    for key, val in (("occupied_thresh", occ), ("free_thresh", free)):
        if not 0.0 <= val <= 1.0:
            raise MapError(f"{where}: '{key}' must lie in [0, 1], got {val:g}")
    if free > occ:
        raise MapError(f"{where}: free_thresh ({free:g}) must not exceed occupied_thresh ({occ:g})")
    if mode == "scale" and free == occ:
        raise MapError(f"{where}: scale mode needs free_thresh < occupied_thresh, both are {occ:g}")


def safe_load_yaml(text: str) -> Any:
    """``yaml.safe_load`` with libyaml's C parser when PyYAML has it (the pure-Python one
    takes seconds on a few kilobytes of deeply nested brackets before failing), refusing
    documents whose aliases expand to more than :data:`YAML_ALIAS_ALLOWANCE` values beyond
    the text's length ("billion laughs": every later check or message that walks the
    values would take minutes).

    Raises:
        yaml.YAMLError: malformed YAML, also for nesting too deep for either parser, and
            alias bombs.
    """
    import yaml

    limit = len(text) + YAML_ALIAS_ALLOWANCE
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml's parser when PyYAML has it
    try:
        doc = yaml.load(text, Loader=loader)  # noqa: S506 (a safe loader)
        values = _expanded_values(doc, limit) if "*" in text else 0  # no alias without a '*'
    except RecursionError:
        raise yaml.YAMLError("nested too deeply") from None
    if values > limit:
        raise yaml.YAMLError(f"aliases expand the document to more than {limit:,} values (a YAML alias bomb)")
    return doc


#: Values (beyond one per character of text) that aliases may add to a YAML document.
YAML_ALIAS_ALLOWANCE = 100_000


def _expanded_values(doc: Any, limit: int) -> int:
    """How many values ``doc`` holds with every alias expanded (shared lists and mappings
    counted once per use), stopping at ``limit + 1``; a self-referencing one counts as
    ``limit + 1``."""
    sizes: dict[int, int] = {}

    def size(value: Any) -> int:
        if not isinstance(value, (list, dict)):
            return 1
        key = id(value)
        if key not in sizes:
            sizes[key] = limit + 1  # until known: a cycle is over the limit
            total = 1
            for item in (value.values() if isinstance(value, dict) else value):
                total = min(limit + 1, total + size(item))
            sizes[key] = total
        return sizes[key]

    return size(doc)


def read_map_yaml(path: PathLike, *, strict: bool = True) -> MapMetadata:
    """Read and check a map_server YAML file as Nav2's ``loadMapYaml`` does.

    Required keys (Nav2 reads each without a default and refuses the file without it):
    ``image`` (relative to the YAML's folder, or absolute), ``resolution`` (> 0 m/px),
    ``origin`` (exactly 3 numbers [x, y, yaw]), ``free_thresh``, ``occupied_thresh`` (in
    [0, 1], free <= occupied) and ``negate`` (an int, non-zero = true, or a bool). ``mode``
    defaults to trinary. Unknown extra keys are ignored with a warning, as map_server
    ignores them.

    Args:
        path: the YAML file.
        strict: True (default) refuses a file without ``free_thresh``,
            ``occupied_thresh`` or ``negate``, as map_server does; False fills them with
            map_server's bare-image defaults 0.196 / 0.65 / 0, with a warning, for
            hand-made files (such a file will not load in map_server).

    Raises:
        MapError: missing/unreadable file, malformed YAML, a missing (or misspelt) key
            named in the message, or a bad value; the message names the file.
    """
    where = Path(path)
    _check_file(where, "map YAML")
    doc = read_document(where, "yaml", MapError, "map YAML", plain=plain_map_yaml)
    if not isinstance(doc, dict):
        raise MapError(f"{where}: a map YAML must be a mapping of keys "
                       f"({', '.join(REQUIRED_KEYS)}), got {type(doc).__name__}")
    extra = sorted(str(k) for k in doc if k not in _KNOWN_KEYS)
    if extra:
        logger.warning("%s: ignoring unknown map YAML key(s) %s", where, ", ".join(extra))
    doc = _required_keys(doc, extra, where, strict)

    image = doc["image"]
    if not isinstance(image, str) or not image.strip():
        raise MapError(f"{where}: 'image' must be a non-empty file name, got {_short(image)}")
    image_path = Path(image)
    if not image_path.is_absolute():
        image_path = where.parent / image_path

    resolution = _number(doc["resolution"], "resolution", where)
    if resolution <= 0:
        raise MapError(f"{where}: 'resolution' must be a positive number of m/px, "
                       f"got {resolution:g}")

    origin = doc["origin"]
    if not isinstance(origin, (list, tuple)) or len(origin) != 3:
        got = f"{len(origin)} element(s)" if isinstance(origin, (list, tuple)) else repr(origin)
        raise MapError(f"{where}: 'origin' must be a list of 3 numbers [x, y, yaw] "
                       f"(map_server requires all 3), got {got}")
    origin3 = tuple(_number(v, "origin", where) for v in origin)

    mode = check_mode(doc.get("mode", "trinary"), f"{where}: 'mode'")
    negate = _negate(doc["negate"], where)
    occ = _number(doc["occupied_thresh"], "occupied_thresh", where)
    free = _number(doc["free_thresh"], "free_thresh", where)
    _check_thresholds(occ, free, mode, where)
    return MapMetadata(image_path, resolution, origin3, negate,  # type: ignore[arg-type]
                       occ, free, mode)


def _required_keys(doc: dict[Any, Any], extra: list[str], where: Path, strict: bool) -> dict[Any, Any]:
    """``doc`` with every key of :data:`REQUIRED_KEYS`, or MapError naming the missing ones
    (and the unknown keys that look like misspellings of them). With ``strict`` False the
    keys of :data:`LENIENT_DEFAULTS` are filled in, with a warning."""
    missing = [k for k in REQUIRED_KEYS if k not in doc]
    fillable = [k for k in missing if k in LENIENT_DEFAULTS]
    if not strict and fillable:
        logger.warning("%s: map YAML lacks %s; using map_server's defaults %s (lenient reading: "
                       "map_server itself refuses this file)", where, ", ".join(fillable),
                       ", ".join(f"{k}={LENIENT_DEFAULTS[k]:g}" for k in fillable))
        doc = {**doc, **{k: LENIENT_DEFAULTS[k] for k in fillable}}
        missing = [k for k in missing if k not in fillable]
    if not missing:
        return doc
    hints = []
    for key in missing:
        close = difflib.get_close_matches(key, extra, n=1, cutoff=0.75)
        if close:
            hints.append(f"'{close[0]}' looks like a misspelt '{key}'")
    hint = f" ({'; '.join(hints)})" if hints else ""
    lenient = ("" if not strict or not set(missing) <= set(LENIENT_DEFAULTS)
               else "; a lenient reading (strict=False, --lenient-map) fills in map_server's defaults")
    raise MapError(f"{where}: map YAML lacks required key(s) {', '.join(missing)}{hint}: "
                   f"map_server (Nav2 loadMapYaml) refuses a map without them{lenient}")


#: A line of a plain map YAML (:func:`plain_map_yaml`): a known key at the start of the
#: line, one ``: `` and a value without quotes, comments or flow mappings.
_PLAIN_LINE = re.compile(r"(image|mode|resolution|origin|negate|occupied_thresh|free_thresh): +([^'\"#{}&*!|>%@`\s][^'\"#{}&*!|>%@`]*?) *")
_PLAIN_TEXT = re.compile(r"[\x20-\x7e\n]*")
_PLAIN_INT = re.compile(r"-?(?:0|[1-9][0-9]*)")
_PLAIN_FLOAT = re.compile(r"-?[0-9]+\.[0-9]*(?:[eE][-+][0-9]+)?")
_PLAIN_LIST = re.compile(r"\[ *([^\[\],]+?(?: *, *[^\[\],]+?)*) *\]")
_PLAIN_FILE = re.compile(r"[A-Za-z0-9_/][A-Za-z0-9_./-]*\.[A-Za-z]{2,4}")
#: PyYAML's (YAML 1.1) bool words.
_PLAIN_BOOLS = {w: v for v, words in ((True, ("yes", "true", "on")), (False, ("no", "false", "off")))
                for word in words for w in (word, word.capitalize(), word.upper())}


def _plain_scalar(text: str) -> Any:
    """A plain scalar of :func:`plain_map_yaml` as PyYAML's safe loader resolves it (int,
    float, bool, a file name or a map_server mode), or None for anything else."""
    if _PLAIN_INT.fullmatch(text):
        return int(text)
    if _PLAIN_FLOAT.fullmatch(text):
        return float(text)
    if text in _PLAIN_BOOLS:
        return _PLAIN_BOOLS[text]
    if _PLAIN_FILE.fullmatch(text) or (text.isascii() and text.isalpha() and text.lower() in MODES):
        return text
    return None


def plain_map_yaml(text: str) -> dict[str, Any] | None:
    """The document of a map YAML as map_saver writes it (each known key once on its own
    line, numbers, a bool word, a file name, a mode, a flow list of numbers; blank lines
    and whole-line comments), parsed without PyYAML to what ``yaml.safe_load`` gives
    (tests/test_fast_map_io.py compares the two); None for any other text, which PyYAML
    then reads. Saves importing PyYAML (about 15 ms) on every fresh plan."""
    if not _PLAIN_TEXT.fullmatch(text):  # PyYAML refuses some control characters even in comments
        return None
    doc: dict[str, Any] = {}
    for line in text.split("\n"):
        if not line.strip(" ") or line.startswith("#"):
            continue
        match = _PLAIN_LINE.fullmatch(line)
        if match is None or match.group(1) in doc:
            return None
        value = match.group(2)
        if value.startswith("["):
            items = _PLAIN_LIST.fullmatch(value)
            if items is None:
                return None
            parsed = [_plain_scalar(item.strip(" ")) for item in items.group(1).split(",")]
            if any(isinstance(v, (bool, str)) or v is None for v in parsed):
                return None
        else:
            parsed = _plain_scalar(value)
            if parsed is None:
                return None
        doc[match.group(1)] = parsed
    return doc or None


def read_document(path: Path, kind: str, error: type[Exception] = MapError, what: str = "file",
                  label: str | None = None, plain: Any = None) -> Any:
    """The parsed YAML (``kind`` "yaml", :func:`safe_load_yaml`) or JSON (``kind`` "json")
    document at ``path``; ``error`` with a one-line message naming the file when it cannot be
    read, is not UTF-8 text, does not parse or nests too deeply (``label`` names the format
    in messages: "YAML", "JSON", "GeoJSON"). ``plain``: a parser of YAML texts that gives
    PyYAML's document or None (:func:`plain_map_yaml`), tried first."""
    label = label or ("JSON" if kind == "json" else "YAML")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{path}: not a text {label} file ({exc.reason})") from None
    except OSError as exc:
        raise error(f"{path}: cannot read {what}: {exc.strerror or exc}") from None
    if kind == "json":
        import json

        try:
            return json.loads(text)
        except RecursionError:
            raise error(f"{path}: malformed {label}: nested too deeply") from None
        except json.JSONDecodeError as exc:
            raise error(f"{path}: malformed {label}: {_first_line(exc)}") from None
    doc = plain(text) if plain is not None else None
    if doc is not None:
        return doc
    import yaml

    try:
        return safe_load_yaml(text)
    except yaml.YAMLError as exc:
        raise error(f"{path}: malformed {label}: {_first_line(exc)}") from None


def _first_line(exc: Exception) -> str:
    """The first lines of a YAML error, without PyYAML's long context dumps."""
    text = " ".join(str(exc).split())
    return text if len(text) <= 200 else text[:197] + "..."


# ------------------------------------------------------------------------ image pixels
def _check_file(path: Path, what: str, error: type[Exception] = MapError) -> None:
    # os.path, not Path.exists: a name the file system refuses (too long) is not found
    # rather than an OSError
    if not os.path.exists(path):
        raise error(f"{what} not found: {path}")
    if not os.path.isfile(path):
        raise error(f"{what} is not a file: {path}")


def _pil_to_array(im: Image.Image, where: Path) -> np.ndarray:
    """Pixels of a Pillow image as uint8/uint16 (H, W), (H, W, 2|3|4) (grey, LA, RGB, RGBA)."""
    mode = im.mode
    if mode in ("L", "LA", "RGB", "RGBA"):
        return np.asarray(im)
    if mode.startswith("I;16"):
        return np.asarray(im).astype(np.uint16)
    if mode == "I":  # Pillow opens 16-bit PGM (any maxval > 255, scaled to 65535) as "I"
        arr = np.asarray(im)
        if arr.size and (arr.min() < 0 or arr.max() > 65535):
            raise MapError(f"{where}: 32-bit integer image with values outside 0..65535 "
                           "is not an occupancy image")
        return arr.astype(np.uint16)
    if mode == "1":
        return np.asarray(im.convert("L"))
    if mode == "F":
        raise MapError(f"{where}: floating-point images are not occupancy images; "
                       "save it as 8- or 16-bit grey, or as a .npy array")
    has_alpha = "A" in mode or "a" in mode or "transparency" in im.info
    try:
        return np.asarray(im.convert("RGBA" if has_alpha else "RGB"))
    except ValueError as exc:
        raise MapError(f"{where}: cannot convert image mode {mode} to RGB: {exc}") from exc


#: What Pillow's decoders raise for damaged files besides OSError (truncated data, bad
#: tables, broken headers): each becomes a MapError / CostMapError.
DECODE_ERRORS: tuple[type[BaseException], ...] = (
    OSError, SyntaxError, ValueError, EOFError, struct.error, IndexError, KeyError, TypeError,
    ArithmeticError, MemoryError, RecursionError, tokenize.TokenError)


def open_image(path: Path, what: str, error: type[IgprmError] = MapError,
               max_pixels: int | None = None) -> Image.Image:
    """Open an image with Pillow, reading its header only, and refuse it before decoding
    when it declares more than ``max_pixels`` pixels (None: :func:`max_map_pixels`).
    Pillow's decompression-bomb guard and every header error surface as ``error``.
    The caller closes the image (use it in a ``with`` block)."""
    _check_file(path, what, error)
    pil = _pil_image()
    try:
        im = pil.open(path)
    except pil.DecompressionBombError as exc:
        raise error(f"{path}: image too large for Pillow's safety limit: {exc}") from exc
    except pil.UnidentifiedImageError as exc:
        raise error(f"{path}: not an image file Pillow can read") from exc
    except DECODE_ERRORS as exc:
        raise error(f"{path}: cannot read image header: {_reason(exc)}") from exc
    try:
        width, height = (int(v) for v in im.size)
        if width < 1 or height < 1:
            raise error(f"{path}: image has no pixels ({width}x{height})")
        check_map_size((height, width), str(path), error, max_pixels)
    except BaseException:
        im.close()
        raise
    return im


def _reason(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 160 else text[:157] + "..."


def pgm_layout(head: bytes) -> tuple[int, int, int] | None:
    """(width, height, data offset) of an 8-bit binary PGM (magic ``P5``, maxval 255) from
    the first bytes of its file, parsed as Pillow's PPM plugin parses a header (tokens
    separated by whitespace, ``#`` comments up to the end of their line between them, one
    whitespace byte after the maxval); None for any other file, another maxval, an empty
    image, or a header this parser does not take (a comment inside a token, a token over
    10 bytes, a header longer than ``head``): Pillow reads those."""
    if head[:2] != b"P5" or head[2:3] == b"" or head[2:3] not in _PGM_WHITESPACE:
        return None
    pos, tokens = 3, []
    while len(tokens) < 3:
        while pos < len(head) and (head[pos:pos + 1] in _PGM_WHITESPACE or head[pos:pos + 1] == b"#"):
            if head[pos:pos + 1] == b"#":
                ends = [i for i in (head.find(b"\n", pos), head.find(b"\r", pos)) if i >= 0]
                if not ends:
                    return None
                pos = min(ends)
            pos += 1
        start = pos
        while pos < len(head) and 48 <= head[pos] <= 57:  # ASCII digits
            pos += 1
        if pos == start or pos - start > 10 or pos >= len(head) or head[pos:pos + 1] not in _PGM_WHITESPACE:
            return None
        tokens.append(int(head[start:pos]))
        pos += 1  # the whitespace byte that ends the token
    width, height, maxval = tokens
    if maxval != 255 or width < 1 or height < 1:
        return None
    return width, height, pos


def read_pgm(path: Path, max_pixels: int | None = None, error: type[IgprmError] = MapError) -> np.ndarray | None:
    """The uint8 (H, W) pixels of an 8-bit binary PGM file (:func:`pgm_layout`) read
    straight into an array, the size checked from the header first (``error`` above
    ``max_pixels``, None: :func:`igprm.maplimits.max_map_pixels`); the same array Pillow
    decodes, without importing it (tests/test_fast_map_io.py compares the two). None for any
    other file, a truncated one, or one above Pillow's decompression-bomb limit: the caller
    reads those with Pillow, which gives its messages."""
    try:
        with open(path, "rb") as fh:
            layout = pgm_layout(fh.read(PGM_HEADER_BYTES))
            if layout is None:
                return None
            width, height, offset = layout
            pil = sys.modules.get("PIL.Image")
            bomb = pil.MAX_IMAGE_PIXELS if pil is not None else PILLOW_MAX_IMAGE_PIXELS
            if bomb is not None and width * height > bomb:
                return None
            check_map_size((height, width), str(path), error, max_pixels)
            flat = np.empty(width * height, dtype=np.uint8)
            fh.seek(offset)
            if fh.readinto(flat) != flat.size:
                return None
    except OSError:
        return None
    return flat.reshape(height, width)


def write_pgm(path: Path, grey: np.ndarray) -> None:
    """Write uint8 (H, W) grey levels as a binary PGM: the bytes Pillow's PPM writer gives
    for a mode-L image (``P5``, width, height, 255, the rows), without importing it."""
    arr = np.ascontiguousarray(grey)
    if arr.dtype != np.uint8 or arr.ndim != 2:
        raise MapError(f"a PGM needs uint8 (H, W) grey levels, got {arr.dtype} {arr.shape}")
    with open(path, "wb") as fh:
        fh.write(b"P5\n%d %d\n255\n" % (arr.shape[1], arr.shape[0]))
        fh.write(arr.data)


def read_image_pixels(path: PathLike, *, max_pixels: int | None = None) -> np.ndarray:
    """Read an image file with Pillow (first frame); an 8-bit binary PGM with
    :func:`read_pgm` (the same pixels, faster, Pillow not imported).

    The size is checked from the header before decoding: an image declaring more than
    ``max_pixels`` (None: :func:`igprm.maplimits.max_map_pixels`, 25,000,000 unless
    ``$IGPRM_MAX_MAP_PIXELS`` says otherwise) is refused without allocating its pixels.

    Returns:
        uint8 or uint16 array: (H, W) grey, or (H, W, 2) grey+alpha, (H, W, 3) RGB,
        (H, W, 4) RGBA. 16-bit PGMs come back scaled to 0..65535 and 8-bit ones with a
        maxval below 255 to 0..255, so that ``value / dtype max`` is ``value / maxval``.

    Raises:
        MapError: missing file, a file Pillow cannot decode, or one above the size limit.
    """
    where = Path(path)
    _check_file(where, "image file")
    arr = read_pgm(where, max_pixels)
    if arr is not None:
        return arr
    pil = _pil_image()
    with open_image(where, "image file", MapError, max_pixels) as im:
        try:
            im.load()
            arr = _pil_to_array(im, where)
        except MapError:
            raise
        except pil.DecompressionBombError as exc:
            raise MapError(f"{where}: image too large for Pillow's safety limit: {exc}") from exc
        except DECODE_ERRORS as exc:
            raise MapError(f"{where}: cannot decode image: {_reason(exc)}") from exc
    if arr.ndim < 2 or arr.shape[0] < 1 or arr.shape[1] < 1:
        raise MapError(f"{where}: image has no pixels (shape {arr.shape})")
    return arr


# ------------------------------------------------------------- map_server interpretation
def _values_from_mean(mean: np.ndarray, maxval: float, mode: str, negate: bool,
                      occupied_thresh: float, free_thresh: float) -> np.ndarray:
    """int8 cell values from per-pixel channel means (same shape), alpha aside."""
    if mode == "raw":
        v = np.floor(mean * (255.0 / maxval) + 0.5)
        return np.where((v >= FREE) & (v <= OCCUPIED), v, UNKNOWN).astype(np.int8)
    occ = mean / maxval if negate else (maxval - mean) / maxval
    out = np.full(mean.shape, UNKNOWN, dtype=np.int8)
    out[occ < free_thresh] = FREE
    out[occ > occupied_thresh] = OCCUPIED
    if mode == "scale":
        between = (occ >= free_thresh) & (occ <= occupied_thresh)
        ratio = (occ[between] - free_thresh) / (occupied_thresh - free_thresh)
        out[between] = np.rint(ratio * 100.0).astype(np.int8)
    return out


def _grey_table(mode: str, negate: bool, occupied_thresh: float, free_thresh: float) -> np.ndarray:
    """int8 (256,): the cell value of each 8-bit grey level, :func:`map_server_values`'
    table over channel sums taken at every third sum (grey x stands for R = G = B = x)."""
    return _values_from_mean(np.arange(255 * 3 + 1, dtype=np.float64) / 3, 255.0, mode, negate,
                             occupied_thresh, free_thresh)[::3]


def _class_mask(grey: np.ndarray, member: np.ndarray) -> np.ndarray:
    """bool (H, W): ``member[grey]`` for uint8 ``grey`` and a bool (256,) table; a
    comparison of the grey levels where the members form one run of levels (as every
    class does in trinary mode), which is faster than a table look-up and needs no index
    array (numpy's look-up makes an 8-byte index per cell)."""
    levels = np.flatnonzero(member)
    if len(levels) == 0:
        return np.zeros(grey.shape, dtype=bool)
    lo, hi = int(levels[0]), int(levels[-1])
    if hi - lo + 1 != len(levels):
        return member[grey]
    if lo == 0 and hi == 255:
        return np.ones(grey.shape, dtype=bool)
    if lo == 0:
        return grey <= hi
    if hi == 255:
        return grey >= lo
    out = grey >= lo
    out &= grey <= hi
    return out


def _grid_from_pixels(pixels: np.ndarray, meta: MapMetadata, unknown_is_obstacle: bool) -> Grid:
    """``grid_from_values(map_server_values(pixels, ...))`` for a map's pixels and
    metadata; for 8-bit grey images the cell classes come straight from the grey levels
    (:func:`_class_mask` over :func:`_grey_table`), without the values array (the same
    Grid: tests/test_fast_map_io.py compares the two)."""
    if pixels.dtype != np.uint8 or pixels.ndim != 2:
        values = map_server_values(pixels, mode=meta.mode, negate=meta.negate,
                                   occupied_thresh=meta.occupied_thresh, free_thresh=meta.free_thresh)
        return grid_from_values(values, resolution=meta.resolution, origin=meta.origin,
                                unknown_is_obstacle=unknown_is_obstacle)
    mode = check_mode(meta.mode)
    _check_thresholds(float(meta.occupied_thresh), float(meta.free_thresh), mode, Path("<arguments>"))
    table = _grey_table(mode, bool(meta.negate), float(meta.occupied_thresh), float(meta.free_thresh))
    unknown_levels = table == UNKNOWN
    occupancy = _class_mask(pixels, (table == OCCUPIED) | (unknown_levels & unknown_is_obstacle))
    layers: dict[str, np.ndarray] = {}
    unknown = _class_mask(pixels, unknown_levels) if unknown_levels.any() else None
    if unknown is not None and unknown.any():
        layers["unknown"] = unknown.astype(np.float32)
    between = (table > FREE) & (table < OCCUPIED)
    if between.any() and _class_mask(pixels, between).any():
        values = table[pixels]
        layers["occupancy_prob"] = np.where(values == UNKNOWN, 0, values).astype(np.float32) / 100.0
    return Grid(occupancy, meta.resolution, tuple(meta.origin), layers)  # type: ignore[arg-type]


def map_server_values(pixels: np.ndarray, *, mode: str = "trinary", negate: bool = False,
                      occupied_thresh: float = DEFAULT_OCCUPIED_THRESH,
                      free_thresh: float = DEFAULT_FREE_THRESH) -> np.ndarray:
    """The OccupancyGrid values map_server computes for an image (see the module docstring).

    Args:
        pixels: uint8 or uint16 (H, W) grey, (H, W, 2) grey+alpha, (H, W, 3) RGB or
            (H, W, 4) RGBA, as :func:`read_image_pixels` returns.
        mode, negate, occupied_thresh, free_thresh: the YAML's fields.

    Returns:
        int8 (H, W) in image row order: -1 unknown, 0 free .. 100 occupied.
    """
    mode = check_mode(mode)
    _check_thresholds(float(occupied_thresh), float(free_thresh), mode, Path("<arguments>"))
    arr = np.asarray(pixels)
    if arr.dtype == np.uint8:
        maxval = 255.0
    elif arr.dtype == np.uint16:
        maxval = 65535.0
    else:
        raise MapError(f"pixels must be uint8 or uint16, got dtype {arr.dtype}")
    if arr.ndim == 3 and arr.shape[2] == 1:
        arr = arr[..., 0]
    if arr.ndim == 2:
        colour, alpha = arr, None
    elif arr.ndim == 3 and arr.shape[2] in (2, 3, 4):
        colour = arr[..., :-1] if arr.shape[2] in (2, 4) else arr
        alpha = arr[..., -1] if arr.shape[2] in (2, 4) else None
        if colour.shape[2] == 1:
            colour = colour[..., 0]
    else:
        raise MapError(f"pixels must be (H, W) or (H, W, 2|3|4), got shape {arr.shape}")
    args = (maxval, mode, bool(negate), float(occupied_thresh), float(free_thresh))

    # Channel sum over R, G, B (a grey value stands for three equal channels), plus alpha
    # in trinary mode; the mean is sum / count, as both implementations compute it.
    count = 4 if mode == "trinary" and alpha is not None else 3
    if arr.dtype == np.uint8 and colour.ndim == 2 and alpha is None:
        return _grey_table(*args[1:])[colour]
    wide = np.uint32 if arr.dtype == np.uint16 else np.uint16
    total = colour.astype(wide) * 3 if colour.ndim == 2 else colour.sum(axis=2, dtype=wide)
    if count == 4:
        total += alpha
    if arr.dtype == np.uint8:  # look-up table over every possible sum: fast for big maps
        lut = _values_from_mean(np.arange(255 * count + 1, dtype=np.float64) / count, *args)
        values = lut[total]
    else:
        values = _values_from_mean(total / float(count), *args)
    if mode == "scale" and alpha is not None:
        values[alpha < maxval] = UNKNOWN
    return values


def read_map_values(path: PathLike, *, strict: bool = True) -> tuple[np.ndarray, MapMetadata]:
    """map_server's cell values for a map YAML or a bare occupancy image.

    A bare image uses map_server's defaults (trinary, negate 0, occupied_thresh 0.65,
    free_thresh 0.196), resolution 1.0 and origin (0, 0, 0). ``strict`` is passed to
    :func:`read_map_yaml`.

    Returns:
        (values, metadata): int8 (H, W) in image row order (-1 unknown, 0..100), and the
        metadata used.
    """
    pixels, meta = _read_map_pixels(Path(path), strict)
    values = map_server_values(pixels, mode=meta.mode, negate=meta.negate,
                               occupied_thresh=meta.occupied_thresh, free_thresh=meta.free_thresh)
    return values, meta


def _read_map_pixels(where: Path, strict: bool) -> tuple[np.ndarray, MapMetadata]:
    """The image pixels (:func:`read_image_pixels`) and metadata of a map YAML or a bare
    occupancy image (map_server's defaults, see :func:`read_map_values`)."""
    if where.suffix.lower() in YAML_SUFFIXES:
        meta = read_map_yaml(where, strict=strict)
        if not os.path.exists(meta.image):  # False for names too long, unlike Path.exists
            raise MapError(f"{where}: image file {meta.image} named by 'image' not found")
    else:
        meta = MapMetadata(where)
    return read_image_pixels(meta.image), meta


def grid_from_values(values: np.ndarray, *, resolution: float = 1.0,
                     origin: Sequence[float] = (0.0, 0.0, 0.0),
                     unknown_is_obstacle: bool = True) -> Grid:
    """A Grid from OccupancyGrid values (int (H, W), image row order, -1 unknown, 0..100).

    Obstacle = value 100, plus unknown cells when ``unknown_is_obstacle``. Adds the
    ``"unknown"`` layer when a cell is unknown and ``"occupancy_prob"`` when a value lies
    strictly between 0 and 100.
    """
    v = np.asarray(values)
    if v.ndim != 2 or not np.issubdtype(v.dtype, np.integer):
        raise MapError(f"map values must be an integer (H, W) array, got {v.dtype} {v.shape}")
    if v.size and (v.min() < UNKNOWN or v.max() > OCCUPIED):
        bad = (v < UNKNOWN) | (v > OCCUPIED)
        raise MapError(f"map values must lie in -1..100, found {int(v[bad][0])}")
    unknown = v == UNKNOWN
    occupancy = v == OCCUPIED
    n_unknown, n_occupied = np.count_nonzero(unknown), np.count_nonzero(occupancy)
    layers: dict[str, np.ndarray] = {}
    if n_unknown:
        if unknown_is_obstacle:
            occupancy |= unknown
        layers["unknown"] = unknown.astype(np.float32)
    if n_unknown + n_occupied + np.count_nonzero(v == FREE) < v.size:  # a value strictly between 0 and 100
        layers["occupancy_prob"] = np.where(unknown, 0, v).astype(np.float32) / 100.0
    return Grid(occupancy, resolution, tuple(origin), layers)  # type: ignore[arg-type]


# ------------------------------------------------------------------------------ loading
def read_npy(path: Path, what: str = ".npy array", error: type[IgprmError] = MapError,
             max_pixels: int | None = None, ndim: int | None = 2) -> np.ndarray:
    """A plain (bool, integer or float; no pickles) array from a ``.npy`` file, its header
    checked before the data is read: dtype and shape by
    :func:`igprm.arraycheck.check_plain_array` (``ndim`` dimensions, 2 = a non-empty (H, W)
    array), at most ``max_pixels`` values (None: :func:`igprm.maplimits.max_map_pixels`),
    and as many data bytes as the header declares.

    Raises:
        ``error``: missing, truncated or damaged file, objects, strings, records, dates or
            complex numbers, another number of dimensions, format versions other than
            1.0 / 2.0, or more values than the limit; the message names the file.
    """
    _check_file(path, what, error)
    cap = max_map_pixels() if max_pixels is None else int(max_pixels)
    try:
        with open(path, "rb") as fh:
            version = np.lib.format.read_magic(fh)
            if version == (1, 0):
                shape, _, dtype = np.lib.format.read_array_header_1_0(fh)
            elif version == (2, 0):
                shape, _, dtype = np.lib.format.read_array_header_2_0(fh)
            else:
                raise ValueError(f"unsupported .npy format version {version[0]}.{version[1]}")
            data_start = fh.tell()
    except OSError as exc:
        raise error(f"{path}: cannot read {what}: {exc.strerror or exc}") from exc
    except DECODE_ERRORS as exc:  # bad magic, header or dtype description
        raise error(f"{path}: not a plain .npy array ({_reason(exc)})") from exc
    count = math.prod(int(n) for n in shape)
    if count > cap:
        raise error(f"{path}: the array declares shape {tuple(shape)} = {count:,} values, above the "
                    f"limit of {cap:,} px; crop or downsample it, or raise {MAX_MAP_PIXELS_ENV}")
    check_plain_array(dtype, shape, f"{path}: {what}", error, ndim=ndim)
    need = count * dtype.itemsize
    have = path.stat().st_size - data_start
    if have < need:
        raise error(f"{path}: truncated .npy file: the header declares {need:,} bytes of data, "
                    f"the file holds {have:,}")
    try:
        arr = np.load(path, allow_pickle=False)
    except OSError as exc:
        raise error(f"{path}: cannot read {what}: {exc.strerror or exc}") from exc
    except DECODE_ERRORS as exc:
        raise error(f"{path}: not a plain .npy array ({_reason(exc)})") from exc
    if not isinstance(arr, np.ndarray):
        raise error(f"{path}: expected a single array in the .npy file")
    return arr


def _load_npy(path: Path) -> Grid:
    arr = read_npy(path, ".npy map")
    try:
        return Grid(arr)
    except MapError as exc:
        raise MapError(f"{path}: {exc}") from exc


def load_map(path: PathLike, *, unknown_is_obstacle: bool = True, strict: bool = True) -> Grid:
    """Read a map as ROS map_server reads it.

    Args:
        path: a map_server YAML (``.yaml``/``.yml``) with its image; a bare occupancy image
            (any format Pillow opens, e.g. ``.pgm``/``.png``), read with map_server's
            defaults at 1 m/px and origin (0, 0, 0); or a ``.npy`` array (bool, or numeric
            with non-zero = obstacle) at 1 m/px.
        unknown_is_obstacle: whether unknown cells are obstacles (default) or free.
        strict: a map YAML must carry every key map_server requires (default); False fills
            a missing ``free_thresh`` / ``occupied_thresh`` / ``negate`` with map_server's
            defaults, with a warning (see :func:`read_map_yaml`).

    Images and arrays declaring more than :func:`igprm.maplimits.max_map_pixels` pixels
    are refused from their header, before decoding.

    Returns:
        Grid with occupancy (H, W), resolution (m/px), origin (x, y, yaw) and the
        ``"unknown"`` / ``"occupancy_prob"`` layers described in the module docstring.

    Raises:
        MapError: for every unreadable or malformed input; the message names the file.
    """
    where = Path(path)
    _check_file(where, "map file")
    suffix = where.suffix.lower()
    if suffix == ".npy":
        grid = _load_npy(where)
    elif suffix in YAML_SUFFIXES or is_image_suffix(suffix):
        pixels, meta = _read_map_pixels(where, strict)
        grid = _grid_from_pixels(pixels, meta, unknown_is_obstacle)
    else:
        raise MapError(f"{where}: unknown map file type {where.suffix!r}; expected a map_server "
                       ".yaml, an occupancy image (.pgm, .png, ...) or a .npy array")
    if logger.isEnabledFor(logging.INFO):  # the free share is a pass over the map
        logger.info("read map %s: %dx%d px at %g m/px, %.1f%% free", where, grid.width, grid.height,
                    grid.resolution, 100.0 * float(grid.free.mean()))
    return grid


# ------------------------------------------------------------------------------- saving
def grid_to_values(grid: Grid) -> np.ndarray:
    """OccupancyGrid values of a Grid, int8 (H, W) in image row order.

    -1 where the ``"unknown"`` layer is > 0.5, else 100 where occupied, else the
    ``"occupancy_prob"`` layer * 100 (rounded, at most 99) when present, else 0.
    """
    values = np.zeros(grid.shape, dtype=np.int8)
    prob = grid.layers.get("occupancy_prob")
    if prob is not None:
        values[:] = np.clip(np.rint(prob * 100.0), FREE, OCCUPIED - 1).astype(np.int8)
    values[grid.occupancy] = OCCUPIED
    unknown = grid.layers.get("unknown")
    if unknown is not None:
        values[unknown > 0.5] = UNKNOWN
    return values


def _pixels_for(values: np.ndarray, mode: str, negate: bool) -> np.ndarray:
    """uint8 pixels (H, W), or (H, W, 2) grey+alpha for scale, that map_server reads back
    as ``values`` under the thresholds save_map writes."""
    unknown = values == UNKNOWN
    if mode == "raw":  # map_saver: the value itself, 255 for unknown; negate is not applied
        return np.where(unknown, 255, values).astype(np.uint8)
    if mode == "trinary":  # map_saver's 254 / 0 / 205; in-between values are free here
        grey = np.full(values.shape, SAVER_FREE, dtype=np.uint8)
        grey[values == OCCUPIED] = SAVER_OCCUPIED
        grey[unknown] = SAVER_UNKNOWN
        return 255 - grey if negate else grey
    # scale: invert map_server's scale formula so that in-between values read back exactly
    v = values.astype(np.float64)
    occ = DEFAULT_FREE_THRESH + v / 100.0 * (DEFAULT_OCCUPIED_THRESH - DEFAULT_FREE_THRESH)
    occ[values == FREE] = 0.0
    occ[values == OCCUPIED] = 1.0
    shade = occ if negate else 1.0 - occ
    grey = np.floor(shade * 255.0 + 0.5).astype(np.uint8)
    grey[unknown] = 128
    alpha = np.where(unknown, 0, 255).astype(np.uint8)
    return np.stack([grey, alpha], axis=2)


def _write_pgm_ascii(path: Path, grey: np.ndarray) -> None:
    h, w = grey.shape
    rows = "\n".join(" ".join(map(str, row)) for row in grey.tolist())
    path.write_text(f"P2\n# written by igprm\n{w} {h}\n255\n{rows}\n", encoding="ascii")


def save_map(grid: Grid, yaml_path: PathLike, *, image_format: str | None = None,
             mode: str = "trinary", negate: bool = False, pgm_ascii: bool = False) -> Path:
    """Write ``grid`` as a map_server pair: ``yaml_path`` and the image beside it.

    The image gets the YAML's stem and ``image_format``'s suffix and is named relative in
    the YAML. Pixels follow map_saver: trinary 254 free / 0 occupied / 205 unknown (unknown =
    the ``"unknown"`` layer); raw the cell value (0/100, ``occupancy_prob`` in between, 255
    unknown); scale a grey + alpha PNG, unknown fully transparent, in-between values from
    ``occupancy_prob`` encoded so that they read back exactly. The YAML carries
    occupied_thresh 0.65 and free_thresh 0.196 (map_saver's values: 205 reads as unknown).
    With ``negate`` the grey values are inverted (raw excepted: map_server ignores negate
    there, so the pixels stay; ROS 1 map_server would apply it) and ``negate: 1`` is written.

    Args:
        grid: the map.
        yaml_path: output YAML path ending in .yaml or .yml; folders are created.
        image_format: "pgm" or "png"; default "png" for scale (it needs alpha), else "pgm".
        mode: "trinary", "scale" or "raw".
        negate: write the black = free convention.
        pgm_ascii: write PGM as P2 (ASCII) instead of P5 (binary).

    Returns:
        The YAML path.

    Raises:
        ParameterError: bad mode, format or path suffix, scale as PGM, pgm_ascii with PNG.
    """
    try:
        mode = check_mode(mode)
    except MapError as exc:
        raise ParameterError(str(exc)) from exc
    fmt = (image_format or ("png" if mode == "scale" else "pgm")).lower().lstrip(".")
    if fmt not in ("pgm", "png"):
        raise ParameterError(f"image_format must be 'pgm' or 'png', got {image_format!r}")
    if mode == "scale" and fmt == "pgm":
        raise ParameterError("scale mode marks unknown cells with transparency, which PGM "
                             "cannot hold: use image_format='png'")
    if pgm_ascii and fmt != "pgm":
        raise ParameterError("pgm_ascii=True needs image_format='pgm'")
    out = Path(yaml_path)
    if out.suffix.lower() not in YAML_SUFFIXES:
        raise ParameterError(f"yaml_path must end in .yaml or .yml, got {out}")
    if mode == "raw" and negate:
        logger.warning("%s: raw mode with negate=1: Nav2 ignores negate in raw mode, "
                       "ROS 1 map_server applies it", out)
    image_path = out.with_suffix(f".{fmt}")
    pixels = _pixels_for(grid_to_values(grid), mode, negate)
    out.parent.mkdir(parents=True, exist_ok=True)
    if pgm_ascii:
        _write_pgm_ascii(image_path, pixels)
    elif fmt == "pgm":
        write_pgm(image_path, pixels)
    else:
        _pil_image().fromarray(pixels).save(image_path, format="PNG")
    meta = {
        "image": image_path.name,
        "mode": mode,
        "resolution": float(grid.resolution),
        "origin": [float(v) for v in grid.origin],
        "negate": int(bool(negate)),
        "occupied_thresh": DEFAULT_OCCUPIED_THRESH,
        "free_thresh": DEFAULT_FREE_THRESH,
    }
    import yaml

    out.write_text(yaml.safe_dump(meta, sort_keys=False, default_flow_style=None), encoding="utf-8")
    logger.info("wrote map %s + %s (%s)", out, image_path.name, mode)
    return out


# ---------------------------------------------------------------------------- cost maps
def read_unit_file(path: PathLike, what: str, error: type[IgprmError] = MapError) -> np.ndarray:
    """The float32 values of a ``.npy`` array or a greyscale image file, as a cost map or a
    map layer is stored: 8-bit images as value / 255, 16-bit as value / 65535, 1-bit as
    0/1; headers checked against the size limit before decoding. The values are not
    checked (the caller knows their range).

    Raises:
        ``error``: missing or unreadable file, colour image, unknown file type, more pixels
            than :func:`igprm.maplimits.max_map_pixels`; the message names the file.
    """
    where = Path(path)
    _check_file(where, what, error)
    suffix = where.suffix.lower()
    if suffix == ".npy":
        return read_npy(where, f".npy {what}", error).astype(np.float32, copy=False)
    if not is_image_suffix(suffix):
        raise error(f"{where}: unknown {what} type {where.suffix!r}; expected .npy "
                    "or a greyscale image (.png, .pgm, ...)")
    grey = read_pgm(where, None, error)
    if grey is not None:  # Pillow's mode L
        return grey.astype(np.float32) / 255.0
    pil = _pil_image()
    with open_image(where, what, error) as im:
        try:
            im.load()
            imode = im.mode
            raw = np.asarray(im)
        except pil.DecompressionBombError as exc:
            raise error(f"{where}: image too large for Pillow's safety limit: {exc}") from exc
        except DECODE_ERRORS as exc:
            raise error(f"{where}: cannot read {what} image: {_reason(exc)}") from exc
    if imode == "L":
        return raw.astype(np.float32) / 255.0
    if imode.startswith("I;16") or (imode == "I" and raw.size and raw.min() >= 0 and raw.max() <= 65535):
        return raw.astype(np.float32) / 65535.0
    if imode == "1":
        return raw.astype(np.float32)
    raise error(f"{where}: {what} image has mode {imode}; expected a greyscale (8- or 16-bit) image")


def load_cost_map(path: PathLike, shape: Sequence[int] | None = None) -> np.ndarray:
    """Read a cost map file as float32 (H, W) in [0, 1] (1 = avoid).

    Args:
        path: a ``.npy`` array (finite values in [0, 1]) or a greyscale image: 8-bit as
            value / 255, 16-bit as value / 65535, so white = 1 = avoid and black = 0
            (:func:`read_unit_file`). Colour images are refused (convert them to grey first).
        shape: the (H, W) the cost map must have, or None.

    Raises:
        CostMapError: missing or unreadable file, colour image, NaN, values outside
            [0, 1], wrong shape, more pixels than :func:`igprm.maplimits.max_map_pixels`
            (checked from the header); the message names the file.
    """
    where = Path(path)
    arr = read_unit_file(where, "cost map file", CostMapError)
    try:
        return check_cost_map(arr, shape)
    except CostMapError as exc:
        raise CostMapError(f"{where}: {exc}") from exc


# ------------------------------------------------------------------------------ hashing
def map_hash(grid: Grid) -> str:
    """sha256 hex digest of a map's occupancy, shape, resolution and origin (layers aside).

    Two grids hash alike exactly when those are bit-identical; roadmaps store it to refuse
    other maps.
    """
    h = hashlib.sha256(b"igprm-map-v1")
    h.update(np.asarray(grid.shape, dtype="<i8").tobytes())
    h.update(np.asarray([grid.resolution, *grid.origin], dtype="<f8").tobytes())
    h.update(np.packbits(grid.occupancy, axis=None).tobytes())
    return h.hexdigest()


# ----------------------------------------------------------------------- bundled maps
def bundled_maps() -> dict[str, Path]:
    """The real-building maps shipped with igprm: name (the YAML's stem) -> YAML path.

    Sources and licences: ``igprm/data/maps/SOURCE.md``.
    """
    return {p.stem: p for p in sorted(_MAPS_DIR.glob("*.yaml"))}


def bundled_map_path(name: str) -> Path:
    """The YAML path of the bundled map ``name``; MapError listing the names if unknown."""
    maps = bundled_maps()
    if name not in maps:
        raise MapError(f"unknown bundled map {name!r}; available: {', '.join(maps) or 'none'}")
    return maps[name]
