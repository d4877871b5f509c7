"""``igprm bench planning``: roadmap speed and solved fraction on random wall maps.

* Main run: on ``maps`` wall maps (:mod:`igprm.bench.wallmaps`) with the "prefer wide"
  cost, ``repeats`` roadmap seeds each, it times build + one query of IG-PRM, PRM and OMPL's
  PRM (grown to the same number of milestones, then solved), and grid A* for reference,
  in a fresh random (seeded) order for every run, so that none of them systematically
  runs right after another. It reports wall-clock and process-CPU medians,
  solved fractions, the share of paths that keep out of the costly narrow gaps
  ("honoured") and the share of paths that pass the exact grid check.
* ``--variants``: the sampling/connection variants behind the defaults (solved fraction,
  honoured fraction and time on the exact and on blurred cost maps), and a sweep of the
  edge-cost ``floor``.
* ``--scaling``: build and query time against the number of nodes, optionally as a figure.

Every run is deterministic from ``--seed`` except OMPL's, whose generator is seeded once.
"""

from __future__ import annotations

import argparse
import logging
import math
import os
import statistics
import time
from dataclasses import dataclass
from typing import Any, Iterable, Sequence

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # the planners (scipy) load on first use, so `igprm --help` stays light
    from igprm.bench.wallmaps import WallMap

log = logging.getLogger(__name__)

#: Node counts of the scaling sweep.
SCALING_NODES: tuple[int, ...] = (50, 150, 300, 1000, 5000)
#: Edge-cost floors of the floor sweep.
FLOORS: tuple[float, ...] = (0.005, 0.01, 0.02, 0.05, 0.1, 0.2)
#: Gaussian blur (px) of the "prefer wide" cost standing in for a learned, smoother prediction.
BLURS: dict[str, float] = {"exact": 0.0, "blur 1 px": 1.0, "blur 2 px": 2.0}


def _label(text: str, options: dict[str, Any]) -> str:
    """``text``, marked "(default)" when ``options`` are the IG-PRM defaults."""
    from igprm.planning.roadmap import DEFAULT_K, DEFAULT_UNIFORM_FRACTION

    default = (options.get("policy", "igprm") == "igprm" and options.get("k") == DEFAULT_K
               and options.get("uniform_fraction") == DEFAULT_UNIFORM_FRACTION and "radius" not in options)
    return f"{text} (default)" if default else text


#: (label, build_roadmap options) of the sampling/connection variants; "prm*" is resolved
#: per map to the k-PRM* count or the PRM* radius.
_VARIANT_OPTIONS: tuple[tuple[str, dict[str, Any]], ...] = (
    ("PRM (uniform), k=12", {"policy": "prm", "k": 12}),
    ("PRM (uniform), k=20", {"policy": "prm", "k": 20}),
    ("inverse cost, k=12", {"uniform_fraction": 0.0, "k": 12}),
    ("inverse cost, k=20", {"uniform_fraction": 0.0, "k": 20}),
    ("inverse cost, PRM* radius", {"uniform_fraction": 0.0, "k": None, "radius": "prm*"}),
    ("uniform 0.3, k=12", {"uniform_fraction": 0.3, "k": 12}),
    ("uniform 0.3, k=15", {"uniform_fraction": 0.3, "k": 15}),
    ("uniform 0.3, k=20", {"uniform_fraction": 0.3, "k": 20}),
    ("uniform 0.3, k-PRM*", {"uniform_fraction": 0.3, "k": "prm*"}),
    ("uniform 0.5, k=20", {"uniform_fraction": 0.5, "k": 20}),
)


def variants() -> tuple[tuple[str, dict[str, Any]], ...]:
    """The sampling/connection variants as (label, options), defaults marked."""
    return tuple((_label(text, opts), opts) for text, opts in _VARIANT_OPTIONS)


