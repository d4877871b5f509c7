"""Check that said clearances and place margins are honoured on real maps (issue 23's targets).

For each map (Willow at 0.05 m/px, avz, avz5floor_plan with their bundled regions files, and
the AWS bookstore with benchmarks/data/maps/aws-bookstore.regions.yaml), ``--pairs`` random
start/goal pairs of free cells of the largest free component, at least 0.1 m from walls:

* **clearance** (``--clearance`` metres, a Reading with ``clearance_m``): a route keeping it
  exists when the free space eroded by it (cells whose centre is at least that far from
  every obstacle cell's centre, 4-connected = 8-connected without corner cutting) joins the
  eroded cells nearest to start and to goal (nearest along the free cells: the 8-connected
  grid distance, so never through a wall). Then the path, sampled every quarter cell, must
  keep the clearance on >= 0.95 of the samples between its first and last sample outside
  the band (the stretches from a start or goal inside the band are exempt), and its length
  must be <= 1.1 x (start -> e_s over free cells + the 8-connected grid shortest path from
  e_s to e_g on the eroded free space + e_g -> goal over free cells), e_s and e_g those
  nearest eroded cells.
* **margin** (``--margin`` metres from a region, a Reading avoiding it with that margin): the
  region is the one nearest the straight start-goal line among those whose dilation leaves
  start and goal outside and joined (else the nearest with start and goal outside; pairs
  with none are redrawn): a route honouring it exists when the free space without the dilated region
  joins start and goal. Then the path's closest approach must be >= margin - one map cell,
  and its length <= 1.1 x the 8-connected grid shortest path on that free space.

Every plan uses one prepared map per (map, constraint) (the bundled building model, learned
cost, default options) and answers the pairs as queries. Reference paths: scipy's Dijkstra
on the original map's cells. Beside each tested pair the plain planner (the same model, no
constraint) is measured the same way against the grid shortest path on the free space
(``plain_ratio``), to tell what the roadmap and the learned cost add without any constraint.

Usage::

    .venv/bin/python benchmarks/constraints.py [--maps willow-full-0.05 avz avz5floor_plan aws-bookstore]
        [--pairs 20] [--clearance 0.4] [--margin 1.0] [--cost-source model|expert] [--seed 0]

Prints one line per map and check, and one JSON object as the last line. Deterministic for a seed.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
import zlib
from pathlib import Path

import numpy as np
from scipy import ndimage
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

import igprm
from igprm.costs.request import Request
from igprm.dropin import build_map_roadmap
from igprm.dropin.constraints import dilate_m, obstacle_distance_m, path_samples, region_distance_m
from igprm.mapio import bundled_map_path
from igprm.planning.raster import grid_edges
from igprm.reading.reader import Reading
from igprm.regions import bundled_regions_path, load_regions

HERE = Path(__file__).resolve().parent
EXTRA_MAPS = HERE / "data" / "maps"
MAPS = ("willow-full-0.05", "avz", "avz5floor_plan", "aws-bookstore")
KEEP_SHARE = 0.95
LENGTH_RATIO = 1.1


def map_files(name: str) -> tuple[Path, Path]:
    """(map YAML, regions file) of a bundled map or of one in benchmarks/data/maps."""
    extra = EXTRA_MAPS / f"{name}.yaml"
    if extra.is_file():
        return extra, EXTRA_MAPS / f"{name}.regions.yaml"
    return bundled_map_path(name), bundled_regions_path(name)


def grid_distances(free: np.ndarray, a: tuple[int, int]) -> np.ndarray:
    """float (H, W): 8-connected (no corner cutting) shortest path lengths in cells from cell
    ``a`` (row, col) over ``free``; inf where apart."""
    h, w = free.shape
    s, d, wt = grid_edges(free)
    graph = csr_matrix((wt, (s, d)), shape=(h * w, h * w))
    return dijkstra(graph, directed=False, indices=a[0] * w + a[1]).reshape(h, w)


def grid_distance(free: np.ndarray, a: tuple[int, int], b: tuple[int, int]) -> float:
    """:func:`grid_distances` from ``a`` to ``b``."""
    return float(grid_distances(free, a)[b])


def nearest_kept(free: np.ndarray, kept: np.ndarray, cell: tuple[int, int]) -> tuple[tuple[int, int] | None, float]:
    """(the kept cell nearest to ``cell`` along the free cells, its grid distance in cells)."""
    dist = np.where(kept, grid_distances(free, cell), np.inf)
    k = int(np.argmin(dist))
    if not np.isfinite(dist.flat[k]):
        return None, math.inf
    return (k // free.shape[1], k % free.shape[1]), float(dist.flat[k])


def world(grid: igprm.Grid, cell: np.ndarray) -> tuple[float, float]:
    return tuple(float(v) for v in grid.pixel_to_world(np.array([cell[1] + 0.5, cell[0] + 0.5])))


def draw_cells(grid: igprm.Grid, d: np.ndarray, rng: np.random.Generator, n: int,
               exclude: np.ndarray | None = None) -> np.ndarray:
    """``n`` pairs of cells (n, 2, 2) in the largest 4-connected free component, >= 0.1 m clear."""
    labels, _ = ndimage.label(grid.free)
    main = labels == (np.bincount(labels.ravel())[1:].argmax() + 1)
    ok = main & (d >= 0.1 - 1e-9)
    if exclude is not None:
        ok &= ~exclude
    cells = np.argwhere(ok)
    return cells[rng.integers(len(cells), size=(n, 2))]


def plain_ratio(plain, grid, s_cell, g_cell) -> float | None:
    """The plain planner's (no constraint) length over the grid shortest path on the free
    space, for the same pair: what the roadmap and the learned cost add without any
    constraint."""
    res = plain.query(world(grid, s_cell), world(grid, g_cell))
    if not res.success:
        return None
    ref = grid_distance(grid.free, tuple(s_cell), tuple(g_cell)) * grid.resolution
    return round(res.length_m / ref, 4) if ref > 0 else 1.0


def check_clearance(name: str, grid, regions, pairs, clearance: float, cost_source: str, seed: int,
                    plain) -> dict:
    d = obstacle_distance_m(grid.occupancy, grid.resolution)
    eroded = d >= clearance
    labels, _ = ndimage.label(eroded)
    text = f"keep {clearance:g} m from the walls"
    t = time.perf_counter()
    prepared = build_map_roadmap(grid, Request(text, Reading(text, clearance_m=clearance)), regions=regions,
                                 cost_source=cost_source, seed=seed)
    build_s = time.perf_counter() - t
    rows = []
    for s_cell, g_cell in pairs:
        e_s, to_s = nearest_kept(grid.free, eroded, tuple(s_cell))
        e_g, to_g = nearest_kept(grid.free, eroded, tuple(g_cell))
        keeps = bool(e_s is not None and e_g is not None and labels[e_s] == labels[e_g])
        t = time.perf_counter()
        res = prepared.query(world(grid, s_cell), world(grid, g_cell))
        row = {"start": world(grid, s_cell), "goal": world(grid, g_cell), "route_keeps": keeps,
               "success": bool(res.success), "ms": round((time.perf_counter() - t) * 1e3, 1)}
        if res.success:
            r, c = path_samples(res.path_pixels, grid.shape)
            ds = d[r, c]
            ok = np.flatnonzero(ds >= clearance)
            inner = ds[ok[0]:ok[-1] + 1] if len(ok) else ds
            row.update(kept_share=round(float((inner >= clearance).mean()), 4),
                       kept_m=res.clearance_kept_m, how=res.constraints["constraints"][0]["how"],
                       length_m=round(res.length_m, 3), noted=any("narrower" in n for n in res.notes))
            if keeps:
                ref = (to_s + grid_distance(eroded, e_s, e_g) + to_g) * grid.resolution
                row["reference_m"] = round(ref, 3)
                row["length_ratio"] = round(res.length_m / ref, 4) if ref > 0 else 1.0
                row["plain_ratio"] = plain_ratio(plain, grid, s_cell, g_cell)
        rows.append(row)
    tested = [r for r in rows if r["route_keeps"]]
    return {"map": name, "check": "clearance", **plain_counts(tested), "asked_m": clearance, "build_s": round(build_s, 2),
            "pairs": len(rows), "route_exists": len(tested),
            "found": sum(r["success"] for r in tested),
            "kept": sum(r.get("kept_share", 0) >= KEEP_SHARE for r in tested),
            "length_ok": sum(r.get("length_ratio", math.inf) <= LENGTH_RATIO for r in tested),
            "max_length_ratio": max((r.get("length_ratio", math.inf) for r in tested), default=None),
            "min_kept_share": min((r.get("kept_share", 0.0) for r in tested), default=None),
            "no_route_noted": sum(r.get("noted", False) for r in rows if not r["route_keeps"] and r["success"]),
            "no_route": len(rows) - len(tested), "rows": rows}


def plain_counts(tested: list[dict]) -> dict:
    ratios = [r["plain_ratio"] for r in tested if r.get("plain_ratio") is not None]
    return {"plain_length_ok": sum(v <= LENGTH_RATIO for v in ratios),
            "plain_max_length_ratio": max(ratios, default=None)}


def check_margin(name: str, grid, regions, rng, n: int, margin: float, cost_source: str, seed: int,
                 plain) -> dict:
    d = obstacle_distance_m(grid.occupancy, grid.resolution)
    masks = regions.masks(grid)
    grown = {k: dilate_m(m, margin, grid.resolution) for k, m in masks.items()}
    dist = {k: region_distance_m(m, grid.resolution) for k, m in masks.items()}
    labels = {k: ndimage.label(grid.free & ~m)[0] for k, m in grown.items()}

    def honourable(k: str, a: tuple[int, int], b: tuple[int, int]) -> bool:
        return bool(labels[k][a] and labels[k][a] == labels[k][b])

    prepared: dict[str, object] = {}
    rows = []
    build_s = 0.0
    for _ in range(n):
        while True:  # a pair outside the dilated region chosen: the one nearest the straight line
            s_cell, g_cell = draw_cells(grid, d, rng, 1)[0]
            a, b = tuple(s_cell), tuple(g_cell)
            line = np.linspace(s_cell, g_cell, 200).round().astype(int)
            order = sorted(masks, key=lambda k: float(dist[k][line[:, 0], line[:, 1]].min()))
            order = [k for k in order if not grown[k][a] and not grown[k][b]]
            if order:  # preferring one that some route keeps the margin from
                place = next((k for k in order if honourable(k, a, b)), order[0])
                break
        if place not in prepared:
            text = f"keep {margin:g} m away from the {place}"
            t = time.perf_counter()
            prepared[place] = build_map_roadmap(
                grid, Request(text, Reading(text, avoid=(place,), margins={place: margin})), regions=regions,
                cost_source=cost_source, seed=seed)
            build_s += time.perf_counter() - t
        free = grid.free & ~grown[place]
        keeps = honourable(place, a, b)
        t = time.perf_counter()
        res = prepared[place].query(world(grid, s_cell), world(grid, g_cell))
        row = {"place": place, "start": world(grid, s_cell), "goal": world(grid, g_cell), "route_keeps": keeps,
               "success": bool(res.success), "ms": round((time.perf_counter() - t) * 1e3, 1),
               "line_closest_m": round(float(dist[place][line[:, 0], line[:, 1]].min()), 3)}
        if res.success:
            row.update(closest_m=res.closest_m[place], mode=res.places["mode"], length_m=round(res.length_m, 3))
            if keeps:
                ref = grid_distance(free, tuple(s_cell), tuple(g_cell)) * grid.resolution
                row["reference_m"] = round(ref, 3)
                row["length_ratio"] = round(res.length_m / ref, 4) if ref > 0 else 1.0
                row["plain_ratio"] = plain_ratio(plain, grid, s_cell, g_cell)
        rows.append(row)
    tested = [r for r in rows if r["route_keeps"]]
    return {"map": name, "check": "margin", **plain_counts(tested), "asked_m": margin, "build_s": round(build_s, 2), "pairs": len(rows),
            "route_exists": len(tested), "found": sum(r["success"] for r in tested),
            "kept": sum(r.get("closest_m", -1) >= margin - grid.resolution - 1e-9 for r in tested),
            "length_ok": sum(r.get("length_ratio", math.inf) <= LENGTH_RATIO for r in tested),
            "max_length_ratio": max((r.get("length_ratio", math.inf) for r in tested), default=None),
            "min_closest_m": min((r.get("closest_m", -1) for r in tested), default=None),
            "passing_near": sum(r["line_closest_m"] < margin for r in tested),
            "no_route": len(rows) - len(tested), "rows": rows}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--maps", nargs="+", default=list(MAPS))
    parser.add_argument("--pairs", type=int, default=20)
    parser.add_argument("--clearance", type=float, default=0.4)
    parser.add_argument("--margin", type=float, default=1.0)
    parser.add_argument("--cost-source", choices=("model", "expert"), default="model")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    out = []
    t0 = time.perf_counter()
    for name in args.maps:
        map_path, regions_path = map_files(name)
        grid = igprm.load_map(map_path)
        regions = load_regions(regions_path, grid)
        rng = np.random.default_rng([args.seed, zlib.crc32(name.encode())])
        d = obstacle_distance_m(grid.occupancy, grid.resolution)
        pairs = draw_cells(grid, d, rng, args.pairs)
        plain = build_map_roadmap(grid, Request("go to the goal", Reading("go to the goal")), regions=regions,
                                  cost_source=args.cost_source, seed=args.seed)
        for row in (check_clearance(name, grid, regions, pairs, args.clearance, args.cost_source, args.seed, plain),
                    check_margin(name, grid, regions, rng, args.pairs, args.margin, args.cost_source, args.seed,
                                 plain)):
            out.append(row)
            extra = (f"min kept share {row['min_kept_share']}" if row["check"] == "clearance"
                     else f"min closest {row['min_closest_m']} m, {row['passing_near']} lines passing nearer")
            print(f"{name} {row['check']} {row['asked_m']:g} m: route exists {row['route_exists']}/{row['pairs']}, "
                  f"found {row['found']}, kept {row['kept']}, length <= {LENGTH_RATIO}x {row['length_ok']} "
                  f"(max {row['max_length_ratio']}; plain planner {row['plain_length_ok']}, max "
                  f"{row['plain_max_length_ratio']}), {extra}; build {row['build_s']} s", flush=True)
    print(json.dumps({"maps": out, "seconds": round(time.perf_counter() - t0, 1),
                      "load": [round(v, 2) for v in os.getloadavg()], "cost_source": args.cost_source}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
