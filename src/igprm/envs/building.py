"""The building environment: expert costs of a structured reading on any floor plan.

Expert rules (all distances in metres, from the free-space geometry of the map at its own
resolution; ``d`` is the Euclidean distance from a free cell's centre to the nearest
obstacle cell's centre, the outside of the map counting as obstacle):

- ``passage`` "wide": cost 1 where the cell is not covered by the morphological opening of
  free space with a disk of radius :data:`R_WIDE_M` (it lies in a passage narrower than
  ``2 * R_WIDE_M`` = 1.2 m), or where ``d < WALL_MARGIN_M`` (keep clear of walls).
- ``passage`` "narrow": the reverse preference: cost 1 in the core of wide space,
  ``d >= R_WIDE_M``; narrow shortcuts cost nothing and in open space the path keeps within
  ``R_WIDE_M`` of structure.
- ``pace`` "careful": cost 1 where ``d < CAREFUL_MARGIN_M``; with a ``step_height`` layer
  (0 floor, 0.5 low step, 1.0 high step) also the steps the robot must not climb plus
  :data:`STEP_MARGIN_M` around them: robot "wheeled" or unsaid -> every step (> 0), "legged"
  -> high steps only (>= :data:`HIGH_STEP`), the paper's IN2D protocol.
- ``pace`` "rapid": 0 everywhere (walls only); every field unsaid: 0 (plain shortest path).
- ``robot`` acts only through the step layer under "careful"; without a step layer (or
  without "careful") it changes nothing.
- Fields combine by union (maximum). Walls (occupied cells) are 1 under every reading.

The opening is computed exactly with two distance transforms (erosion = ``d >= R``,
dilation = within ``R`` of an eroded cell), so a 1165 x 945 map takes a few tens of ms.

Instances (see :func:`generate_instance`): a source plan at :data:`SCALE_M` m/px (a
procedural floor plan from :mod:`igprm.envs.floorplan`, or a real bundled building resized
to that scale with random step patches), the reading's expert cost on the whole plan, a
:data:`CROP` x :data:`CROP` window, and a start and goal in one zero-cost 4-connected region
at least :data:`MIN_SEPARATION_M` apart.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
from PIL import Image
from scipy import ndimage

from igprm.envs.indoor import SourceMap
from igprm.errors import DatasetError, MapError
from igprm.reading.fields import FIELDS, all_reading_keys, check_field, parse_reading_key

logger = logging.getLogger(__name__)

#: Working scale of the building model (m/px): training maps are drawn at it and the
#: planning pipeline resamples maps to it.
SCALE_M = 0.1
#: "wide": passages narrower than 2 * R_WIDE_M are avoided; "narrow": d >= R_WIDE_M avoided.
R_WIDE_M = 0.6
#: "wide": keep this clear of walls.
WALL_MARGIN_M = 0.55
#: "careful": keep this clear of obstacles.
CAREFUL_MARGIN_M = 0.35
#: "careful": keep this clear of the steps the robot must not climb.
STEP_MARGIN_M = 0.3
#: step_height at or above which a step is high (legged robots climb only lower ones).
HIGH_STEP = 0.75
STEP_LAYER = "step_height"
#: Window side (px at SCALE_M) of a training instance.
CROP = 64
#: Start and goal are at least this far apart (metres).
MIN_SEPARATION_M = 3.0
#: Share of free cells a window needs.
MIN_FREE_FRACTION = 0.35
#: Share of (non-held-out) instances drawn from procedural floor plans; the rest are crops
#: of the seen real buildings.
PLAN_FRACTION = 0.6
#: Real-building crops: probability of random step patches, their count and side (m).
REAL_STEP_PROB = 0.5
REAL_STEPS = (1, 6)
REAL_STEP_SIDE_M = (0.4, 1.0)
MAX_TRIES = 60
_START_TRIES = 20
_FOUR = ndimage.generate_binary_structure(2, 1)

#: Names of the rule masks (:func:`rule_masks`).
MASKS = ("near_wall", "narrow_passage", "open_core", "near_obstacle", "steps_any", "steps_high")


def _get(fields: Any, name: str) -> Any:
    if isinstance(fields, Mapping):
        return fields.get(name)
    return getattr(fields, name, None)


def reading_fields(fields: Any) -> dict[str, str | None]:
    """The categorical fields of ``fields`` (a mapping, a reading object with attributes
    ``passage``/``pace``/``robot``, or a reading key such as "wide+careful"), checked."""
    if isinstance(fields, str):
        return parse_reading_key(fields)
    if fields is None:
        return {f: None for f in FIELDS}
    return {f: check_field(f, _get(fields, f)) for f in FIELDS}


def _check_resolution(resolution: Any) -> float:
    try:
        res = float(resolution)
    except (TypeError, ValueError):
        raise MapError(f"resolution must be a positive number of m/px, got {resolution!r}") from None
    if not np.isfinite(res) or res <= 0:
        raise MapError(f"resolution must be a positive number of m/px, got {resolution!r}")
    return res


def _check_occupancy(occupancy: Any) -> np.ndarray:
    occ = np.asarray(occupancy)
    if occ.ndim != 2 or occ.size == 0:
        raise MapError(f"occupancy must be a non-empty 2-D (H, W) array, got shape {occ.shape}")
    return occ.astype(bool, copy=False)


def check_step_layer(layer: Any, shape: tuple[int, int]) -> np.ndarray:
    """The step layer as float32 (H, W), or :class:`MapError` for another shape or values
    outside [0, 1] (0 floor, 0.5 low step, 1.0 high step)."""
    try:
        h = np.asarray(layer, dtype=np.float32)
    except (TypeError, ValueError):
        raise MapError(f"layer {STEP_LAYER!r} must be a float (H, W) array, got {type(layer).__name__}") from None
    if h.shape != tuple(shape):
        raise MapError(f"layer {STEP_LAYER!r} has shape {h.shape}, the map {tuple(shape)}")
    finite = np.isfinite(h)
    if not finite.all() or h.min() < 0 or h.max() > 1:
        got = f"{float(h[finite].min()):g}..{float(h[finite].max()):g}" if finite.any() else "no finite value"
        raise MapError(f"layer {STEP_LAYER!r} must hold values in [0, 1] (0 floor, 0.5 low step, 1 high step), "
                       f"got {got}{'' if finite.all() else ' and non-finite values'}")
    return np.ascontiguousarray(h)


def clearance_m(occupancy: np.ndarray, resolution: float) -> np.ndarray:
    """float32 (H, W): distance (m) from each cell centre to the nearest obstacle cell
    centre, the outside of the map counting as obstacle; 0 on obstacles."""
    occ = _check_occupancy(occupancy)
    res = _check_resolution(resolution)
    padded = np.pad(~occ, 1, constant_values=False)
    return (ndimage.distance_transform_edt(padded)[1:-1, 1:-1] * res).astype(np.float32)


def _within(mask: np.ndarray, radius_px: float) -> np.ndarray:
    """bool: cells whose centre is within ``radius_px`` of a cell of ``mask`` (mask included)."""
    if not mask.any():
        return np.zeros_like(mask)
    return ndimage.distance_transform_edt(~mask) <= radius_px


def masks_needed(fields: Any) -> tuple[str, ...]:
    """The :data:`MASKS` a reading's cost combines (none for rapid or nothing said)."""
    f = reading_fields(fields)
    out: list[str] = []
    if f["passage"] == "wide":
        out += ["near_wall", "narrow_passage"]
    elif f["passage"] == "narrow":
        out.append("open_core")
    if f["pace"] == "careful":
        out += ["near_obstacle", "steps_high" if f["robot"] == "legged" else "steps_any"]
    return tuple(out)