@dataclass
class Run:
    """One timed plan: wall-clock and process-CPU ms, whether a path was found, whether it
    keeps out of the narrow gaps (exact cost < 0.5 along it), whether it passes the exact
    grid check, its length."""

    ms: float
    cpu_ms: float
    solved: bool
    honoured: bool
    valid: bool
    length: float = math.nan
    build_ms: float = math.nan
    query_ms: float = math.nan


class _Clock:
    """Wall-clock and process CPU time since creation, in ms (CPU time is what a shared
    machine's other jobs cannot inflate)."""

    def __init__(self) -> None:
        self.wall, self.cpu = time.perf_counter(), time.process_time()

    def stop(self) -> tuple[float, float]:
        return (time.perf_counter() - self.wall) * 1e3, (time.process_time() - self.cpu) * 1e3


def blurred_cost(cost: np.ndarray, sigma: float) -> np.ndarray:
    """The cost map smoothed by a Gaussian of ``sigma`` px, float32 in [0, 1] (0: unchanged)."""
    if sigma <= 0:
        return cost
    from scipy import ndimage

    return np.clip(ndimage.gaussian_filter(cost.astype(np.float64), sigma, mode="nearest"), 0, 1).astype(np.float32)


def honours(cost: np.ndarray, path: np.ndarray, spacing: float = 0.05) -> bool:
    """Whether a path (N, 2) keeps to cells with cost < 0.5, sampled every ``spacing`` px."""
    h, w = cost.shape
    pts = [path[:1]]
    for a, b in zip(path[:-1], path[1:]):
        n = max(2, int(math.ceil(float(np.hypot(*(b - a))) / spacing)) + 1)
        pts.append(a + np.linspace(0.0, 1.0, n)[:, None] * (b - a))
    p = np.concatenate(pts)
    cols = np.clip(np.floor(p[:, 0]).astype(int), 0, w - 1)
    rows = np.clip(np.floor(p[:, 1]).astype(int), 0, h - 1)
    return bool(cost[rows, cols].max() < 0.5)


def _median(values: Iterable[float]) -> float | None:
    vals = [v for v in values if v is not None and np.isfinite(v)]
    return float(statistics.median(vals)) if vals else None


def _resolve(options: dict[str, Any], m: WallMap, nodes: int) -> dict[str, Any]:
    from igprm.planning.roadmap import prm_star_k, prm_star_radius

    opts = dict(options)
    if opts.get("k") == "prm*":
        opts["k"] = prm_star_k(nodes)
    if opts.get("radius") == "prm*":
        opts["radius"] = prm_star_radius(nodes, float((~m.occupancy).sum()))
    return opts


def run_ours(m: WallMap, policy: str, nodes: int, seed: int, cost: np.ndarray | None = None,
             **options: Any) -> Run:
    """Time build_roadmap + one query on a wall map (``cost`` defaults to the map's own)."""
    from igprm.planning.collision import path_free
    from igprm.planning.roadmap import build_roadmap

    plan_cost = (m.cost if cost is None else cost) if policy == "igprm" else None
    clock = _Clock()
    roadmap = build_roadmap(m.occupancy, plan_cost, nodes=nodes, policy=policy, seed=seed, **options)
    result = roadmap.query(m.start, m.goal)
    ms, cpu = clock.stop()
    if not result.success:
        return Run(ms, cpu, False, False, False, build_ms=roadmap.build_ms, query_ms=result.timings["query_ms"])
    return Run(ms, cpu, True, honours(m.cost, result.path), path_free(m.occupancy, result.path), result.length,
               roadmap.build_ms, result.timings["query_ms"])


def run_astar(m: WallMap) -> Run:
    """Time grid A* on a wall map with its own cost."""
    from igprm.planning.astar import astar
    from igprm.planning.collision import path_free

    clock = _Clock()
    result = astar(m.occupancy, m.cost, m.start, m.goal)
    ms, cpu = clock.stop()
    if not result.success:
        return Run(ms, cpu, False, False, False)
    return Run(ms, cpu, True, honours(m.cost, result.path), path_free(m.occupancy, result.path), result.length)


