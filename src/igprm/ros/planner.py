"""What igprm_planner knows and does, without ROS: the latest map, the named places, the
sentence read once and prepared (a :class:`~igprm.dropin.MapRoadmap` per map and sentence,
a few kept), start and goal checked the way Nav2's planner_server sorts its failures, and
the masks of the sentence. :mod:`igprm.ros.node` puts it on ROS 2 topics and an action.

Every refusal is an :class:`igprm.IgprmError` turned into a one-line reason; a failure to
plan is a :class:`PlanFailure` naming a ComputePathToPose error code (:data:`ERROR_CODES`).
"""

from __future__ import annotations

import logging
import math
import time
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any

import numpy as np

from igprm.errors import IgprmError, ParameterError, PointError
from igprm.grid import Grid

logger = logging.getLogger(__name__)

#: nav2_msgs/action/ComputePathToPose result codes (Nav2 Jazzy, ros/nav2_msgs/action).
ERROR_CODES: dict[str, int] = {
    "NONE": 0, "UNKNOWN": 200, "INVALID_PLANNER": 201, "TF_ERROR": 202, "START_OUTSIDE_MAP": 203,
    "GOAL_OUTSIDE_MAP": 204, "START_OCCUPIED": 205, "GOAL_OCCUPIED": 206, "TIMEOUT": 207, "NO_VALID_PATH": 208,
}
#: Prepared (map, sentence) roadmaps kept for reuse.
CACHE_SIZE = 4


class PlanFailure(Exception):
    """A request that got no path: ``code`` names a ComputePathToPose error code
    (:data:`ERROR_CODES`), the message is the one-line reason."""

    def __init__(self, code: str, message: str) -> None:
        if code not in ERROR_CODES:
            raise ValueError(f"unknown ComputePathToPose error code {code!r}")
        super().__init__(message)
        self.code = code


