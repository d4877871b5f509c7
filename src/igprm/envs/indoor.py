"""Indoor real-building environment: the paper's IN2D protocol on ROS map_server maps.

Protocol (section V-A of the paper, with the choices this package makes):

1. **Source maps.** Every map_server YAML of a folder (default: the bundled maps of
   :func:`igprm.mapio.bundled_maps` minus ``willow-full-0.05``, the same building as
   ``willow-full`` at a finer resolution). Each map's *building* is the leading run of
   letters of its name, lower-cased (``avz5floor_open`` -> ``avz``, ``willow-full`` ->
   ``willow``), so the five AVZ maps (one floor, several versions) stay together.
2. **Resize** so the shorter edge is 128 px, by area averaging (Pillow's box filter) of
   the source pixels. A resized cell is an obstacle when *any* occupied source pixel falls
   in it (thin SLAM walls, 1-2 source px, would otherwise vanish: at 5 cm/px a 2 px wall
   fills only a fifth of a 47 cm cell) or when at least half of it is unknown (unknown
   space, the outside of a building, counts as obstacle). Unknown means unknown as
   map_server reads the file, plus every 8-bit pixel of map_saver's unknown grey (205 in
   all colour channels): two bundled maps' YAMLs would read that grey as free floor
   (``rilo``: free_thresh 0.25; ``cic``: an RGBA PNG whose opaque alpha map_server averages
   in), which would turn the outside of those buildings into open floor.
3. **Crop** a random 64 x 64 window with at least 40 % free cells whose largest
   4-connected free region covers at least 25 % of the window. Maps smaller than the crop
   after resizing, or without such a window, are skipped with a warning; a folder left
   with none raises :class:`DatasetError`.
4. **Steps**: 20 square 4 x 4 step obstacles on fully free cells, not overlapping each
   other; each ``low`` (step_height 0.5) or ``high`` (1.0) with probability 1/2. Steps are
   not walls: the occupancy stays free there and they live in the ``"step_height"`` layer
   (0 = floor).
5. **Start and goal**: random free cell centres off every step, in one 4-connected region
   of free, step-free cells (so they are connected at zero expert cost under every
   intent, the strictest being ``wheeled_careful``), at least 32 px apart (Euclidean).

Expert cost: walls 1 always; ``wheeled_careful`` every step 1, ``legged_careful`` high
steps 1, ``wheeled_rapid`` and ``legged_rapid`` steps 0.
"""

from __future__ import annotations

import hashlib
import logging
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from PIL import Image
from scipy import ndimage

from igprm.envs import check_intent
from igprm.envs.base import Scene
from igprm.errors import DatasetError, IgprmError

logger = logging.getLogger(__name__)

SHORT_EDGE = 128
CROP = 64
N_STEPS = 20
STEP_SIZE = 4
STEP_HEIGHTS: dict[str, float] = {"low": 0.5, "high": 1.0}
UNKNOWN_OBSTACLE_FRACTION = 0.5
MIN_FREE_FRACTION = 0.40
MIN_REGION_FRACTION = 0.25
MIN_SEPARATION = 32.0
#: Bundled maps left out by default (same building as another bundled map).
DEFAULT_EXCLUDE: tuple[str, ...] = ("willow-full-0.05",)
#: Building held out of train and validation by default (test's unseen_building subset).
DEFAULT_HOLDOUT: tuple[str, ...] = ("cic",)
MAX_TRIES = 200
_START_TRIES = 20

_FOUR = ndimage.generate_binary_structure(2, 1)


@dataclass(frozen=True)
class SourceMap:
    """One resized source map.

    Attributes:
        name: the YAML's stem.
        building: leading letters of ``name``, lower-cased (see :func:`building_of`).
        occupancy: bool (H, W) resized so that min(H, W) == ``SHORT_EDGE``; True = obstacle.
        source_shape: (H, W) of the original image.
        resolution: m/px after resizing.
        sha256: digest of the YAML file followed by its image file.
        path: the YAML path.
    """

    name: str
    building: str
    occupancy: np.ndarray
    source_shape: tuple[int, int]
    resolution: float
    sha256: str
    path: str

    def describe(self) -> dict[str, Any]:
        """JSON-serialisable summary (for dataset manifests)."""
        return {"name": self.name, "building": self.building, "sha256": self.sha256,
                "source_shape": list(self.source_shape), "resized_shape": list(self.occupancy.shape),
                "resolution_m_per_px": self.resolution, "free_fraction": float((~self.occupancy).mean())}


