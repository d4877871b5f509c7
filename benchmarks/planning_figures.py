"""Figures of docs/planning.md: the roadmap repair on a cluttered indoor crop, and a raw
against a refined (shortcut + smoothed) path on the Willow Garage map.

* ``planning_repair.png``: the first indoor test instance (``runs/data2/indoor``, roadmap
  seeds as ``igprm evaluate`` draws them, 300 nodes, expert cost) where IG-PRM without the
  repair fails the oracle check and with it succeeds: both roadmaps and paths side by side.
* ``planning_smoothing.png``: the drop-in planner on ``willow-full-0.05`` with the bundled
  indoor model and the bigmap benchmark's sentence, start and goal; the raw path (the
  roadmap path on the original map) and the refined one
  (:func:`igprm.planning.smoothing.refine_path`), cropped to the paths, with the predicted
  cost underneath, and the lengths, costs and clearances measured in the title.

Usage::

    .venv/bin/python benchmarks/planning_figures.py --data runs/data2 --out docs/figures
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from scipy import ndimage

from igprm.dataset import load_dataset
from igprm.envs.base import child_seed
from igprm.metrics import path_length, path_success
from igprm.planning.roadmap import build_roadmap
from igprm.planning.smoothing import PathRefiner
from igprm.viz import figure_plans


def _old_fails(ds: Any, i: int, j: int, nodes: int, no_path: bool) -> bool:
    """Whether IG-PRM without repair fails instance ``i`` with seed ``j`` (with no path at
    all when ``no_path``, else in any way)."""
    occ, cost = ds.occupancy[i], ds.expert_cost[i]
    res = build_roadmap(occ, cost, nodes=nodes, seed=child_seed(0, i, j), repair=False).query(ds.start[i], ds.goal[i])
    if no_path:
        return not res.success
    return not (res.success and path_success(res.path, occ, cost, 0.5))


def repair_figure(data: Path, out: Path, nodes: int = 300) -> dict[str, Any]:
    ds = load_dataset(data / "indoor", "test")
    for i, j in ((i, j) for want_none in (True, False) for i in range(len(ds)) for j in range(3)
                 if _old_fails(ds, i, j, nodes, want_none)):
        occ, cost = ds.occupancy[i], ds.expert_cost[i]
        if True:
            seed = child_seed(0, i, j)
            old = build_roadmap(occ, cost, nodes=nodes, seed=seed, repair=False)
            r_old = old.query(ds.start[i], ds.goal[i])
            new = build_roadmap(occ, cost, nodes=nodes, seed=seed)
            r_new = new.query(ds.start[i], ds.goal[i])
            if not (r_new.success and path_success(r_new.path, occ, cost, 0.5)):
                continue
            what = "no path" if not r_old.success else "path crosses cost-1 cells"
            panels = [dict(occupancy=occ, cost=cost, roadmap_points=old.points, roadmap_edges=old.edges,
                           path=r_old.path if r_old.success else None, start=ds.start[i], goal=ds.goal[i],
                           title=f"IG-PRM, no repair: {what}"),
                      dict(occupancy=occ, cost=cost, roadmap_points=new.points, roadmap_edges=new.edges,
                           path=r_new.path, start=ds.start[i], goal=ds.goal[i],
                           title="IG-PRM + repair: success")]
            figure_plans(panels, ncols=2, out=out / "planning_repair.png", dpi=130)
            return {"instance": i, "seed_index": j, "intent": ds.intent[i], "old": what,
                    "nodes": [old.n_nodes, new.n_nodes]}
    return {}


def smoothing_figure(out: Path) -> dict[str, Any]:
    from igprm.bench.bigmap import GOAL, INSTRUCTION, MAP_NAME, START
    from igprm.dropin.build import build_map_roadmap
    from igprm.mapio import bundled_map_path

    prepared = build_map_roadmap(bundled_map_path(MAP_NAME), INSTRUCTION, model="indoor", refine=False)
    raw = prepared.query(START, GOAL)
    refined = replace(prepared, refine=True).query(START, GOAL)
    occ, cost = prepared.grid.occupancy, prepared.cost_map()
    refiner = PathRefiner(occ, cost)
    dist = ndimage.distance_transform_edt(~occ)

    def along(path: np.ndarray) -> np.ndarray:       # distance to obstacles every 0.25 px of arc
        samples = np.concatenate([a + np.linspace(0, 1, max(2, int(np.ceil(np.hypot(*(b - a)) * 4))))[:, None] * (b - a)
                                  for a, b in zip(path[:-1], path[1:])])
        return dist[samples[:, 1].astype(int), samples[:, 0].astype(int)]

    p_raw, p_ref = raw.path_pixels, refined.path_pixels
    both = np.concatenate([p_raw, p_ref])
    lo = np.maximum(np.floor(both.min(0)) - 25, 0).astype(int)
    hi = np.minimum(np.ceil(both.max(0)) + 25, [occ.shape[1], occ.shape[0]]).astype(int)
    crop = (slice(lo[1], hi[1]), slice(lo[0], hi[0]))
    stats = {name: {"points": len(p), "length_px": path_length(p), "cost": refiner.cost_of(p),
                    "median_clearance_px": float(np.median(along(p))),
                    "share_within_2px": float(np.mean(along(p) <= 2.0))}
             for name, p in (("raw", p_raw), ("refined", p_ref))}
    res = prepared.grid.resolution
    title = (f"raw {len(p_raw)} pts, {stats['raw']['length_px'] * res:.1f} m  |  refined {len(p_ref)} pts, "
             f"{stats['refined']['length_px'] * res:.1f} m")
    # A zoom on the stretch where the two paths differ most.
    gap = np.array([np.min(np.hypot(*(p_ref - q).T)) for q in p_raw])
    centre = p_raw[int(np.argmax(gap))]
    zlo = np.maximum(centre - 40, 0).astype(int)
    zhi = np.minimum(centre + 40, [occ.shape[1], occ.shape[0]]).astype(int)
    zoom = (slice(zlo[1], zhi[1]), slice(zlo[0], zhi[0]))
    figure_plans([dict(occupancy=occ[crop], cost=cost[crop], path=p_ref - lo, start=p_raw[0] - lo,
                       goal=p_raw[-1] - lo, extra_paths={"raw roadmap path": p_raw - lo}, title=title),
                  dict(occupancy=occ[zoom], cost=cost[zoom], path=_clip(p_ref - zlo, zhi - zlo),
                       extra_paths={"raw roadmap path": _clip(p_raw - zlo, zhi - zlo)},
                       title="zoom: 4 m around the largest difference")],
                 ncols=2, out=out / "planning_smoothing.png", dpi=150)
    return {"map": MAP_NAME, "instruction": INSTRUCTION, **stats}


def _clip(path: np.ndarray, size: np.ndarray) -> np.ndarray:
    """``path`` sampled every 0.5 px, its first run of samples inside a (w, h) window (for
    drawing a zoom)."""
    dense = np.concatenate([a + np.linspace(0, 1, max(2, int(np.hypot(*(b - a)) * 2)))[:, None] * (b - a)
                            for a, b in zip(path[:-1], path[1:])])
    inside = (dense[:, 0] >= 0) & (dense[:, 1] >= 0) & (dense[:, 0] < size[0]) & (dense[:, 1] < size[1])
    idx = np.flatnonzero(inside)
    if len(idx) == 0:
        return np.zeros((0, 2))
    end = idx[0] + int(np.argmin(inside[idx[0]:])) if not inside[idx[0]:].all() else len(dense)
    return dense[idx[0]:end]


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--data", type=Path, default=Path("runs/data2"))
    p.add_argument("--out", type=Path, default=Path("docs/figures"))
    args = p.parse_args(argv)
    info = {"repair": repair_figure(args.data, args.out), "smoothing": smoothing_figure(args.out)}
    print(json.dumps(info, default=float))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