class OmplPRM:
    """OMPL's geometric PRM on a grid map: RealVectorStateSpace(2) over the map, a Python
    validity checker reading the same occupancy, motions checked every ``resolution`` px."""

    _seeded = False

    def __init__(self, seed: int = 0, resolution: float = 0.5, time_limit: float = 1.0) -> None:
        from ompl import base as ob, geometric as og, util as ou  # optional dependency

        self.ob, self.og = ob, og
        ou.setLogLevel(ou.LOG_WARN)
        if not OmplPRM._seeded:  # OMPL's RNG can be seeded once, before its first use
            ou.RNG.setSeed(int(seed) + 1)
            OmplPRM._seeded = True
        self.resolution = resolution
        self.time_limit = time_limit

    def run(self, m: WallMap, nodes: int) -> Run:
        """Grow a PRM to ``nodes`` milestones, then solve (until solved or ``time_limit`` s)."""
        from igprm.integrations.ompl import map_state_space
        from igprm.planning.collision import path_free

        ob, og = self.ob, self.og
        clock = _Clock()
        h, w = m.occupancy.shape
        free = (~m.occupancy).tolist()

        def valid(state: Any) -> bool:
            x, y = state[0], state[1]
            return 0.0 <= x < w and 0.0 <= y < h and free[int(y)][int(x)]

        space = map_state_space(ob, w, h)
        si = ob.SpaceInformation(space)
        si.setStateValidityChecker(valid)
        si.setStateValidityCheckingResolution(self.resolution / space.getMaximumExtent())
        si.setup()
        start, goal = space.allocState(), space.allocState()
        start[0], start[1] = m.start
        goal[0], goal[1] = m.goal
        pdef = ob.ProblemDefinition(si)  # growRoadmap without a problem definition segfaults
        pdef.setStartAndGoalStates(start, goal)
        planner = og.PRM(si)
        planner.setProblemDefinition(pdef)
        planner.setup()
        planner.growRoadmapPtc(ob.PlannerTerminationCondition(lambda: planner.milestoneCount() >= nodes))
        planner.solve(ob.timedPlannerTerminationCondition(self.time_limit))
        solved = bool(pdef.hasExactSolution())
        path = None
        if solved:
            states = pdef.getSolutionPath().getStates()
            path = np.array([[s[0], s[1]] for s in states], dtype=np.float64)
        ms, cpu = clock.stop()
        if path is None:
            return Run(ms, cpu, False, False, False)
        seg = np.diff(path, axis=0)
        return Run(ms, cpu, True, honours(m.cost, path), path_free(m.occupancy, path),
                   float(np.hypot(seg[:, 0], seg[:, 1]).sum()))


def make_ompl(seed: int = 0, resolution: float = 0.5) -> OmplPRM | None:
    """An :class:`OmplPRM`, or None (with a log message) when OMPL is not installed."""
    try:
        return OmplPRM(seed, resolution)
    except ImportError as exc:
        log.warning("OMPL is not importable (%s); skipping it", exc)
        return None


def _summary(runs: Sequence[Run]) -> dict[str, float | None]:
    n = len(runs)
    solved = [r for r in runs if r.solved]
    return {
        "ms": _median(r.ms for r in runs),
        "cpu_ms": _median(r.cpu_ms for r in runs),
        "build_ms": _median(r.build_ms for r in runs),
        "query_ms": _median(r.query_ms for r in runs),
        "solved": len(solved) / n if n else None,
        "honoured": sum(r.honoured for r in runs) / n if n else None,
        "valid": sum(r.valid for r in solved) / len(solved) if solved else None,
        "length": _median(r.length for r in solved),
    }