def rule_masks(occupancy: Any, resolution: float, layers: Mapping[str, Any] | None = None,
               names: Sequence[str] = MASKS) -> dict[str, np.ndarray]:
    """The bool (H, W) masks the rules combine (module docstring), keyed by :data:`MASKS`
    (only ``names``, so a reading pays for the distance transforms it needs).

    ``steps_any``/``steps_high`` (steps plus :data:`STEP_MARGIN_M`) are present only when
    ``layers`` holds ``step_height``; other layers are ignored.
    """
    occ = _check_occupancy(occupancy)
    res = _check_resolution(resolution)
    want = set(names)
    h = None
    if layers is not None and STEP_LAYER in layers:
        h = check_step_layer(layers[STEP_LAYER], occ.shape)
    free = ~occ
    out: dict[str, np.ndarray] = {}
    if want & {"near_wall", "narrow_passage", "open_core", "near_obstacle"}:
        d = clearance_m(occ, res)
        core = free & (d >= R_WIDE_M)
        if "near_wall" in want:
            out["near_wall"] = free & (d < WALL_MARGIN_M)
        if "narrow_passage" in want:
            out["narrow_passage"] = free & ~_within(core, R_WIDE_M / res)
        if "open_core" in want:
            out["open_core"] = core
        if "near_obstacle" in want:
            out["near_obstacle"] = free & (d < CAREFUL_MARGIN_M)
    if h is not None:
        if "steps_any" in want:
            out["steps_any"] = _within(h > 0, STEP_MARGIN_M / res)
        if "steps_high" in want:
            out["steps_high"] = _within(h >= HIGH_STEP, STEP_MARGIN_M / res)
    return out