def building_of(name: str) -> str:
    """The building of a map name: its leading run of letters, lower-cased."""
    m = re.match(r"[A-Za-z]+", name)
    return m.group(0).lower() if m else name.lower()


def resize_occupancy(occupied: np.ndarray, unknown: np.ndarray | None, short_edge: int = SHORT_EDGE) -> np.ndarray:
    """Resize a map so its shorter edge is ``short_edge`` px: bool (h, w), True = obstacle.

    ``occupied``/``unknown``: bool (H, W) source masks. A resized cell is an obstacle when
    any occupied source pixel falls in it or when its unknown fraction is >= 0.5.
    """
    h, w = occupied.shape
    if h <= w:
        size = (max(1, round(w * short_edge / h)), short_edge)  # Pillow takes (width, height)
    else:
        size = (short_edge, max(1, round(h * short_edge / w)))

    def area(mask: np.ndarray) -> np.ndarray:
        im = Image.fromarray(mask.astype(np.float32))  # mode "F"
        return np.asarray(im.resize(size, Image.Resampling.BOX))

    obstacle = area(occupied) > 1e-6
    if unknown is not None and unknown.any():
        obstacle |= area(unknown) >= UNKNOWN_OBSTACLE_FRACTION
    return obstacle


#: map_saver's grey for unknown cells.
SAVER_UNKNOWN_GREY = 205


def file_digest(yaml_path: Path) -> str:
    """SHA-256 hex of a map_server YAML's bytes followed by its image's bytes."""
    from igprm.mapio import read_map_yaml

    h = hashlib.sha256()
    for p in (yaml_path, read_map_yaml(yaml_path).image):
        h.update(Path(p).read_bytes())
    return h.hexdigest()


def _saver_unknown(yaml_path: Path) -> np.ndarray | None:
    """bool (H, W): pixels of map_saver's unknown grey in the YAML's 8-bit image, or None."""
    from igprm.mapio import read_image_pixels, read_map_yaml

    px = read_image_pixels(read_map_yaml(yaml_path).image)
    if px.dtype != np.uint8:
        return None
    colour = px if px.ndim == 2 else px[..., : (1 if px.shape[2] == 2 else 3)]
    if colour.ndim == 2:
        return colour == SAVER_UNKNOWN_GREY
    return np.all(colour == SAVER_UNKNOWN_GREY, axis=2)


def _crop_windows(occupancy: np.ndarray) -> np.ndarray:
    """int (K, 2) (row, col) offsets of CROP x CROP windows with enough free cells."""
    free = (~occupancy).astype(np.int64)
    s = np.pad(free.cumsum(0).cumsum(1), ((1, 0), (1, 0)))
    c = CROP
    sums = s[c:, c:] - s[:-c, c:] - s[c:, :-c] + s[:-c, :-c]
    return np.argwhere(sums >= MIN_FREE_FRACTION * c * c)


def source_masks(path: str | Path) -> tuple[Any, np.ndarray]:
    """(grid, unknown) of a map_server YAML: the :class:`igprm.Grid` read with unknown
    cells free, and bool (H, W) unknown cells (as map_server reads them, plus map_saver's
    unknown grey, see the module docstring). Raises :class:`igprm.IgprmError` subclasses
    for unreadable maps."""
    from igprm.mapio import load_map

    grid = load_map(path, unknown_is_obstacle=False)
    unknown = grid.layers.get("unknown", np.zeros(grid.shape, dtype=np.float32)) > 0.5
    saver = _saver_unknown(Path(path))
    if saver is not None and saver.shape == unknown.shape:
        unknown |= saver & ~grid.occupancy
    return grid, unknown


def read_sources(folder: str | Path | None = None, *, exclude: Sequence[str] | None = None
                 ) -> list[tuple[str, Path, Any, np.ndarray]]:
    """(name, YAML path, grid, unknown) of every map_server YAML of ``folder`` (default: the
    bundled maps, less :data:`DEFAULT_EXCLUDE` unless ``exclude`` is given), sorted by name,
    read by :func:`source_masks`; unreadable maps are skipped with a warning.

    Raises :class:`DatasetError` when ``folder`` is not a folder.
    """
    from igprm.mapio import YAML_SUFFIXES, bundled_maps

    if folder is None:
        paths = dict(bundled_maps())
        skip = set(DEFAULT_EXCLUDE if exclude is None else exclude)
    else:
        root = Path(folder)
        if not root.is_dir():
            raise DatasetError(f"map folder not found or not a folder: {root}")
        paths = {p.stem: p for p in sorted(root.iterdir()) if p.suffix.lower() in YAML_SUFFIXES}
        skip = set(exclude or ())
    out = []
    for name, path in sorted(paths.items()):
        if name in skip:
            continue
        try:
            grid, unknown = source_masks(path)
        except IgprmError as exc:
            logger.warning("skipping map %s: %s", path, exc)
            continue
        out.append((name, Path(path), grid, unknown))
    return out


