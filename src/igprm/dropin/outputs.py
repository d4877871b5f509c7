"""Files a drop-in plan is written to: the path (nav_msgs/Path YAML or JSON, GeoJSON), the
cost map as a Nav2 costmap-filter mask, and a figure."""

from __future__ import annotations

import textwrap
from typing import Any


def write_outputs(result: Any, *, out: str | None = None, format: str | None = None,
                  nav2_mask: str | None = None, plot: str | None = None, keepout: str | None = None,
                  regions_geojson: str | None = None, speed_mask: str | None = None) -> dict[str, str]:
    """Write the files that were asked for; returns {"path"|"nav2_mask"|"keepout"|
    "regions_geojson"|"speed_mask"|"plot": file}. The path file is skipped when there is no path.

    ``speed_mask``: the sentence's speed zones (and, for a careful route, the cells near
    obstacles) as a Nav2 SpeedFilter mask, percent, 0 = no limit
    (:func:`igprm.dropin.constraints.speed_limits`, :func:`igprm.exports.write_speed_mask`).

    ``nav2_mask``: the composed cost (learned cost, avoided regions at 1) as a Nav2
    costmap-filter mask; ``keepout``: the avoided regions as a Nav2 keepout filter mask;
    ``regions_geojson``: the regions and the path as GeoJSON."""
    from igprm.errors import ParameterError
    from igprm.exports import path_format, write_nav2_mask, write_path

    written: dict[str, str] = {}
    if out:
        fmt = path_format(out, format)
        if result.success:
            written["path"] = str(write_path(result.path_world, out, format=fmt))
    if nav2_mask:
        cost = result.cost_map
        if cost is None:
            raise ParameterError("--nav2-mask needs a cost map: give --instruction or --cost")
        written["nav2_mask"] = str(write_nav2_mask(cost, result.grid, nav2_mask))
    regions = getattr(result.roadmap, "regions", None)
    if speed_mask:
        written["speed_mask"] = str(write_speed_limits(result, speed_mask))
    if (keepout or regions_geojson) and regions is None:
        raise ParameterError("--keepout and --regions-geojson need a regions file (--regions FILE)")
    if keepout:
        from igprm.exports import write_keepout_mask

        avoided = (result.places or {}).get("avoid") or None
        if not avoided:
            raise ParameterError("--keepout writes the avoided regions, and the sentence avoids none")
        written["keepout"] = str(write_keepout_mask(keepout, result.grid, regions, avoided))
    if regions_geojson:
        import json
        from pathlib import Path

        from igprm.exports import regions_geojson as to_geojson
        from igprm.support import atomic_write

        doc = to_geojson(regions, result.grid, result.path_world if result.success else None)
        written["regions_geojson"] = str(atomic_write(Path(regions_geojson), json.dumps(doc).encode()))
    if plot:
        written["plot"] = str(plot_result(result, plot))
    return written


def write_speed_limits(result: Any, yaml_path: str) -> str:
    """Write the Nav2 SpeedFilter mask of a plan's reading (its zones, and near obstacles
    for a careful route) on the map as loaded; returns the YAML path."""
    from igprm.dropin.constraints import Constraints, speed_limits
    from igprm.exports import write_speed_mask
    from igprm.reading.fields import Zone

    reading = (result.interpretation or {}).get("reading") or {}
    said = Constraints(zones=tuple(Zone(**z) for z in reading.get("zones") or ()),
                       careful=reading.get("pace") == "careful")
    bound = getattr(result.roadmap, "constraints", None)
    if bound is not None:
        said = Constraints(zones=bound.said.zones, careful=bound.said.careful or said.careful)
    grid = result.grid
    percent = speed_limits(grid, result.roadmap.regions, said.zones, said.careful)
    return str(write_speed_mask(yaml_path, grid, percent))


def place_panels(prepared: Any) -> list[dict[str, Any]]:
    """The named places of a prepared map for :func:`igprm.viz.plot_places`: every region
    of its regions file (or the places its sentence names), with role "avoid", "via" or None
    by the sentence; masks on the original map."""
    layout_ = prepared.places
    request = layout_.request if layout_ is not None else None
    role = {**{n: "via" for n in (request.via if request else ())},
            **{n: "avoid" for n in (request.avoid if request else ())}}
    if prepared.regions is not None:
        masks = prepared.regions.masks(prepared.loaded_grid)
    else:
        masks = dict(layout_.masks) if layout_ is not None else {}
    return [{"name": name, "mask": mask, "role": role.get(name)} for name, mask in masks.items()]


def plan_panel(result: Any, title: str | None = None, *, roadmap: bool = True) -> dict[str, Any]:
    """One :func:`igprm.viz.figure_plans` panel of a drop-in result: the working map, its
    cost, the named places, the roadmap (unless ``roadmap`` is False) and the path, in
    working pixels. The default title says the planner, the length and the reading."""
    rm = result.roadmap
    rs = rm.resampling
    path = rs.to_working(result.path_pixels) if result.success else None
    if title is None:
        unit_px = rm.default_pixels
        length = result.length_m / result.grid.resolution if unit_px else result.length_m
        title = f"{rm.planner}: " + (f"{length:.1f} {'px' if unit_px else 'm'}" if result.success else "no path")
        if rm.instruction:
            title += "\n" + textwrap.fill(f'"{rm.instruction}"', 46)
        title += "\n" + textwrap.fill(f"read as: {result.reading_words()}", 46)
    panel: dict[str, Any] = dict(occupancy=rm.working.occupancy, cost=rm.cost, path=path,
                                 start=rs.to_working(result.start), goal=rs.to_working(result.goal), title=title,
                                 places=place_panels(rm))
    if roadmap and rm.roadmap is not None:
        panel.update(roadmap_points=rm.roadmap.points, roadmap_edges=rm.roadmap.edges)
    return panel


def plot_result(result: Any, out: str) -> str:
    """Figure of the working map, its cost, the named places and the path (working pixels);
    the roadmap is drawn faintly for images and arrays and left out for map files (where it
    would cover the map)."""
    from igprm.viz import figure_plans

    map_file = not result.roadmap.default_pixels
    panel = plan_panel(result, roadmap=not map_file)
    panel["roadmap_alpha"] = 0.35
    figure_plans([panel], out=out, dpi=int(min(400, max(120, result.roadmap.working.width / 2.5))))
    return out