def compose_cost(occupancy: np.ndarray, masks: Mapping[str, np.ndarray], fields: Any) -> np.ndarray:
    """float32 (H, W) in {0, 1}: the union of the masks the reading's fields select, and walls."""
    f = reading_fields(fields)
    cost = np.asarray(occupancy, dtype=bool).copy()
    if f["passage"] == "wide":
        cost |= masks["near_wall"] | masks["narrow_passage"]
    elif f["passage"] == "narrow":
        cost |= masks["open_core"]
    if f["pace"] == "careful":
        cost |= masks["near_obstacle"]
        steps = masks.get("steps_high" if f["robot"] == "legged" else "steps_any")
        if steps is not None:
            cost |= steps
    return cost.astype(np.float32)


def building_cost(occupancy: Any, resolution: float, fields: Any,
                  layers: Mapping[str, Any] | None = None) -> np.ndarray:
    """Expert cost of a reading on a map: float32 (H, W) in {0, 1}, 1 = avoid.

    Args:
        occupancy: bool (H, W), True = obstacle.
        resolution: m/px of the map.
        fields: the reading: a mapping or object with ``passage``/``pace``/``robot``, or a
            reading key ("wide+careful+wheeled", "none").
        layers: optional named float32 (H, W) layers; ``step_height`` is used (values in
            [0, 1]), others are ignored.

    Raises:
        MapError: malformed occupancy, resolution or step layer.
        InstructionError: a field value outside the reading's vocabulary.
    """
    occ = _check_occupancy(occupancy)
    masks = rule_masks(occ, resolution, layers, masks_needed(fields))
    return compose_cost(occ, masks, fields)


def needs_step_layer(fields: Any) -> bool:
    """Whether the reading's cost depends on a ``step_height`` layer (pace careful)."""
    return reading_fields(fields)["pace"] == "careful"


# ----------------------------------------------------------------------- sources
def resize_to_scale(occupied: np.ndarray, unknown: np.ndarray | None, resolution: float,
                    scale: float = SCALE_M) -> np.ndarray:
    """bool (h, w) occupancy at ``scale`` m/px from masks at ``resolution`` m/px, by the
    rule of :func:`igprm.envs.indoor.resize_occupancy` (any occupied source pixel, or at
    least half unknown, makes an obstacle)."""
    from igprm.envs.indoor import UNKNOWN_OBSTACLE_FRACTION

    h, w = occupied.shape
    f = resolution / scale
    size = (max(1, round(w * f)), max(1, round(h * f)))

    def area(mask: np.ndarray) -> np.ndarray:
        return np.asarray(Image.fromarray(mask.astype(np.float32)).resize(size, Image.Resampling.BOX))

    obstacle = area(occupied) > 1e-6
    if unknown is not None and unknown.any():
        obstacle |= area(unknown) >= UNKNOWN_OBSTACLE_FRACTION
    return obstacle


def load_building_maps(folder: str | Path | None = None, *, exclude: Sequence[str] | None = None,
                       scale: float = SCALE_M) -> list[SourceMap]:
    """Every map_server YAML of ``folder`` (default: the bundled maps minus
    :data:`igprm.envs.indoor.DEFAULT_EXCLUDE`) at ``scale`` m/px. Unreadable maps and maps
    smaller than a crop are skipped with a warning; none left raises :class:`DatasetError`."""
    from igprm.envs.indoor import building_of, file_digest, read_sources

    out = []
    for name, path, grid, unknown in read_sources(folder, exclude=exclude):
        occ = resize_to_scale(grid.occupancy, unknown, grid.resolution, scale)
        if min(occ.shape) < CROP or (~occ).sum() < MIN_FREE_FRACTION * CROP * CROP:
            logger.warning("skipping map %s: too small or too little free space at %g m/px", path, scale)
            continue
        out.append(SourceMap(name, building_of(name), occ, grid.shape, float(scale), file_digest(path), str(path)))
    if not out:
        raise DatasetError(f"no usable building map in {folder or 'the bundled maps'}")
    return out