def load_source_maps(folder: str | Path | None = None, *, exclude: Sequence[str] | None = None,
                     short_edge: int = SHORT_EDGE) -> list[SourceMap]:
    """Load and resize every map_server YAML of ``folder`` (default: the bundled maps).

    ``exclude``: map names to leave out (default :data:`DEFAULT_EXCLUDE` for the bundled
    maps, none for a folder). Unreadable maps, maps smaller than the crop after resizing
    and maps without a window of enough free space are skipped with a warning.

    Raises :class:`DatasetError` when the folder does not exist or no usable map remains.
    """
    where = "the bundled maps" if folder is None else str(folder)
    out = []
    for name, path, grid, unknown in read_sources(folder, exclude=exclude):
        occ = resize_occupancy(grid.occupancy, unknown, short_edge)
        if occ.shape[0] < CROP or occ.shape[1] < CROP:
            logger.warning("skipping map %s: %dx%d px after resizing, smaller than the %dx%d crop",
                           path, occ.shape[1], occ.shape[0], CROP, CROP)
            continue
        if len(_crop_windows(occ)) == 0:
            logger.warning("skipping map %s: no %dx%d window is at least %.0f%% free",
                           path, CROP, CROP, 100 * MIN_FREE_FRACTION)
            continue
        res = grid.resolution * min(grid.shape) / short_edge
        out.append(SourceMap(name, building_of(name), occ, grid.shape, float(res), file_digest(path), str(path)))
    if not out:
        raise DatasetError(f"no usable map in {where}: need map_server YAML files whose maps, "
                           f"resized to a {short_edge} px shorter edge, hold a {CROP}x{CROP} window "
                           f"at least {100 * MIN_FREE_FRACTION:.0f}% free")
    return out


def split_buildings(maps: Sequence[SourceMap], holdout: Sequence[str] | None = None
                    ) -> tuple[list[SourceMap], list[SourceMap]]:
    """(seen, held-out) maps: held-out are the maps of the ``holdout`` buildings.

    ``holdout`` defaults to :data:`DEFAULT_HOLDOUT` when that building is present, else the
    alphabetically last building. Raises :class:`DatasetError` for an unknown building or
    when either side would be empty (at least two buildings are needed).
    """
    buildings = sorted({m.building for m in maps})
    if holdout is None:
        holdout = [b for b in DEFAULT_HOLDOUT if b in buildings] or buildings[-1:]
    unknown = sorted(set(holdout) - set(buildings))
    if unknown:
        raise DatasetError(f"held-out building(s) {', '.join(unknown)} not among the maps' "
                           f"buildings {', '.join(buildings)}")
    held = [m for m in maps if m.building in holdout]
    seen = [m for m in maps if m.building not in holdout]
    if not seen or not held:
        raise DatasetError(f"need maps of at least two buildings to hold one out, got {', '.join(buildings)}")
    return seen, held


def _place_steps(free: np.ndarray, rng: np.random.Generator) -> list[tuple[int, int, str]] | None:
    """N_STEPS non-overlapping STEP_SIZE squares on fully free cells: (row, col, height name)."""
    k = STEP_SIZE
    f = free.astype(np.int64)
    s = np.pad(f.cumsum(0).cumsum(1), ((1, 0), (1, 0)))
    ok = (s[k:, k:] - s[:-k, k:] - s[k:, :-k] + s[:-k, :-k]) == k * k  # (H-k+1, W-k+1)
    steps = []
    for _ in range(N_STEPS):
        cand = np.flatnonzero(ok)
        if len(cand) == 0:
            return None
        r, c = divmod(int(rng.choice(cand)), ok.shape[1])
        ok[max(r - k + 1, 0):r + k, max(c - k + 1, 0):c + k] = False
        steps.append((r, c, "low" if rng.random() < 0.5 else "high"))
    return steps


def _pick_start_goal(walkable: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray] | None:
    """Start and goal cell centres (x, y) in one 4-connected region of ``walkable``, at
    least MIN_SEPARATION apart, or None."""
    labels, n = ndimage.label(walkable, structure=_FOUR)
    if n == 0:
        return None
    for _ in range(_START_TRIES):
        cells = np.argwhere(walkable)
        r, c = cells[rng.integers(len(cells))]
        region = np.argwhere(labels == labels[r, c])
        far = region[np.hypot(region[:, 0] - r, region[:, 1] - c) >= MIN_SEPARATION]
        if len(far):
            gr, gc = far[rng.integers(len(far))]
            return np.array([c + 0.5, r + 0.5]), np.array([gc + 0.5, gr + 0.5])
    return None