def run_planning_benchmark(maps: int = 20, repeats: int = 3, nodes: int = 300, seed: int = 0,
                           use_ompl: bool = True, progress: bool = True,
                           ompl_resolution: float = 0.5) -> dict[str, Any]:
    """IG-PRM vs PRM vs OMPL PRM: build + one query at ``nodes`` nodes on ``maps`` wall maps
    (and grid A* on the same maps for reference).

    Returns medians in ms (``igprm_ms``, ``prm_ms``, ``astar_ms``, ``ompl_ms`` or None), ratios,
    solved / honoured fractions over maps x repeats, OMPL's exact-check pass rate and the
    1-minute load average before and after (the machine may be shared).
    """
    from tqdm import tqdm
    
    from igprm.bench.wallmaps import wall_maps
    from igprm.planning.roadmap import DEFAULT_K, DEFAULT_UNIFORM_FRACTION

    load_before = os.getloadavg()[0]
    instances = wall_maps(maps, seed)
    ompl = make_ompl(seed, ompl_resolution) if use_ompl else None
    names = ["igprm", "prm", "astar"] + (["ompl"] if ompl is not None else [])
    runs: dict[str, list[Run]] = {name: [] for name in names}

    def one(name: str, m: WallMap, rep: int) -> Run:
        if name == "ompl":
            assert ompl is not None
            return ompl.run(m, nodes)
        if name == "astar":
            return run_astar(m)
        return run_ours(m, name, nodes, seed + rep)

    for name in names:  # warm-up (imports, first calls), not timed
        one(name, instances[0], 0)
    order_rng = np.random.default_rng(seed)  # a fresh planner order for every run
    for m in tqdm(instances, desc="planning bench", unit="map", disable=not progress):
        for rep in range(repeats):
            for i in order_rng.permutation(len(names)):
                runs[names[i]].append(one(names[i], m, rep))
    summ = {name: _summary(r) for name, r in runs.items()}
    out: dict[str, Any] = {"nodes": nodes, "maps": maps, "repeats": repeats, "seed": seed,
                           "k": DEFAULT_K, "uniform_fraction": DEFAULT_UNIFORM_FRACTION,
                           "ompl_resolution_px": ompl_resolution if ompl is not None else None,
                           "loadavg_before": load_before, "loadavg_after": os.getloadavg()[0]}
    for name in ("igprm", "prm", "astar", "ompl"):
        s = summ.get(name, {})
        out[f"{name}_ms"] = s.get("ms")
        out[f"{name}_cpu_ms"] = s.get("cpu_ms")
        out[f"{name}_solved"] = s.get("solved")
        out[f"{name}_honoured"] = s.get("honoured")
        out[f"{name}_valid"] = s.get("valid")
        out[f"{name}_length"] = s.get("length")
    for name in ("igprm", "prm"):
        out[f"{name}_build_ms"] = summ[name]["build_ms"]
        out[f"{name}_query_ms"] = summ[name]["query_ms"]
    ig, om = out["igprm_ms"], out["ompl_ms"]
    out["ratio_ompl_over_igprm"] = om / ig if om is not None and ig else None
    ig, om = out["igprm_cpu_ms"], out["ompl_cpu_ms"]
    out["cpu_ratio_ompl_over_igprm"] = om / ig if om is not None and ig else None
    return out


def run_variant_benchmark(maps: int = 20, repeats: int = 3, nodes: int = 300, seed: int = 0,
                          progress: bool = True) -> dict[str, list[dict[str, Any]]]:
    """The sampling/connection variants on exact and blurred costs, and the floor sweep."""
    from tqdm import tqdm
    
    from igprm.bench.wallmaps import wall_maps

    instances = wall_maps(maps, seed)
    jobs = [(label, opts, blur) for blur in BLURS for label, opts in variants()]
    rows = []
    for label, opts, blur in tqdm(jobs, desc="variants", disable=not progress):
        runs = []
        for m in instances:
            cost = blurred_cost(m.cost, BLURS[blur])
            kw = _resolve(opts, m, nodes)
            policy = kw.pop("policy", "igprm")
            runs += [run_ours(m, policy, nodes, seed + rep, cost, **kw) for rep in range(repeats)]
        s = _summary(runs)
        rows.append({"variant": label, "cost": blur, "solved": s["solved"], "honoured": s["honoured"],
                     "ms": s["ms"], "cpu_ms": s["cpu_ms"]})
    floors = []
    for floor in tqdm(FLOORS, desc="floors", disable=not progress):
        runs = [run_ours(m, "igprm", nodes, seed + rep, floor=floor) for m in instances for rep in range(repeats)]
        s = _summary(runs)
        floors.append({"floor": floor, "solved": s["solved"], "honoured": s["honoured"], "length": s["length"]})
    return {"variants": rows, "floors": floors}


