"""Figures of the building model: expert costs of readings on floor plans and real maps,
learned against expert costs on test instances, and wide vs rapid paths on a whole map.

Each function writes one PNG (matplotlib, Agg) and returns its path; see docs/building.md
for the commands that made the bundled figures.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from igprm.errors import ParameterError
from igprm.experiments.figures import save_figure

logger = logging.getLogger(__name__)

#: Readings drawn by :func:`expert_figure`.
EXPERT_KEYS: tuple[str, ...] = ("none", "wide", "narrow", "careful+wheeled", "careful+legged", "wide+careful")


def expert_figure(out: str | Path, *, plan_seed: int = 3, map_name: str = "willow-full",
                  window: tuple[int, int, int, int] = (180, 80, 380, 330),
                  keys: Sequence[str] = EXPERT_KEYS, step_seed: int = 0) -> Path:
    """Expert costs under ``keys`` on a procedural floor plan (row 1) and on a window
    (row0, col0, row1, col1 at 0.1 m/px) of a bundled map with synthetic steps (row 2)."""
    from igprm.experiments.wholemaps import synthetic_steps
    from igprm.envs.building import SCALE_M, building_cost, clearance_m, load_building_maps
    from igprm.envs.floorplan import generate_floorplan
    from igprm.grid import Grid
    from igprm.viz import figure_plans

    plan = generate_floorplan(plan_seed, resolution=SCALE_M)
    maps = {m.name: m for m in load_building_maps()}
    if map_name not in maps:
        raise ParameterError(f"unknown building map {map_name!r}; known: {', '.join(sorted(maps))}")
    r0, c0, r1, c1 = window
    occ = maps[map_name].occupancy[r0:r1, c0:c1]
    grid = Grid(occ, SCALE_M)
    steps = synthetic_steps(grid, clearance_m(occ, SCALE_M), np.random.default_rng(step_seed))
    panels = []
    for label, o, h in (("floor plan", plan.occupancy, plan.step_height), (map_name, occ, steps)):
        for key in keys:
            cost = building_cost(o, SCALE_M, key, {"step_height": h})
            shown = np.maximum(cost, 0.35 * (h > 0) * (cost < 1))  # steps a reading ignores, faint
            panels.append({"occupancy": o, "cost": shown, "title": f"{label}: {key}"})
    return save_figure(figure_plans(panels, ncols=len(keys)), out)


def learned_figure(split: Any, model: Any, out: str | Path, *, indices: Sequence[int] = (0, 1, 2, 3, 4, 5)) -> Path:
    """Expert (top) and learned (bottom) cost of test instances ``indices`` of a building split."""
    from igprm.experiments.inputs import instance_grid
    from igprm.viz import figure_plans

    idx = [int(i) for i in indices if 0 <= int(i) < len(split)]
    if not idx:
        raise ParameterError("no instance index lies in the split")
    grids = [instance_grid(split, i, model.pixel_scale) for i in idx]
    learned = model.predict_batch(grids, [split.instruction[i] for i in idx])
    panels = [{"occupancy": split.occupancy[i], "cost": split.expert_cost[i], "start": split.start[i],
               "goal": split.goal[i], "title": f"expert: {split.intent[i]}"} for i in idx]
    panels += [{"occupancy": split.occupancy[i], "cost": c, "start": split.start[i], "goal": split.goal[i],
                "title": f"learned: {split.instruction[i][:28]}"} for i, c in zip(idx, learned)]
    return save_figure(figure_plans(panels, ncols=len(idx)), out)


def effect_figure(out: str | Path, *, map_name: str = "willow-full", model: Any = "building",
                  wide: str = "Keep to the wide corridors.", rapid: str = "We're late, go direct.",
                  pair_seed: int = 0, seed: int = 0) -> Path:
    """Two panels on a whole bundled map: the learned cost of ``wide`` and of ``rapid``
    underneath, both paths (wide solid black, rapid dashed) over a far-apart pair."""
    from igprm.experiments.wholemaps import far_pairs
    from igprm.dropin import build_map_roadmap
    from igprm.envs.building import clearance_m
    from igprm.mapio import bundled_map_path, load_map
    from igprm.viz import figure_plans

    grid = load_map(bundled_map_path(map_name))
    pairs = far_pairs(grid, clearance_m(grid.occupancy, grid.resolution), 1, np.random.default_rng(pair_seed))
    if not pairs:
        raise ParameterError(f"no far-apart start/goal pair on {map_name!r}")
    s, g = pairs[0]
    prepared = {t: build_map_roadmap(grid, t, model=model, seed=seed) for t in (wide, rapid)}
    paths = {t: p.query(s, g) for t, p in prepared.items()}
    px_s, px_g = grid.world_to_pixel(s), grid.world_to_pixel(g)
    panels = []
    for t in (wide, rapid):
        other = rapid if t == wide else wide
        cost = prepared[t].cost_map
        cost = cost() if callable(cost) else cost  # a method in igprm.dropin, a property before
        panels.append({"occupancy": grid.occupancy, "cost": cost, "start": px_s, "goal": px_g,
                       "path": paths[t].path_pixels,
                       "extra_paths": {f"{'rapid' if t == wide else 'wide'}: {other}": paths[other].path_pixels},
                       "title": f"{'wide' if t == wide else 'rapid'}: its cost, its path solid"})
    return save_figure(figure_plans(panels, ncols=2, dpi=110), out)
