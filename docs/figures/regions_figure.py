"""Make docs/figures/regions_willow.png: the Willow map with its bundled regions, the path
for "take the shortest route" and for "stay out of the west corridor" side by side.

Run from the repository root: ``.venv/bin/python docs/figures/regions_figure.py``
(prints what each path entered and its length; seed 0, the default building model).
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import PathPatch  # noqa: E402
from matplotlib.path import Path as MplPath  # noqa: E402

import igprm  # noqa: E402
from igprm.exports import regions_entered  # noqa: E402
from igprm.mapio import bundled_map_path  # noqa: E402
from igprm.regions import bundled_regions_path, load_regions  # noqa: E402

OUT = Path(__file__).resolve().parent / "regions_willow.png"
MAP = "willow-full"
START, GOAL = (30.0, 9.6), (30.0, 21.0)  # world metres: east ends of the south and north corridors
AVOID = "west corridor"
TEXTS = ("take the shortest route", f"stay out of the {AVOID}")


def main() -> int:
    grid = igprm.load_map(bundled_map_path(MAP))
    regions = load_regions(bundled_regions_path(MAP), grid)
    results = [igprm.plan_on_map(grid, START, GOAL, text, regions=regions, seed=0) for text in TEXTS]
    h, w = grid.shape
    extent = (grid.origin[0], grid.origin[0] + w * grid.resolution, grid.origin[1], grid.origin[1] + h * grid.resolution)
    shade = np.where(grid.occupancy, 0.15, 1.0)
    unknown = grid.layers.get("unknown")
    if unknown is not None:
        shade[unknown > 0] = 0.8
    fig, axes = plt.subplots(1, 2, figsize=(13, 6.2), constrained_layout=True)
    for ax, text, result in zip(axes, TEXTS, results):
        ax.imshow(shade, cmap="gray", vmin=0, vmax=1, extent=extent, interpolation="nearest")
        for region in regions:
            avoided = region.name == AVOID and "stay out" in text
            for exterior, holes in region.world_parts():
                rings = [exterior, *holes]
                verts = np.concatenate([np.vstack([r, r[:1]]) for r in rings])
                codes = np.concatenate([[MplPath.MOVETO] + [MplPath.LINETO] * (len(r) - 1) + [MplPath.CLOSEPOLY]
                                        for r in rings])
                ax.add_patch(PathPatch(MplPath(verts, codes), facecolor="#e03131" if avoided else "#4c6ef5",
                                       alpha=0.35 if avoided else 0.15, edgecolor="#c92a2a" if avoided else "#364fc7",
                                       lw=1.2))
            cx, cy = region.world_parts()[0][0].mean(axis=0)
            ax.text(cx, cy, region.name, ha="center", va="center", fontsize=7, color="#1c1c1c",
                    bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.7})
        path = np.asarray(result.path_world)
        entered = regions_entered(path, grid, regions) if result.success else []
        length = f"{result.length_m:.1f} m" if result.success else "no path"
        ax.plot(path[:, 0], path[:, 1], color="#f08c00", lw=2.5, zorder=5)
        ax.plot(*START, "o", color="#2f9e44", ms=8, zorder=6)
        ax.plot(*GOAL, "o", color="#e03131", ms=8, zorder=6)
        ax.set_title(f"“{text}”: {length}", fontsize=11)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        print(f"{text!r}: success={result.success} length={length} entered={entered} places={result.places}")
    fig.savefig(OUT, dpi=110)
    print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
