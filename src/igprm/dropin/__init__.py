"""The drop-in global planner: one call from a map file, start, goal and sentence to a
collision-free path in world coordinates on the original map.

>>> from igprm.dropin import plan_on_map
>>> result = plan_on_map("building.yaml", (3.2, 7.5), (21.0, 4.1), "keep to the wide corridors")
>>> result.success, result.path_world          # (N, 2) metres in the map frame

Modules: :mod:`~igprm.dropin.inputs` (maps, limits, points), :mod:`~igprm.dropin.options`
(:class:`PlanOptions`), :mod:`~igprm.dropin.build` (prepare a map, plan once),
:mod:`~igprm.dropin.prepared` (:class:`MapRoadmap`, many queries),
:mod:`~igprm.dropin.result` (:class:`MapPlanResult`), :mod:`~igprm.dropin.storage`
(roadmap files), :mod:`~igprm.dropin.outputs` (path, mask and figure files).
"""

from __future__ import annotations

from igprm.dropin.build import build_map_roadmap, plan_on_map, prepare
from igprm.dropin.inputs import (
    MAX_MAP_PIXELS_ENV,
    check_map_size,
    default_pixels,
    load_planning_map,
    map_point,
    max_map_pixels,
)
from igprm.dropin.options import COST_SOURCES, DEFAULT_MAP_K, PlanOptions
from igprm.dropin.prepared import MAX_JOIN_RADIUS, MapRoadmap
from igprm.dropin.result import MapPlanResult
from igprm.lazy import lazy_getattr

__all__ = [
    "COST_SOURCES", "DEFAULT_MAP_K", "MAX_JOIN_RADIUS", "MAX_MAP_PIXELS_ENV", "MapPlanResult", "MapRoadmap",
    "PlanOptions", "build_map_roadmap", "check_map_size", "default_pixels", "load_map_roadmap",
    "load_planning_map", "map_point", "max_map_pixels", "plan_on_map", "prepare", "save_map_roadmap",
]

#: Roadmap files are read and written on first use (a plan neither saves nor loads one).
__getattr__ = lazy_getattr(__name__, {"load_map_roadmap": "igprm.dropin.storage",
                                      "save_map_roadmap": "igprm.dropin.storage"}, globals())
