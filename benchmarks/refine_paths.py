"""Raw against refined roadmap paths on the test splits (oracle: IG-PRM on the expert cost).

For each test instance (one roadmap seed, ``child_seed(seed, i, 0)``, 300 nodes) the raw
roadmap path, the shortcut path and the shortcut + smoothed path
(:func:`igprm.planning.smoothing.refine_path`, ``smooth=False`` / ``True``) are scored as
``igprm evaluate`` scores (success, SPL) and measured (length px, cost under the edge rule,
waypoints, median clearance to obstacles along the path and the share of its length within
2 px of an obstacle, by arc length, refinement ms).

Usage::

    .venv/bin/python benchmarks/refine_paths.py --data runs/data2 --json
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from scipy import ndimage

from igprm.dataset import load_dataset
from igprm.envs.base import child_seed
from igprm.experiments.methods import Problem, score
from igprm.planning.result import PlanResult
from igprm.planning.roadmap import build_roadmap
from igprm.planning.smoothing import PathRefiner


def _samples(path: np.ndarray, spacing: float = 0.25) -> np.ndarray:
    """Points along ``path`` every ``spacing`` px (by arc length)."""
    return np.concatenate([a + np.linspace(0, 1, max(2, int(np.ceil(np.hypot(*(b - a)) / spacing))))[:, None] * (b - a)
                           for a, b in zip(path[:-1], path[1:])])


def _clearance(dist: np.ndarray, path: np.ndarray) -> float:
    """Median distance (px, cell-centre EDT) to the nearest obstacle along the path."""
    s = _samples(path)
    return float(np.median(dist[s[:, 1].astype(int), s[:, 0].astype(int)]))


def _close(dist: np.ndarray, path: np.ndarray, within: float = 2.0) -> float:
    """Share of the path's length in cells whose centre is within ``within`` px of an obstacle."""
    s = _samples(path)
    return float(np.mean(dist[s[:, 1].astype(int), s[:, 0].astype(int)] <= within))


def run(data: Path, envs: Sequence[str], nodes: int, seed: int, limit: int | None) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for env in envs:
        ds = load_dataset(data / env, "test")
        n = len(ds) if limit is None else min(limit, len(ds))
        acc: dict[str, dict[str, list[float]]] = {}
        for i in range(n):
            occ, cost = ds.occupancy[i], ds.expert_cost[i]
            problem = Problem(f"test-{i:04d}", occ, cost, ds.start[i], ds.goal[i], ds.gt_path[i])
            res = build_roadmap(occ, cost, nodes=nodes, seed=child_seed(seed, i, 0)).query(ds.start[i], ds.goal[i])
            if not res.success:
                continue
            refiner = PathRefiner(occ, cost)
            dist = ndimage.distance_transform_edt(~occ)
            for name, smooth in (("raw", None), ("shortcut", False), ("smoothed", True)):
                t = time.perf_counter()
                path = res.path if smooth is None else refiner.refine(res.path, smooth=smooth)
                ms = (time.perf_counter() - t) * 1e3
                row = score(problem, PlanResult(True, path, 0.0, 0.0, "igprm"))
                cell = acc.setdefault(name, {})
                for key, val in (("success", row["success"]), ("spl", row["spl"]), ("length", row["length"]),
                                 ("cost", refiner.cost_of(path)), ("points", len(path)),
                                 ("clearance", _clearance(dist, path)), ("close", _close(dist, path)),
                                 ("ms", ms)):
                    cell.setdefault(key, []).append(float(val))
        out[env] = {name: {k: (statistics.median(v) if k == "ms" else float(np.mean(v))) for k, v in cell.items()}
                    for name, cell in acc.items()}
        out[env]["queries"] = len(acc["raw"]["success"])
    return out


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--data", type=Path, default=Path("runs/data2"))
    p.add_argument("--envs", default="synthetic,indoor")
    p.add_argument("--nodes", type=int, default=300)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--limit", type=int, default=None)
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    res = run(args.data, [e for e in args.envs.split(",") if e], args.nodes, args.seed, args.limit)
    print("| env | path | success | SPL | length px | cost | waypoints | median clearance px | length within 2 px "
          "of a wall | ms |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for env, rows in res.items():
        for name in ("raw", "shortcut", "smoothed"):
            r = rows[name]
            print(f"| {env} | {name} | {r['success']:.3f} | {r['spl']:.3f} | {r['length']:.2f} | {r['cost']:.3f} | "
                  f"{r['points']:.1f} | {r['clearance']:.2f} | {r['close']:.3f} | {r['ms']:.2f} |")
    if args.json:
        print(json.dumps(res))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
