"""Figures in the style of the IG-PRM paper: obstacles blue, roadmap edges gray, the
solution path black, the start a green circle and the goal a red circle, optionally over
the cost map (a light colormap with a colorbar).

Drawing uses matplotlib's object API with the Agg canvas (no pyplot, no window): the
functions return matplotlib objects and save PNG files on request. Axes are in pixel
coordinates with the origin at the top-left corner, like the image: pixel ``(r, c)``
covers ``x in [c, c+1)``, ``y in [r, r+1)``, the same convention as the planners' points.
"""

from __future__ import annotations

import logging
import math
from itertools import cycle
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure

from igprm.errors import ParameterError
from igprm.metrics import check_cost, check_occupancy, check_path

logger = logging.getLogger(__name__)

#: Colours of the paper's figures.
OBSTACLE_COLOR = "#1f4fbf"
EDGE_COLOR = "#9a9a9a"
NODE_COLOR = "#6e6e6e"
PATH_COLOR = "black"
START_COLOR = "#1fa83a"
GOAL_COLOR = "#e0201b"
#: Light colormap for cost maps: matplotlib's "Oranges" up to 70 % (0 = white, 1 = orange),
#: so that gray edges and the black path stay visible on costly cells.
COST_CMAP = ListedColormap(colormaps["Oranges"](np.linspace(0.0, 0.7, 256)), name="cost")
#: Colours for ``extra_paths``, chosen apart from the ones above and from the cost map.
EXTRA_COLORS = ("#d62fd6", "#17becf", "#8c564b", "#9467bd", "#bcbd22", "#7f7f7f")

PANEL_KEYS = frozenset({"occupancy", "cost", "roadmap_points", "roadmap_edges", "path", "start",
                        "goal", "title", "extra_paths", "places", "roadmap_alpha"})
#: How named places are drawn, by role: avoided hatched, via outlined, zones shaded, the
#: others a thin dashed outline; every one labelled.
PLACE_COLORS = {"avoid": "#c0392b", "via": "#1f7a3a", "zone": "#8e44ad", None: "#555555"}
PLACE_ROLES = ("avoid", "via", "zone", None)


def _point(value: Any, name: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{name} must be an (x, y) pair of numbers: {exc}") from exc
    if arr.shape != (2,) or not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be a finite (x, y) pair, got {value!r}")
    return arr


def _segments(points: Any, edges: Any) -> np.ndarray:
    """Roadmap edges as float (E, 2, 2) segments.

    ``edges`` is either (E, 2) integer indices into ``points`` (N, 2) or (E, 2, 2) segments.
    """
    try:
        arr = np.asarray(edges)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"roadmap_edges must be an array: {exc}") from exc
    if arr.size == 0:
        return np.zeros((0, 2, 2))
    if arr.ndim == 3 and arr.shape[1:] == (2, 2):
        seg = arr.astype(np.float64)
        if not np.all(np.isfinite(seg)):
            raise ParameterError("roadmap_edges contains NaN or infinite coordinates")
        return seg
    if arr.ndim != 2 or arr.shape[1] != 2 or not np.issubdtype(arr.dtype, np.integer):
        raise ParameterError("roadmap_edges must be (E, 2) integer node indices or (E, 2, 2) "
                             f"segments, got shape {arr.shape} and dtype {arr.dtype}")
    if points is None:
        raise ParameterError("roadmap_edges given as node indices need roadmap_points")
    pts = check_path(points, "roadmap_points")
    if arr.min() < 0 or arr.max() >= len(pts):
        raise ParameterError(f"roadmap_edges index nodes outside 0..{len(pts) - 1}")
    return pts[arr]


