"""The drop-in planner's options: one frozen object instead of the same keyword arguments
spelled out for every entry point."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from igprm.costs.tiling import DEFAULT_MARGIN, DEFAULT_TILE
from igprm.errors import ParameterError

#: Neighbours per roadmap node on real maps (docs/dropin.md measures the choice).
DEFAULT_MAP_K = 20
#: Where a plan's cost map comes from: the learned model, or the expert rule of the reading.
COST_SOURCES: tuple[str, ...] = ("model", "expert")


@dataclass(frozen=True)
class PlanOptions:
    """How a map is prepared and queried.

    Attributes:
        nodes: roadmap nodes; None sizes it by free area (``density`` nodes per free
            working px, :func:`igprm.resample.node_count`).
        seed: roadmap seed (same seed, same roadmap and path).
        planner: "igprm" (cost-guided roadmap), "prm" (uniform, shortest) or "astar" (grid
            A* on the working map).
        scale: working pixel size in m/px; None: the model's training scale with an
            instruction, the map's own resolution with a cost map or none.
        density: nodes per free working pixel when ``nodes`` is None; None: the default rule
            (:func:`igprm.resample.node_count`: 0.2 per pixel, at most 3.2 per free square metre).
        k: neighbours per roadmap node.
        tile, margin: tiled prediction window and context (working px).
        force: plan even when the instruction is flagged ambiguous or looks unrelated.
        progress: show a progress bar while predicting tiles.
        cost_source: "model" (the learned cost network) or "expert" (the building model's
            exact rule for the reading, :mod:`igprm.envs.building`).
        refine: shortcut (and smooth) the path on the original map after the roadmap query
            (:func:`igprm.planning.smoothing.refine_path`).
        conditioning: what the cost network is conditioned on (:mod:`igprm.costs.conditioning`):
            "reading" (default, every model: the cost follows the reading the result reports;
            the building model's field code, the paper models' intent prototype) or
            "sentence" (the sentence's own embedding, the paper's protocol; paper models only).
        strict_map: read map YAMLs as Nav2's map_server does, refusing a missing required
            key (False: fill map_server's defaults with a warning, docs/maps.md).
        max_speed: the robot's maximum speed in m/s (``--max-speed``): absolute speeds said in
            the sentence ("no faster than 0.3 m/s") become percents of it; None refuses them.
    """

    nodes: int | None = None
    seed: int = 0
    planner: str = "igprm"
    scale: float | None = None
    density: float | None = None
    k: int | None = DEFAULT_MAP_K
    tile: int = DEFAULT_TILE
    margin: int = DEFAULT_MARGIN
    force: bool = False
    progress: bool = False
    cost_source: str = "model"
    refine: bool = True
    strict_map: bool = True
    conditioning: str = "reading"
    max_speed: float | None = None

    def __post_init__(self) -> None:
        # the planner table and the reader come with the checks, not with the options type
        from igprm.costs.conditioning import CONDITIONINGS
        from igprm.costs.request import check_max_speed
        from igprm.planning.api import PLANNERS

        object.__setattr__(self, "max_speed", check_max_speed(self.max_speed))
        if self.planner not in PLANNERS:
            raise ParameterError(f"unknown planner {self.planner!r}; expected one of {', '.join(PLANNERS)}")
        if self.conditioning not in CONDITIONINGS:
            raise ParameterError(f"unknown conditioning {self.conditioning!r}; expected one of "
                                 f"{', '.join(CONDITIONINGS)}")
        if self.cost_source not in COST_SOURCES:
            raise ParameterError(f"unknown cost source {self.cost_source!r}; expected one of "
                                 f"{', '.join(COST_SOURCES)}")
        seed = self.seed
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            try:
                import numpy as np

                ok = isinstance(seed, np.integer) and not isinstance(seed, bool) and seed >= 0
            except ImportError:  # pragma: no cover
                ok = False
            if not ok:
                raise ParameterError(f"seed must be an integer >= 0, got {seed!r}")
            object.__setattr__(self, "seed", int(seed))
        if self.scale is not None:
            try:
                s = float(self.scale)
            except (TypeError, ValueError):
                raise ParameterError(f"scale must be a positive number of m/px, got {self.scale!r}") from None
            if not (math.isfinite(s) and s > 0):
                raise ParameterError(f"scale must be a positive number of m/px, got {self.scale!r}")

    @classmethod
    def make(cls, options: "PlanOptions | None" = None, **overrides: Any) -> "PlanOptions":
        """``options`` (or the defaults) with ``overrides`` applied; an unknown name is a
        :class:`ParameterError` naming it."""
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(overrides) - names)
        if unknown:
            raise ParameterError(f"unknown planning option(s) {', '.join(unknown)}; expected "
                                 f"{', '.join(sorted(names))}")
        base = options if options is not None else cls()
        if not isinstance(base, cls):
            raise ParameterError(f"options must be a PlanOptions, got {type(base).__name__}")
        return dataclasses.replace(base, **overrides) if overrides else base
