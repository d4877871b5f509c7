"""Check planning with named places on the bundled maps' regions files (issue 15's target).

For each map, random start/goal pairs in the main free area (outside every region, 4 cells
from any wall):

* **avoid**: plan "take the shortest route"; for every region that path enters, plan "stay
  out of the <region>"; where the planner made it impassable (a detour exists: its
  ``places.mode`` is "impassable"), count whether the new path never enters it (checked at
  points every quarter cell of the original map, :func:`igprm.exports.regions_entered`).
* **via**: plan "go through the <region>" for a random region; count whether the path
  enters it.

Pairs whose shortest route fails (start and goal not connected on the planner's working
map, which closes passages narrower than a working pixel) are counted, not tested.

Usage::

    .venv/bin/python benchmarks/regions_places.py --maps willow-full avz5floor_plan avz --pairs 20

Prints one line per map and one JSON object as the last line. Deterministic for a seed.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np
from scipy import ndimage

import igprm
from igprm.exports import regions_entered
from igprm.mapio import bundled_map_path
from igprm.regions import bundled_regions_path, load_regions

MARGIN_CELLS = 4


def endpoints(grid: igprm.Grid, masks: dict[str, np.ndarray], rng: np.random.Generator, n: int) -> list:
    """``n`` (start, goal) world pairs in the largest free component, off every region."""
    free = ~grid.occupancy
    labels, _ = ndimage.label(free)
    main = labels == (np.bincount(labels.ravel())[1:].argmax() + 1)
    main = ndimage.binary_erosion(main, iterations=MARGIN_CELLS)
    for mask in masks.values():
        main &= ~mask
    cells = np.argwhere(main)
    pairs = []
    for _ in range(n):
        (r1, c1), (r2, c2) = cells[rng.integers(len(cells), size=2)]
        pairs.append((tuple(grid.pixel_to_world(np.array([c1 + 0.5, r1 + 0.5]))),
                      tuple(grid.pixel_to_world(np.array([c2 + 0.5, r2 + 0.5])))))
    return pairs


def check_map(name: str, pairs: int, seed: int) -> dict:
    grid = igprm.load_map(bundled_map_path(name))
    regions = load_regions(bundled_regions_path(name), grid)
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    avoid_tests = avoid_ok = via_tests = via_ok = unconnected = 0
    failures = []
    for start, goal in endpoints(grid, regions.masks(grid), rng, pairs):
        base = igprm.plan_on_map(grid, start, goal, "take the shortest route", regions=regions, seed=seed)
        for region in regions_entered(base.path_world, grid, regions) if base.success else []:
            res = igprm.plan_on_map(grid, start, goal, f"stay out of the {region}", regions=regions, seed=seed)
            if (res.places or {}).get("mode") != "impassable":
                continue  # no detour: the planner fell back to a penalty
            avoid_tests += 1
            good = res.success and region not in regions_entered(res.path_world, grid, regions)
            avoid_ok += int(good)
            if not good:
                failures.append({"avoid": region, "start": start, "goal": goal, "message": res.message})
        region = regions.names[int(rng.integers(len(regions)))]
        if not base.success:
            unconnected += 1  # start and goal apart on the planner's working map: no test
            continue
        res = igprm.plan_on_map(grid, start, goal, f"go through the {region}", regions=regions, seed=seed)
        via_tests += 1
        good = res.success and region in regions_entered(res.path_world, grid, regions)
        via_ok += int(good)
        if not good:
            failures.append({"via": region, "start": start, "goal": goal, "message": res.message})
    return {"map": name, "pairs": pairs, "unconnected_pairs": unconnected, "avoid_tests": avoid_tests, "avoid_never_entered": avoid_ok,
            "via_tests": via_tests, "via_entered": via_ok, "seconds": round(time.perf_counter() - t0, 1),
            "failures": [{k: (list(map(float, v)) if isinstance(v, tuple) else v) for k, v in f.items()}
                         for f in failures]}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--maps", nargs="+", default=["willow-full", "avz5floor_plan", "avz"])
    parser.add_argument("--pairs", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    rows = [check_map(m, args.pairs, args.seed) for m in args.maps]
    for r in rows:
        print(f"{r['map']}: avoid {r['avoid_never_entered']}/{r['avoid_tests']} never entered, "
              f"via {r['via_entered']}/{r['via_tests']} entered, {r['unconnected_pairs']} of {r['pairs']} pairs "
              f"unconnected ({r['seconds']} s)")
    print(json.dumps({"maps": rows}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