def plot_places(ax: Axes, places: Any, shape: tuple[int, int]) -> None:
    """Draw named places on ``ax`` (axes of a (H, W) = ``shape`` map): each a dict with
    ``name``, ``mask`` (bool, any size: it is stretched over the map) and ``role``
    ("avoid": hatched, "via": outlined, "zone": shaded, None: thin dashed outline), labelled."""
    height, width = shape
    for i, place in enumerate(places or ()):
        if not isinstance(place, dict) or not {"name", "mask"} <= set(place):
            raise ParameterError(f"place {i} must be a dict with 'name' and 'mask'")
        role = place.get("role")
        if role not in PLACE_ROLES:
            raise ParameterError(f"place {place['name']!r}: role must be one of {PLACE_ROLES}, got {role!r}")
        mask = np.asarray(place["mask"], dtype=bool)
        if mask.ndim != 2 or not mask.any():
            continue
        color = PLACE_COLORS[role]
        h, w = mask.shape
        xs = (np.arange(-1, w + 1) + 0.5) * width / w
        ys = (np.arange(-1, h + 1) + 0.5) * height / h
        padded = np.pad(mask, 1).astype(np.float32)
        if role == "avoid":
            fill = ax.contourf(xs, ys, padded, levels=[0.5, 1.5], colors="none", hatches=["////"], zorder=1.5)
            fill.set_edgecolor(color)
            fill.set_linewidth(0)
        elif role == "zone":
            ax.contourf(xs, ys, padded, levels=[0.5, 1.5], colors=[color], alpha=0.2, zorder=1.5)
        ax.contour(xs, ys, padded, levels=[0.5], colors=[color], zorder=1.6,
                   linewidths=1.6 if role else 0.6, linestyles="solid" if role else "dashed")
        rows, cols = np.nonzero(mask)
        ax.text(float(cols.mean() + 0.5) * width / w, float(rows.mean() + 0.5) * height / h, str(place["name"]),
                fontsize=6 if role is None else 7, color=color, ha="center", va="center", zorder=4.5,
                fontweight="bold" if role else "normal",
                bbox=dict(boxstyle="round,pad=0.15", facecolor="white", alpha=0.7, linewidth=0))


def plot_plan(ax: Axes, occupancy: Any, *, cost: Any = None, roadmap_points: Any = None,
              roadmap_edges: Any = None, path: Any = None, start: Any = None, goal: Any = None,
              title: str | None = None, extra_paths: dict[str, Any] | None = None,
              places: Any = None, roadmap_alpha: float = 1.0) -> Axes:
    """Draw one planning problem on ``ax`` and return ``ax``.

    Args:
        occupancy: bool (H, W), True = obstacle (or a :class:`igprm.Grid`), drawn blue.
        cost: optional float (H, W) in [0, 1], drawn underneath with a colorbar.
        roadmap_points: optional (N, 2) node points (x, y), small gray dots.
        roadmap_edges: optional (E, 2) node indices or (E, 2, 2) segments, gray lines.
        path: optional (K, 2) solution path, black; empty paths are skipped.
        start, goal: optional (x, y) points, green and red circles.
        title: optional panel title.
        extra_paths: optional {label: (K, 2) path} drawn in other colours with a legend.
        places: optional named places (:func:`plot_places`).
        roadmap_alpha: opacity of the roadmap (1: the paper's look; lower: faint).
    """
    occ = check_occupancy(occupancy)
    height, width = occ.shape
    extent = (0, width, height, 0)
    if cost is not None:
        cmap_cost = check_cost(cost, occ.shape)
        image = ax.imshow(cmap_cost, cmap=COST_CMAP, vmin=0.0, vmax=1.0, extent=extent,
                          interpolation="nearest", zorder=0)
        bar = ax.figure.colorbar(image, ax=ax, fraction=0.046, pad=0.03)
        bar.set_label("cost", fontsize=8)
        bar.ax.tick_params(labelsize=7)
    else:
        ax.imshow(np.zeros(occ.shape), cmap=ListedColormap(["white"]), extent=extent, zorder=0)
    obstacles = np.ma.masked_where(~occ, np.ones(occ.shape))
    ax.imshow(obstacles, cmap=ListedColormap([OBSTACLE_COLOR]), vmin=0, vmax=1, extent=extent,
              interpolation="nearest", zorder=1)
    if places:
        plot_places(ax, places, occ.shape)

    if roadmap_edges is not None:
        segments = _segments(roadmap_points, roadmap_edges)
        if len(segments):
            ax.add_collection(LineCollection(segments, colors=EDGE_COLOR, linewidths=0.6,
                                             alpha=0.9 * roadmap_alpha, zorder=2))
    if roadmap_points is not None:
        pts = check_path(roadmap_points, "roadmap_points", allow_empty=True)
        if len(pts):
            ax.scatter(pts[:, 0], pts[:, 1], s=3, color=NODE_COLOR, linewidths=0, alpha=roadmap_alpha, zorder=3)

    legend = False
    if extra_paths:
        for (label, extra), color in zip(extra_paths.items(), cycle(EXTRA_COLORS)):
            pts = check_path(extra, f"extra path {label!r}", allow_empty=True)
            if len(pts):
                ax.plot(pts[:, 0], pts[:, 1], color=color, linewidth=1.6, linestyle="--",
                        label=str(label), zorder=4)
                legend = True
    if path is not None:
        pts = check_path(path, "path", allow_empty=True)
        if len(pts):
            ax.plot(pts[:, 0], pts[:, 1], color=PATH_COLOR, linewidth=2.0, label="path",
                    solid_capstyle="round", zorder=5)
    for value, name, color in ((start, "start", START_COLOR), (goal, "goal", GOAL_COLOR)):
        if value is not None:
            x, y = _point(value, name)
            ax.plot([x], [y], marker="o", markersize=8, color=color, markeredgecolor="white",
                    markeredgewidth=1.2, linestyle="none", zorder=6)

    if legend:
        ax.legend(loc="upper right", fontsize=7, framealpha=0.85)
    ax.set_xlim(0, width)
    ax.set_ylim(height, 0)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=9)
    return ax