# ----------------------------------------------------------------------- scenes
def _random_steps(occ: np.ndarray, window: tuple[int, int], rng: np.random.Generator, res: float) -> np.ndarray:
    """float32 step layer with a few random patches inside ``window`` (row, col) of a real map."""
    height = np.zeros(occ.shape, dtype=np.float32)
    if rng.random() >= REAL_STEP_PROB:
        return height
    r0, c0 = window
    for _ in range(int(rng.integers(REAL_STEPS[0], REAL_STEPS[1] + 1))):
        side = max(1, int(round(rng.uniform(*REAL_STEP_SIDE_M) / res)))
        r = r0 + int(rng.integers(max(1, CROP - side)))
        c = c0 + int(rng.integers(max(1, CROP - side)))
        patch = np.zeros(occ.shape, dtype=bool)
        patch[r:r + side, c:c + side] = True
        height[patch & ~occ] = 0.5 if rng.random() < 0.5 else 1.0
    return height


def _windows(occ: np.ndarray) -> np.ndarray:
    free = (~occ).astype(np.int64)
    s = np.pad(free.cumsum(0).cumsum(1), ((1, 0), (1, 0)))
    c = CROP
    sums = s[c:, c:] - s[:-c, c:] - s[c:, :-c] + s[:-c, :-c]
    return np.argwhere(sums >= MIN_FREE_FRACTION * c * c)


def pick_start_goal(walkable: np.ndarray, rng: np.random.Generator, min_sep_px: float
                    ) -> tuple[np.ndarray, np.ndarray] | None:
    """Start and goal cell centres (x, y) in one 4-connected region of ``walkable`` (bool
    (H, W)), at least ``min_sep_px`` apart, or None."""
    labels, n = ndimage.label(walkable, structure=_FOUR)
    if n == 0:
        return None
    cells = np.argwhere(walkable)
    for _ in range(_START_TRIES):
        r, c = cells[rng.integers(len(cells))]
        region = np.argwhere(labels == labels[r, c])
        far = region[np.hypot(region[:, 0] - r, region[:, 1] - c) >= min_sep_px]
        if len(far):
            gr, gc = far[rng.integers(len(far))]
            return np.array([c + 0.5, r + 0.5]), np.array([gc + 0.5, gr + 0.5])
    return None


def generate_scene(key: str, seed: int, maps: Sequence[SourceMap] | None, *,
                   plans: bool = True) -> Any:
    """A random building :class:`igprm.envs.base.Scene` for reading ``key``.

    The source is a procedural floor plan with probability :data:`PLAN_FRACTION` (always
    when ``maps`` is empty or None; never when ``plans`` is false), else a crop of one of
    ``maps`` (building drawn uniformly, then the map). The scene's masks are
    :func:`rule_masks` of the whole source, cropped; start and goal lie in one zero-cost
    region of the reading. Same arguments -> identical scene.

    Raises :class:`DatasetError` when no valid window is found in :data:`MAX_TRIES` draws.
    """
    from igprm.envs.base import Scene
    from igprm.envs.floorplan import generate_floorplan

    fields = parse_reading_key(key)
    rng = np.random.default_rng(seed)
    maps = list(maps or [])
    if not plans and not maps:
        raise DatasetError("no building maps to crop from and procedural plans are off")
    buildings = sorted({m.building for m in maps})
    min_sep = MIN_SEPARATION_M / SCALE_M
    for attempt in range(MAX_TRIES):
        use_plan = plans and (not maps or rng.random() < PLAN_FRACTION)
        if use_plan:
            plan = generate_floorplan(rng, resolution=SCALE_M)
            occ, height = plan.occupancy, plan.step_height
            source = {"source": "floorplan", "building": "floorplan", "plan": plan.tags}
            wins = _windows(occ)
            if len(wins) == 0:
                continue
            r0, c0 = (int(v) for v in wins[rng.integers(len(wins))])
        else:
            b = buildings[int(rng.integers(len(buildings)))]
            cands = [m for m in maps if m.building == b]
            src = cands[int(rng.integers(len(cands)))]
            occ = src.occupancy
            wins = _windows(occ)
            if len(wins) == 0:
                continue
            r0, c0 = (int(v) for v in wins[rng.integers(len(wins))])
            height = _random_steps(occ, (r0, c0), rng, SCALE_M)
            source = {"source": "map", "building": src.building, "map": src.name}
        masks = rule_masks(occ, SCALE_M, {STEP_LAYER: height})
        win = (slice(r0, r0 + CROP), slice(c0, c0 + CROP))
        crop_occ = occ[win]
        crop_masks = {k: v[win] for k, v in masks.items()}
        cost = compose_cost(crop_occ, crop_masks, fields)
        ends = pick_start_goal(~crop_occ & (cost == 0), rng, min_sep)
        if ends is None:
            continue
        tags = {**source, "crop": [r0, c0], "source_shape": list(occ.shape), "resolution": SCALE_M,
                "layout_attempts": attempt + 1, "steps": bool((height[win] > 0).any())}
        return Scene("building", crop_occ, ends[0], ends[1], layers={STEP_LAYER: height[win].copy()},
                     masks=crop_masks, tags=tags)
    raise DatasetError(f"no valid building window for reading {key!r} in {MAX_TRIES} draws (seed {seed})")