def generate_scene(maps: Sequence[SourceMap], seed: int | np.random.Generator) -> Scene:
    """A random indoor scene: a 64 x 64 crop of one of ``maps`` with 20 steps, start, goal.

    The building is drawn uniformly among the maps' buildings, then the map uniformly
    within it. Same seed (and maps) -> identical scene. Raises :class:`DatasetError` when
    ``maps`` is empty or no valid crop is found in ``MAX_TRIES`` draws.
    """
    if not maps:
        raise DatasetError("no source maps to crop from")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    buildings = sorted({m.building for m in maps})
    windows: dict[str, np.ndarray] = {}
    for attempt in range(MAX_TRIES):
        b = buildings[int(rng.integers(len(buildings)))]
        candidates = [m for m in maps if m.building == b]
        src = candidates[int(rng.integers(len(candidates)))]
        if src.name not in windows:
            windows[src.name] = _crop_windows(src.occupancy)
        wins = windows[src.name]
        if len(wins) == 0:
            continue
        r0, c0 = (int(v) for v in wins[rng.integers(len(wins))])
        occ = src.occupancy[r0:r0 + CROP, c0:c0 + CROP].copy()
        free = ~occ
        labels, n = ndimage.label(free, structure=_FOUR)
        if n == 0 or np.bincount(labels.ravel())[1:].max() < MIN_REGION_FRACTION * CROP * CROP:
            continue
        steps = _place_steps(free, rng)
        if steps is None:
            continue
        height = np.zeros(occ.shape, dtype=np.float32)
        for r, c, kind in steps:
            height[r:r + STEP_SIZE, c:c + STEP_SIZE] = STEP_HEIGHTS[kind]
        ends = _pick_start_goal(free & (height == 0), rng)
        if ends is None:
            continue
        tags = {"building": src.building, "map": src.name, "crop": [r0, c0],
                "map_shape": list(src.occupancy.shape), "resolution": src.resolution,
                "steps": [[r, c, kind] for r, c, kind in steps], "layout_attempts": attempt + 1}
        return Scene("indoor", occ, ends[0], ends[1], layers={"step_height": height}, tags=tags)
    raise DatasetError(f"no valid {CROP}x{CROP} indoor crop found in {MAX_TRIES} draws from "
                       f"maps {', '.join(m.name for m in maps)}")


def draw_scene(seed: int, maps: Sequence[SourceMap] | None = None, *, intent: str | None = None,
               plans: bool = True) -> Scene:
    """:func:`generate_scene` of ``seed`` on ``maps`` (None: :func:`load_source_maps`), the
    environment registry's generator call; the scene depends on neither intent nor ``plans``."""
    return generate_scene(load_source_maps() if maps is None else maps, seed)


#: Generator constants a dataset manifest records (:func:`manifest_params`).
MANIFEST_CONSTANTS: tuple[str, ...] = ("SHORT_EDGE", "CROP", "N_STEPS", "STEP_SIZE", "STEP_HEIGHTS",
                                       "UNKNOWN_OBSTACLE_FRACTION", "MIN_FREE_FRACTION", "MIN_REGION_FRACTION",
                                       "MIN_SEPARATION")


def manifest_params() -> dict[str, Any]:
    """``{constant name in lower case: value}`` of :data:`MANIFEST_CONSTANTS`."""
    return {k.lower(): globals()[k] for k in MANIFEST_CONSTANTS}


def expert_cost(scene: Scene, intent: str) -> np.ndarray:
    """Expert cost of an indoor scene: float32 (H, W) in {0, 1}.

    Walls 1 under every intent; ``wheeled_careful``: every step 1; ``legged_careful``: high
    steps (step_height 1.0) 1; ``wheeled_rapid``, ``legged_rapid``: steps 0.
    """
    check_intent("indoor", intent)
    if scene.env != "indoor":
        raise DatasetError(f"expected an indoor scene, got one of {scene.env!r}")
    if "step_height" not in scene.layers:
        raise DatasetError("indoor scene lacks the 'step_height' layer")
    h = scene.layers["step_height"]
    cost = scene.occupancy.copy()
    if intent == "wheeled_careful":
        cost |= h > 0
    elif intent == "legged_careful":
        cost |= h >= STEP_HEIGHTS["high"]
    return cost.astype(np.float32)
