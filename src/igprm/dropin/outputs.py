"""Files a drop-in plan is written to: the path (nav_msgs/Path YAML or JSON, GeoJSON), the
cost map as a Nav2 costmap-filter mask, and a figure."""

from __future__ import annotations

from typing import Any


def write_outputs(result: Any, *, out: str | None = None, format: str | None = None,
                  nav2_mask: str | None = None, plot: str | None = None) -> dict[str, str]:
    """Write the path, the Nav2 mask and the figure that were asked for; returns
    {"path"|"nav2_mask"|"plot": file}. The path file is skipped when there is no path."""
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
    if plot:
        written["plot"] = str(plot_result(result, plot))
    return written


def plot_result(result: Any, out: str) -> str:
    """Figure of the working map, its cost, the roadmap and the path (working pixels)."""
    from igprm.viz import figure_plans

    rm = result.roadmap
    rs = rm.resampling
    path = rs.to_working(result.path_pixels) if result.success else None
    title = f"{rm.planner}: " + (f"{result.length_m:.1f} m" if result.success else "no path")
    if rm.instruction:
        title += f"\n{rm.instruction}"
    panel: dict[str, Any] = dict(occupancy=rm.working.occupancy, cost=rm.cost, path=path,
                                 start=rs.to_working(result.start), goal=rs.to_working(result.goal), title=title)
    if rm.roadmap is not None:
        panel.update(roadmap_points=rm.roadmap.points, roadmap_edges=rm.roadmap.edges)
    figure_plans([panel], out=out, dpi=int(min(400, max(120, rm.working.width / 2.5))))
    return out