def draw_scene(seed: int, maps: Sequence[SourceMap] | None = None, *, intent: str | None = None,
               plans: bool = True) -> Any:
    """:func:`generate_scene` for reading ``intent`` (None: the plain reading "none", whose
    zero-cost region is the free space), the environment registry's generator call."""
    return generate_scene("none" if intent is None else intent, seed, maps, plans=plans)


#: Generator constants a dataset manifest records (:func:`manifest_params`).
MANIFEST_CONSTANTS: tuple[str, ...] = (
    "SCALE_M", "R_WIDE_M", "WALL_MARGIN_M", "CAREFUL_MARGIN_M", "STEP_MARGIN_M", "HIGH_STEP", "CROP",
    "MIN_SEPARATION_M", "MIN_FREE_FRACTION", "PLAN_FRACTION", "REAL_STEP_PROB", "REAL_STEPS", "REAL_STEP_SIDE_M")


def manifest_params() -> dict[str, Any]:
    """``{constant name in lower case: value}`` of :data:`MANIFEST_CONSTANTS`, the floor-plan
    generator's constants (``floorplan``) and ``pixel_scale_m``."""
    from igprm.envs import floorplan

    out: dict[str, Any] = {k.lower(): globals()[k] for k in MANIFEST_CONSTANTS}
    out["floorplan"] = {k.lower(): getattr(floorplan, k) for k in dir(floorplan)
                        if k.isupper() and not k.startswith("_")}
    out["pixel_scale_m"] = SCALE_M
    return out


def expert_cost(scene: Any, key: str) -> np.ndarray:
    """Expert cost of a building scene under reading ``key``: float32 (H, W) in {0, 1}."""
    if scene.env != "building":
        raise DatasetError(f"expected a building scene, got one of {scene.env!r}")
    missing = [m for m in MASKS if m not in scene.masks]
    if missing:
        raise DatasetError(f"building scene lacks mask(s) {', '.join(missing)}")
    return compose_cost(scene.occupancy, scene.masks, key)


# ----------------------------------------------------------------------- readings
def key_weights() -> dict[str, float]:
    """Sampling weight of each reading key: 3 for a single passage or pace value, 2 for a
    passage + pace pair, 1 for every other key (robot alone, robot composites, "none")."""
    out = {}
    for key in all_reading_keys():
        f = parse_reading_key(key)
        said = [k for k in FIELDS if f[k] is not None]
        if len(said) == 1 and f["robot"] is None:
            out[key] = 3.0
        elif said == ["passage", "pace"]:
            out[key] = 2.0
        else:
            out[key] = 1.0
    return out


def sample_keys(n: int, rng: np.random.Generator) -> list[str]:
    """``n`` reading keys drawn by :func:`key_weights`; every key appears at least once
    when ``n >= 27`` (the first 27 are a permutation of all keys)."""
    weights = key_weights()
    keys = list(weights)
    p = np.array([weights[k] for k in keys])
    p /= p.sum()
    first = [keys[i] for i in rng.permutation(len(keys))][:n]
    rest = [keys[i] for i in rng.choice(len(keys), size=max(0, n - len(keys)), p=p)]
    out = first + rest
    return [out[i] for i in rng.permutation(len(out))]
