"""igprm: instruction-guided probabilistic roadmaps for mobile robots.

Public names are imported lazily so that ``import igprm`` stays cheap (no torch until a
model is used).
"""

from __future__ import annotations

from igprm.errors import (
    AmbiguousInstructionError,
    CostMapError,
    DatasetError,
    IgprmError,
    InstructionError,
    IrrelevantInstructionError,
    MapError,
    ModelError,
    NotUnderstoodError,
    ParameterError,
    PointError,
    RefusedInstructionError,
    RegionError,
    RouteGraphError,
)
from igprm.grid import Grid
from igprm.lazy import lazy_getattr

__version__ = "0.1.0"

_LAZY = {
    "load_map": "igprm.mapio",
    "save_map": "igprm.mapio",
    "load_cost_map": "igprm.mapio",
    "map_hash": "igprm.mapio",
    "bundled_maps": "igprm.mapio",
    "bundled_map_path": "igprm.mapio",
    "check_cost_map": "igprm.costmap",
    "PlanResult": "igprm.planning.result",
    "Roadmap": "igprm.planning.roadmap",
    "build_roadmap": "igprm.planning.roadmap",
    "plan": "igprm.planning.api",
    "astar": "igprm.planning.astar",
    "CostModel": "igprm.model.costmodel",
    "load_dataset": "igprm.dataset",
    "build_dataset": "igprm.dataset",
    "Instance": "igprm.envs.base",
    "plan_on_map": "igprm.dropin",
    "build_map_roadmap": "igprm.dropin",
    "MapRoadmap": "igprm.dropin",
    "MapPlanResult": "igprm.dropin",
    "save_map_roadmap": "igprm.dropin",
    "load_map_roadmap": "igprm.dropin",
    "write_path": "igprm.exports",
    "write_nav2_mask": "igprm.exports",
    "load_nav2_mask": "igprm.exports",
    "write_speed_mask": "igprm.exports",
    "export_route_graph": "igprm.integrations.nav2_route",
    "load_route_graph": "igprm.integrations.nav2_route",
    "Scene": "igprm.envs.base",
    "load_regions": "igprm.regions",
    "Regions": "igprm.regions",
    "Region": "igprm.regions",
}

__all__ = [
    "AmbiguousInstructionError", "CostMapError", "DatasetError", "Grid", "IgprmError",
    "InstructionError", "IrrelevantInstructionError", "MapError", "ModelError", "NotUnderstoodError",
    "ParameterError", "RefusedInstructionError",
    "PointError", "RegionError", "RouteGraphError", "__version__", *_LAZY,
]


__getattr__ = lazy_getattr(__name__, _LAZY, globals())