def figure_plans(panels: list[dict[str, Any]], *, ncols: int | None = None,
                 out: str | PathLike[str] | None = None, dpi: int = 120) -> Figure:
    """Panels side by side, each a dict of :func:`plot_plan` keyword arguments.

    ``ncols`` defaults to ``min(len(panels), 4)``; the figure is saved (PNG by default,
    parent folders created) when ``out`` is given, at ``dpi`` dots per inch.
    """
    if not panels:
        raise ParameterError("figure_plans needs at least one panel")
    for i, panel in enumerate(panels):
        if not isinstance(panel, dict) or "occupancy" not in panel:
            raise ParameterError(f"panel {i} must be a dict with at least an 'occupancy' entry")
        unknown = set(panel) - PANEL_KEYS
        if unknown:
            raise ParameterError(f"panel {i} has unknown keys {sorted(unknown)}; "
                                 f"allowed: {sorted(PANEL_KEYS)}")
    if ncols is None:
        ncols = min(len(panels), 4)
    if not isinstance(ncols, int) or ncols < 1:
        raise ParameterError(f"ncols must be a positive integer, got {ncols!r}")
    if not isinstance(dpi, (int, float)) or not math.isfinite(dpi) or dpi <= 0:
        raise ParameterError(f"dpi must be a positive number, got {dpi!r}")
    ncols = min(ncols, len(panels))
    nrows = math.ceil(len(panels) / ncols)

    height, width = check_occupancy(panels[0]["occupancy"]).shape
    has_bar = any(p.get("cost") is not None for p in panels)
    panel_w = 3.0 + (0.6 if has_bar else 0.0)
    panel_h = 3.0 * height / width + (0.35 if any(p.get("title") for p in panels) else 0.1)
    fig = Figure(figsize=(panel_w * ncols, panel_h * nrows), dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
    for ax, panel in zip(axes, panels):
        plot_plan(ax, **panel)
    for ax in axes[len(panels):]:
        ax.set_axis_off()
    if out is not None:
        target = Path(out)
        target.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(target, dpi=dpi)
        logger.info("saved figure to %s", target)
    return fig
