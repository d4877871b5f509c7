"""Which roadmap for IG-PRM: oracle success, SPL and time per node count on both environments.

For every variant (the paper's uniform PRM, IG-PRM without repair, IG-PRM with bridge-test
nodes, IG-PRM with the component repair, both) and node count it builds a roadmap on the
*expert* cost of every test instance (roadmap seeds ``child_seed(seed, i, j)`` for
``j < seeds``, as ``igprm evaluate`` draws them), queries the instance's start and goal and
scores it as ``igprm evaluate --methods oracle`` does (:func:`igprm.experiments.methods.score`:
success = no cell of expert cost >= 0.5 touched, SPL against the ground-truth path). The
variants run interleaved per query (a seeded random order each time), so machine load
falls on all of them alike. Times: medians of build + one query, wall clock and process CPU.

Usage::

    .venv/bin/python benchmarks/roadmap_choice.py --data runs/data2 --nodes 50,150,300 --json

Prints a markdown table and, last, one JSON line. Deterministic for a seed (the timings are not).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import time
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from tqdm import tqdm

from igprm.dataset import load_dataset
from igprm.envs.base import child_seed
from igprm.experiments.methods import Problem, score
from igprm.planning.roadmap import build_roadmap

#: (label, build_roadmap options, uses the expert cost).
VARIANTS: tuple[tuple[str, dict[str, Any], bool], ...] = (
    ("PRM (paper baseline, uniform)", {"policy": "prm", "repair": False}, False),
    ("IG-PRM, no repair (previous default)", {"repair": False}, True),
    ("IG-PRM + 10 % bridge-test nodes", {"repair": False, "bridge_fraction": 0.1}, True),
    ("IG-PRM + repair (default)", {"repair": True}, True),
    ("IG-PRM + repair + 10 % bridge-test nodes", {"repair": True, "bridge_fraction": 0.1}, True),
)


def run(data: Path, envs: Sequence[str], nodes: Sequence[int], seeds: int, seed: int,
        limit: int | None, variants: Sequence[int]) -> dict[str, Any]:
    """Every variant at every node count on every environment's test split."""
    rng = np.random.default_rng(seed)
    chosen = [VARIANTS[v] for v in variants]
    out: dict[str, Any] = {"nodes": list(nodes), "seeds": seeds, "seed": seed, "data": str(data),
                           "envs": list(envs), "variants": [v[0] for v in chosen],
                           "loadavg_before": os.getloadavg()[0], "results": {}}
    for env in envs:
        ds = load_dataset(data / env, "test")
        n = len(ds) if limit is None else min(limit, len(ds))
        acc: dict[tuple[int, int], dict[str, list[float]]] = {}
        for i in tqdm(range(n), desc=env, unit="instance"):
            tags = ds.tags[i] if ds.tags is not None else {}
            subset = str(tags.get("instruction_split", "all")) if isinstance(tags, dict) else "all"
            problem = Problem(f"test-{i:04d}", ds.occupancy[i], ds.expert_cost[i], ds.start[i], ds.goal[i],
                              ds.gt_path[i])
            for count in nodes:
                for j in range(seeds):
                    s = child_seed(seed, i, j)
                    for v in rng.permutation(len(chosen)):
                        label, opts, uses_cost = chosen[v]
                        t_wall, t_cpu = time.perf_counter(), time.process_time()
                        rm = build_roadmap(problem.occupancy, problem.expert_cost if uses_cost else None,
                                           nodes=count, seed=s, **opts)
                        res = rm.query(problem.start, problem.goal)
                        wall = (time.perf_counter() - t_wall) * 1e3
                        cpu = (time.process_time() - t_cpu) * 1e3
                        row = score(problem, res)
                        cell = acc.setdefault((int(v), count), {})
                        for key, val in (("success", row["success"]), ("found", row["found"]), ("spl", row["spl"]),
                                         ("wall_ms", wall), ("cpu_ms", cpu), (f"success_{subset}", row["success"])):
                            cell.setdefault(key, []).append(float(val))
        res_env = {}
        for (v, count), cell in sorted(acc.items()):
            summary = {k: (statistics.median(x) if k.endswith("_ms") else math.fsum(x) / len(x))
                       for k, x in cell.items()}
            res_env.setdefault(chosen[v][0], {})[str(count)] = summary
        out["results"][env] = res_env
    out["loadavg_after"] = os.getloadavg()[0]
    return out


def print_table(res: dict[str, Any]) -> None:
    for env in res["envs"]:
        sets = sorted({k[len("success_"):] for v in res["results"][env].values() for c in v.values()
                       for k in c if k.startswith("success_")})
        print(f"\n{env}")
        print("| variant | nodes | success | " + " | ".join(f"success {s}" for s in sets)
              + " | found | SPL | wall ms | CPU ms |")
        print("|---|---|---|" + "---|" * len(sets) + "---|---|---|---|")
        for label in res["variants"]:
            for count, c in res["results"][env][label].items():
                per_set = " | ".join(f"{c.get('success_' + s, float('nan')):.3f}" for s in sets)
                print(f"| {label} | {count} | {c['success']:.3f} | {per_set} | {c['found']:.3f} | "
                      f"{c['spl']:.3f} | {c['wall_ms']:.2f} | {c['cpu_ms']:.2f} |")
    print(f"load average {res['loadavg_before']:.2f} -> {res['loadavg_after']:.2f}")


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--data", type=Path, default=Path("runs/data2"),
                   help="folder holding one dataset folder per environment (default runs/data2)")
    p.add_argument("--envs", default="synthetic,indoor", help="environments (default synthetic,indoor)")
    p.add_argument("--nodes", default="50,150,300", help="node counts (default 50,150,300)")
    p.add_argument("--seeds", type=int, default=3, help="roadmap seeds per instance (default 3)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--limit", type=int, default=None, help="first N test instances only")
    p.add_argument("--variants", default=",".join(str(i) for i in range(len(VARIANTS))),
                   help="indices into VARIANTS (default all)")
    p.add_argument("--json", action="store_true", help="print the results as one JSON line at the end")
    args = p.parse_args(argv)
    res = run(args.data, [e.strip() for e in args.envs.split(",") if e.strip()],
              [int(x) for x in args.nodes.split(",") if x.strip()], args.seeds, args.seed, args.limit,
              [int(x) for x in args.variants.split(",") if x.strip()])
    print_table(res)
    if args.json:
        print(json.dumps(res, separators=(",", ":")))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