def run_scaling_benchmark(node_counts: Sequence[int] = SCALING_NODES, maps: int = 20, repeats: int = 3,
                          seed: int = 0, progress: bool = True) -> list[dict[str, Any]]:
    """Median build and query ms of IG-PRM and PRM against the number of nodes."""
    from tqdm import tqdm
    
    from igprm.bench.wallmaps import wall_maps

    instances = wall_maps(maps, seed)
    rows = []
    for n in tqdm(node_counts, desc="scaling", disable=not progress):
        row: dict[str, Any] = {"nodes": int(n)}
        for policy in ("igprm", "prm"):
            runs = [run_ours(m, policy, int(n), seed + rep) for m in instances for rep in range(repeats)]
            s = _summary(runs)
            row[f"{policy}_build_ms"] = s["build_ms"]
            row[f"{policy}_query_ms"] = s["query_ms"]
            row[f"{policy}_cpu_ms"] = s["cpu_ms"]
            row[f"{policy}_solved"] = s["solved"]
        row["igprm_us_per_nlogn"] = 1e3 * row["igprm_build_ms"] / (n * math.log(n))
        rows.append(row)
    return rows


def plot_scaling(rows: Sequence[dict[str, Any]], path: str) -> None:
    """Log-log figure of build time against nodes, with a c N log N curve through N = 300."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = np.array([r["nodes"] for r in rows], dtype=float)
    fig, ax = plt.subplots(figsize=(5, 3.6), dpi=120)
    for policy, style in (("igprm", "o-"), ("prm", "s--")):
        ax.plot(n, [r[f"{policy}_build_ms"] for r in rows], style, label=f"{policy} build")
    ax.plot(n, [r["igprm_query_ms"] for r in rows], "^:", label="igprm query")
    ax.plot(n, [r["igprm_cpu_ms"] for r in rows], "d-.", label="igprm build+query, CPU")
    ref = n[np.argmin(np.abs(n - 300))]
    c = rows[int(np.argmin(np.abs(n - 300)))]["igprm_build_ms"] / (ref * math.log(ref))
    grid = np.geomspace(n.min(), n.max(), 50)
    ax.plot(grid, c * grid * np.log(grid), color="grey", lw=1, label="c N log N")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("roadmap nodes N")
    ax.set_ylabel("median time (ms)")
    ax.set_title("Roadmap build time, 64x64 wall maps")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


# ----------------------------------------------------------------------------- CLI
def _fmt(v: Any, spec: str = ".2f") -> str:
    return "-" if v is None else format(v, spec)


def _print_main(res: dict[str, Any]) -> None:
    print(f"planning: build + one query, {res['nodes']} nodes, {res['maps']} wall maps x {res['repeats']} repeats")
    print("| planner | median wall ms | median CPU ms | solved | honoured | exact-check valid |")
    print("|---|---|---|---|---|---|")
    for name in ("igprm", "prm", "astar", "ompl"):
        print(f"| {name} | {_fmt(res[f'{name}_ms'])} | {_fmt(res[f'{name}_cpu_ms'])} | {_fmt(res[f'{name}_solved'])} | "
              f"{_fmt(res[f'{name}_honoured'])} | {_fmt(res[f'{name}_valid'])} |")
    print(f"ompl / igprm: {_fmt(res['ratio_ompl_over_igprm'], '.1f')}x wall, "
          f"{_fmt(res['cpu_ratio_ompl_over_igprm'], '.1f')}x CPU; "
          f"load average {res['loadavg_before']:.2f} -> {res['loadavg_after']:.2f}")


def _print_variants(var: dict[str, list[dict[str, Any]]]) -> None:
    print("| variant | cost | solved | honoured | median wall ms | median CPU ms |")
    print("|---|---|---|---|---|---|")
    for r in var["variants"]:
        print(f"| {r['variant']} | {r['cost']} | {_fmt(r['solved'])} | {_fmt(r['honoured'])} | {_fmt(r['ms'])} "
              f"| {_fmt(r['cpu_ms'])} |")
    print("| floor | solved | honoured | median length px |")
    print("|---|---|---|---|")
    for r in var["floors"]:
        print(f"| {r['floor']} | {_fmt(r['solved'])} | {_fmt(r['honoured'])} | {_fmt(r['length'], '.1f')} |")


def _print_scaling(rows: Sequence[dict[str, Any]]) -> None:
    print("| nodes | igprm build ms | igprm query ms | igprm build+query CPU ms | prm build ms | igprm solved "
          "| build us / (N ln N) |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['nodes']} | {_fmt(r['igprm_build_ms'])} | {_fmt(r['igprm_query_ms'])} | "
              f"{_fmt(r['igprm_cpu_ms'])} | {_fmt(r['prm_build_ms'])} | {_fmt(r['igprm_solved'])} | "
              f"{_fmt(r['igprm_us_per_nlogn'], '.3f')} |")


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register ``igprm bench planning``."""
    from igprm.support import parse_int_list

    p = subparsers.add_parser("planning", help="roadmap build + query speed vs PRM and OMPL on wall maps")
    p.add_argument("--maps", type=int, default=20, help="number of random wall maps (default 20)")
    p.add_argument("--repeats", type=int, default=3, help="roadmap seeds per map (default 3)")
    p.add_argument("--nodes", type=int, default=300, help="roadmap nodes (default 300)")
    p.add_argument("--seed", type=int, default=0, help="seed of the maps and roadmaps (default 0)")
    p.add_argument("--no-ompl", action="store_true", help="skip OMPL's PRM")
    p.add_argument("--ompl-resolution", type=float, default=0.5,
                   help="OMPL motion-check spacing in px (default 0.5)")
    p.add_argument("--variants", action="store_true", help="also run the sampling variants and floor sweep")
    p.add_argument("--scaling", action="store_true", help="also run the build-time scaling sweep")
    p.add_argument("--scaling-nodes", type=parse_int_list, default=list(SCALING_NODES),
                   help="node counts of the sweep (default 50,150,300,1000,5000)")
    p.add_argument("--figure", help="write the scaling figure to this PNG (with --scaling)")
    p.add_argument("--json", action="store_true", help="print the results as one JSON line at the end")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from igprm.support import print_json_line
    from igprm.errors import ParameterError

    if args.maps < 1 or args.repeats < 1 or args.nodes < 2 or not args.ompl_resolution > 0:
        raise ParameterError("--maps and --repeats must be >= 1, --nodes >= 2, --ompl-resolution > 0")
    res = run_planning_benchmark(args.maps, args.repeats, args.nodes, args.seed, use_ompl=not args.no_ompl,
                                 ompl_resolution=args.ompl_resolution)
    _print_main(res)
    if args.variants:
        var = run_variant_benchmark(args.maps, args.repeats, args.nodes, args.seed)
        _print_variants(var)
        res.update(var)
    if args.scaling:
        rows = run_scaling_benchmark(args.scaling_nodes, args.maps, args.repeats, args.seed)
        _print_scaling(rows)
        res["scaling"] = rows
        if args.figure:
            plot_scaling(rows, args.figure)
            print(f"figure: {args.figure}")
    if args.json:
        print_json_line(res)
    return 0