@dataclass(frozen=True)
class Settings:
    """How the node plans (its ROS parameters, docs/ros.md).

    Attributes:
        model: bundled model name or checkpoint path; "" the default (the building model).
        nodes: roadmap nodes; 0 sizes the roadmap by free area.
        seed: roadmap seed.
        regions_file: named places (any format :func:`igprm.load_regions` reads), or "".
        planner_ids: the ``planner_id`` values the action accepts ("" always is).
        timeout_s: a plan slower than this is answered TIMEOUT (0: no limit).
        max_speed: the robot's maximum speed in m/s, which turns speeds said in m/s into
            zone percents (0: none given; such a sentence is refused).
    """

    model: str = ""
    nodes: int = 0
    seed: int = 0
    regions_file: str = ""
    planner_ids: tuple[str, ...] = ("igprm",)
    timeout_s: float = 0.0
    max_speed: float = 0.0

    def __post_init__(self) -> None:
        if not (isinstance(self.max_speed, (int, float)) and math.isfinite(self.max_speed) and self.max_speed >= 0):
            raise ParameterError(f"max_speed must be a number of m/s >= 0 (0: none), got {self.max_speed!r}")
        if isinstance(self.nodes, bool) or not isinstance(self.nodes, int) or self.nodes < 0 or self.nodes == 1:
            raise ParameterError(f"nodes must be 0 (sized by free area) or an integer >= 2, got {self.nodes!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ParameterError(f"seed must be an integer >= 0, got {self.seed!r}")
        if not (isinstance(self.timeout_s, (int, float)) and math.isfinite(self.timeout_s) and self.timeout_s >= 0):
            raise ParameterError(f"planner_timeout must be a number of seconds >= 0, got {self.timeout_s!r}")


def one_line(exc: BaseException) -> str:
    """The first line of an error's message (the reason as the CLI prints it)."""
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


class PlannerState:
    """The map, places, sentence and prepared roadmap of one igprm_planner (see the module
    docstring). Not thread-safe: the node calls it from one executor thread."""

    def __init__(self, settings: Settings | None = None) -> None:
        self.settings = settings or Settings()
        self.regions = self._load_regions(self.settings.regions_file)
        self.grid: Grid | None = None
        self.frame_id = "map"
        self.map_serial = 0
        self.instruction: str | None = None
        self.prepared: Any = None
        self.refusal: str | None = None
        self.refused: str | None = None
        self.refused_reading: dict[str, Any] | None = None  # a refused sentence's reading (JSON)
        self.prepare_ms: float | None = None
        self._cache: OrderedDict[tuple[Any, ...], Any] = OrderedDict()

    @staticmethod
    def _load_regions(path: str) -> Any:
        if not path:
            return None
        from igprm.regions import load_regions

        return load_regions(path)

    # ------------------------------------------------------------------ inputs
    def set_map(self, grid: Grid, frame_id: str = "map") -> None:
        """A new map replaces the old; the sentence (if any) is prepared on it."""
        self.grid, self.frame_id = grid, frame_id or "map"
        self.map_serial += 1
        self._cache.clear()
        self.prepared = None
        self.refusal = self.refused = None
        self._prepare()

    def set_instruction(self, text: str | None) -> None:
        """A new sentence (None: none, the plain shortest roadmap path): read once and
        prepared on the current map; a refusal is kept in :attr:`refusal`."""
        self.instruction = text
        self.refusal = self.refused = None
        if text is not None and not isinstance(text, str):
            self.refuse("instruction", f"instruction must be a string, got {type(text).__name__}")
            return
        self._prepare()

    def refuse(self, what: str, reason: str) -> None:
        """Record that the map or the sentence (``what``: "map", "instruction") was refused;
        goals wait for the next map or sentence."""
        self.refused, self.refusal = what, reason
        self.refused_reading = None
        logger.debug("refused %s: %s", what, reason)  # the node logs the one line

    def _prepare(self) -> None:
        if self.grid is None:
            return
        key = (self.map_serial, self.instruction)
        if key in self._cache:
            self._cache.move_to_end(key)
            self.prepared, self.prepare_ms = self._cache[key], 0.0
            return
        from igprm.dropin import build_map_roadmap

        s = self.settings
        t = time.perf_counter()
        extra: dict[str, Any] = {} if self.instruction is not None else {"planner": "prm"}
        try:
            prepared = build_map_roadmap(self.grid, self.instruction, model=s.model or None, regions=self.regions,
                                         nodes=s.nodes or None, seed=s.seed, max_speed=s.max_speed or None,
                                         **extra)
        except IgprmError as exc:
            self.prepared, self.prepare_ms = None, (time.perf_counter() - t) * 1e3
            self.refuse("instruction" if self.instruction is not None else "map", one_line(exc))
            reading = getattr(exc, "reading", None)  # the planner's one reading of the refused sentence
            self.refused_reading = reading.to_dict() if reading is not None else None
            return
        self.prepare_ms = (time.perf_counter() - t) * 1e3
        self.prepared = prepared
        self._cache[key] = prepared
        while len(self._cache) > CACHE_SIZE:
            self._cache.popitem(last=False)
        logger.info("prepared %s in %.0f ms", repr(self.instruction) if self.instruction else "the map",
                    self.prepare_ms)

    # ------------------------------------------------------------------ planning
    def check_planner_id(self, planner_id: str) -> None:
        """PlanFailure INVALID_PLANNER unless ``planner_id`` is "" or one of the settings'."""
        if planner_id and planner_id not in self.settings.planner_ids:
            raise PlanFailure("INVALID_PLANNER", f"planner {planner_id!r} is not served here; planner_id is one of "
                                                 f"{', '.join(self.settings.planner_ids)} (or empty)")

    def check_on_map(self, point: Any, what: str) -> None:
        """PlanFailure ``<WHAT>_OUTSIDE_MAP`` when a map is known and ``point`` ((x, y) world
        metres) lies off it (a pose in an obstacle passes: it is refused when planning)."""
        if self.grid is None:
            return
        try:
            self._check_point(point, what)
        except PlanFailure as exc:
            if exc.code.endswith("OUTSIDE_MAP"):
                raise

    def _check_point(self, point: Any, what: str) -> None:
        from igprm.dropin import map_point

        grid = self.grid
        assert grid is not None
        try:
            map_point(grid, point, what)
        except PointError as exc:
            pix = grid.world_to_pixel(np.asarray(point, dtype=np.float64)) if np.all(np.isfinite(point)) else None
            outside = pix is None or not bool(grid.contains(pix)[0])
            raise PlanFailure(f"{what.upper()}_{'OUTSIDE_MAP' if outside else 'OCCUPIED'}", one_line(exc)) from None

    def plan(self, start: Any, goal: Any) -> Any:
        """The :class:`~igprm.dropin.MapPlanResult` from ``start`` to ``goal`` ((x, y) world
        metres in the map frame; None: not known) on the prepared sentence.

        Raises:
            PlanFailure: no map yet (UNKNOWN), no start (TF_ERROR, as planner_server without
                a robot pose), start or goal off the map or not free, the sentence refused or
                no path (NO_VALID_PATH, with the reason), slower than the timeout (TIMEOUT).
        """
        t = time.perf_counter()
        if self.grid is None:
            raise PlanFailure("UNKNOWN", "no map yet: waiting for an OccupancyGrid on /map")
        if start is None:
            raise PlanFailure("TF_ERROR", "no start: publish /initialpose or /amcl_pose, set the start parameter, "
                                          "or send use_start with a start pose")
        self._check_point(start, "start")
        self._check_point(goal, "goal")
        if self.prepared is None:
            raise PlanFailure("NO_VALID_PATH", self.refusal or "the map could not be prepared")
        try:
            result = self.prepared.query(tuple(start), tuple(goal), pixels=False)
        except IgprmError as exc:
            raise PlanFailure("NO_VALID_PATH", one_line(exc)) from None
        if not result.success:
            raise PlanFailure("NO_VALID_PATH", result.message or "no path found")
        elapsed = time.perf_counter() - t
        if self.settings.timeout_s and elapsed > self.settings.timeout_s:
            raise PlanFailure("TIMEOUT", f"planning took {elapsed:.3f} s, above planner_timeout "
                                         f"{self.settings.timeout_s:g} s")
        return result

    # ------------------------------------------------------------------ outputs
    def reading(self) -> dict[str, Any] | None:
        """The structured reading of the prepared sentence, or of the refused one (what was
        and was not understood: its ``not_understood`` names the clauses); None without one."""
        if self.refused == "instruction":
            return self.refused_reading
        info = getattr(self.prepared, "interpretation", None) or {}
        return info.get("reading")

    def report(self, refused: str | None = None, refusal: str | None = None) -> dict[str, Any]:
        """The JSON of /igprm/reading: ``instruction``, ``reading`` (also for a refused
        sentence, where it can be read),
        ``refusal`` (null or the one-line reason), ``refused`` (which input: "map",
        "instruction", or the message of this event given as ``refused``/``refusal``: "goal",
        "start", "request"), ``map`` (null before one) and ``prepare_ms``."""
        grid = self.grid
        if refused is None:
            refused, refusal = self.refused, self.refusal
        return {
            "instruction": self.instruction,
            "reading": self.reading(),
            "refusal": refusal,
            "refused": refused,
            "map": None if grid is None else {"width": grid.width, "height": grid.height,
                                              "resolution": grid.resolution, "origin": list(grid.origin),
                                              "frame_id": self.frame_id},
            "prepare_ms": None if self.prepare_ms is None else round(self.prepare_ms, 3),
        }

    def masks(self) -> dict[str, np.ndarray]:
        """OccupancyGrid values (uint8 (H, W), image row order) of the prepared sentence:
        ``keepout`` (100 in the avoided regions, else 0: what ``igprm plan --keepout``
        writes; all 0 when the sentence avoids none) and ``cost`` (what ``--nav2-mask``
        writes; the cost 0 without a sentence) and ``speed`` (the Nav2 SpeedFilter mask of the
        sentence's zones and, for a careful route, near obstacles: what ``igprm plan
        --speed-mask`` writes; percent of the maximum, 0 = no limit). Empty before a map or
        after a refusal."""
        from igprm.dropin.constraints import reading_speed_limits
        from igprm.exports import cost_to_mask_values, keepout_masks, keepout_values

        if self.prepared is None or self.grid is None:
            return {}
        grid = self.grid
        avoid = (self.reading() or {}).get("avoid") or []
        if avoid and self.regions is not None:
            keepout = keepout_values(keepout_masks(grid, self.regions, avoid))
        else:
            keepout = np.zeros(grid.shape, dtype=np.uint8)
        cost = self.prepared.cost_map()
        if cost is None:
            cost = np.zeros(grid.shape, dtype=np.float32)
        speed = reading_speed_limits(grid, self.regions, self.reading())
        return {"keepout": keepout, "cost": cost_to_mask_values(cost, grid.occupancy), "speed": speed}
