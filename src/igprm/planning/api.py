"""One call for one query: ``plan(map, start, goal, cost=..., planner=...)``."""

from __future__ import annotations

from typing import Any

import numpy as np

from igprm.errors import ParameterError
from igprm.grid import Grid
from igprm.planning.astar import astar
from igprm.planning.edgecost import DEFAULT_FLOOR
from igprm.planning.result import PlanResult
from igprm.planning.roadmap import build_roadmap

PLANNERS: tuple[str, ...] = ("igprm", "prm", "astar")
#: Keyword arguments :func:`plan` passes on to :func:`build_roadmap`.
ROADMAP_OPTIONS = frozenset({"k", "radius", "uniform_fraction", "floor", "step", "eps", "repair", "bridge_fraction"})


def plan(grid_or_occupancy: Grid | np.ndarray, start: Any, goal: Any, *, cost: np.ndarray | None = None,
         planner: str = "igprm", nodes: int = 300, seed: int | np.random.Generator = 0,
         **roadmap_kwargs: Any) -> PlanResult:
    """Plan one path from ``start`` to ``goal`` (pixel points (x, y)).

    ``planner``: "igprm" (cost-biased roadmap, needs ``cost``), "prm" (uniform roadmap,
    length weights) or "astar" (8-connected grid A*; ``nodes`` and ``seed`` unused, only
    ``floor`` is accepted in ``roadmap_kwargs``). Other keyword arguments go to
    :func:`igprm.planning.roadmap.build_roadmap` (k, radius, uniform_fraction, floor, step, eps,
    repair, bridge_fraction).
    """
    if planner not in PLANNERS:
        raise ParameterError(f"unknown planner {planner!r}; expected one of {', '.join(PLANNERS)}")
    if planner == "astar":
        extra = sorted(set(roadmap_kwargs) - {"floor"})
        if extra:
            raise ParameterError(f"planner 'astar' takes no {', '.join(extra)} (only floor)")
        policy = "prm" if cost is None else "igprm"
        return astar(grid_or_occupancy, cost, start, goal,
                     floor=roadmap_kwargs.get("floor", DEFAULT_FLOOR), policy=policy)
    unknown = sorted(set(roadmap_kwargs) - ROADMAP_OPTIONS)
    if unknown:
        raise ParameterError(f"unknown roadmap option(s) {', '.join(unknown)}; "
                             f"expected some of {', '.join(sorted(ROADMAP_OPTIONS))}")
    roadmap = build_roadmap(grid_or_occupancy, cost, nodes=nodes, policy=planner, seed=seed, **roadmap_kwargs)
    return roadmap.query(start, goal)
