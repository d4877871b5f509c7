"""The evaluated methods and the metrics of one planning query (numpy/scipy only, so that
parallel workers never import torch).

Methods (all with the planners' default settings):

* ``igprm``: IG-PRM roadmap (cost-biased nodes, cost-weighted edges) on the *predicted* cost;
* ``prm``: the paper's baseline, uniform nodes and length-only edges (no cost, no instruction);
* ``oracle``: IG-PRM on the *expert* cost map, the upper bound of what a perfect cost model
  gives the roadmap;
* ``astar``: 8-connected grid A* on the predicted cost (deterministic; no nodes, no seeds:
  its sweep key is ``"grid"``).

Metrics of one query, with ``l`` the ground-truth path's length:

* ``found``: the planner returned a path; ``success``: ``metrics.path_success(path, occupancy,
  expert_cost, 0.5)``; ``spl``: ``S * l / max(p, l)``;
* ``dtw`` (px, paths resampled every px) and ``ndtw`` (``d_th`` = 3 px) against the ground
  truth, for every found path whether successful or not; without a path ``dtw`` is missing
  (None) and ``ndtw`` is 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from igprm.errors import ParameterError
from igprm.metrics import DTW_SPACING, SUCCESS_THRESHOLD, dtw, ndtw, path_length, path_success, spl_terms
from igprm.planning.result import PlanResult

METHODS: tuple[str, ...] = ("igprm", "prm", "oracle", "astar")
#: Methods that read the predicted cost map (and so depend on the model and the instruction).
USES_MODEL = frozenset({"igprm", "astar"})
#: Sweep key of methods without a node count.
GRID = "grid"
#: nDTW distance threshold in px.
NDTW_THRESHOLD = 3.0
#: Bump when the scoring rules change: cached rows of an older version are recomputed.
SCORING_VERSION = 1


def check_methods(methods: Sequence[str]) -> tuple[str, ...]:
    """The methods, de-duplicated in the given order; :class:`ParameterError` for an unknown one."""
    if isinstance(methods, str):
        methods = [m.strip() for m in methods.split(",") if m.strip()]
    out = tuple(dict.fromkeys(methods))
    if not out:
        raise ParameterError("no methods given; expected some of " + ", ".join(METHODS))
    unknown = [m for m in out if m not in METHODS]
    if unknown:
        raise ParameterError(f"unknown method(s) {', '.join(map(repr, unknown))}; expected some of {', '.join(METHODS)}")
    return out


def sweep_keys(method: str, nodes: Sequence[int]) -> list[int | str]:
    """The node counts a method is run at: ``nodes`` for roadmaps, ``["grid"]`` for A*."""
    return [GRID] if method == "astar" else list(nodes)


def planner_settings() -> dict[str, Any]:
    """The planners' default settings and the scoring constants (part of every row's fingerprint)."""
    from igprm.planning import edgecost, repair, roadmap, sampling

    return {"k": roadmap.DEFAULT_K, "radius": roadmap.DEFAULT_RADIUS,
            "uniform_fraction": roadmap.DEFAULT_UNIFORM_FRACTION, "floor": edgecost.DEFAULT_FLOOR,
            "step": edgecost.DEFAULT_STEP, "eps": sampling.DEFAULT_EPS, "dtw_spacing": DTW_SPACING,
            "ndtw_threshold": NDTW_THRESHOLD, "success_threshold": SUCCESS_THRESHOLD,
            "scoring_version": SCORING_VERSION, "edge_rule": edgecost.EDGE_RULE,
            "sampling_rule": sampling.SAMPLING_RULE, "repair": roadmap.DEFAULT_REPAIR,
            "repair_rule": repair.REPAIR_RULE if roadmap.DEFAULT_REPAIR else None,
            "repair_share": roadmap.REPAIR_SHARE, "repair_levels": list(roadmap.REPAIR_LEVELS)}


@dataclass(frozen=True)
class Problem:
    """What a worker needs to run every method on one instance.

    Attributes:
        key: instance identifier (e.g. ``"test-0007"``).
        occupancy: bool (H, W), True = obstacle.
        expert_cost: float32 (H, W) in [0, 1], the ground-truth cost.
        start, goal: float (2,) pixel points (x, y).
        gt_path: float (N, 2) ground-truth path.
        predicted: float32 (H, W) predicted cost, or None when no method needs it.
    """

    key: str
    occupancy: np.ndarray
    expert_cost: np.ndarray
    start: np.ndarray
    goal: np.ndarray
    gt_path: np.ndarray
    predicted: np.ndarray | None = None


@dataclass(frozen=True)
class Task:
    """One query: ``method`` at ``nodes`` (an int, or "grid" for A*) with roadmap ``seed``;
    ``seed_index`` numbers the seeds 0..K-1."""

    method: str
    nodes: int | str
    seed_index: int
    seed: int


def plan_once(problem: Problem, task: Task) -> PlanResult:
    """Run one method on one problem."""
    from igprm.planning.astar import astar
    from igprm.planning.roadmap import build_roadmap

    if task.method in USES_MODEL and problem.predicted is None:
        raise ParameterError(f"method {task.method!r} needs the predicted cost of instance {problem.key}")
    if task.method == "astar":
        return astar(problem.occupancy, problem.predicted, problem.start, problem.goal)
    if task.method not in METHODS:
        raise ParameterError(f"unknown method {task.method!r}")
    cost = {"igprm": problem.predicted, "oracle": problem.expert_cost, "prm": None}[task.method]
    policy = "prm" if task.method == "prm" else "igprm"
    roadmap = build_roadmap(problem.occupancy, cost, nodes=int(task.nodes), policy=policy, seed=task.seed)
    return roadmap.query(problem.start, problem.goal)


def score(problem: Problem, result: PlanResult) -> dict[str, Any]:
    """The metrics of one plan (see the module docstring); lengths in px, times in ms."""
    ref = path_length(problem.gt_path)
    found = bool(result.success) and len(result.path) > 0
    success = found and path_success(result.path, problem.occupancy, problem.expert_cost, SUCCESS_THRESHOLD)
    length = path_length(result.path) if found else None
    term = float(spl_terms([success], [ref], [length if found else np.inf])[0])
    build = float(result.timings.get("build_ms", 0.0))
    query = float(result.timings.get("query_ms", 0.0))
    return {
        "found": found, "success": bool(success), "spl": term,
        "dtw": dtw(result.path, problem.gt_path) if found else None,
        "ndtw": ndtw(result.path, problem.gt_path, d_th=NDTW_THRESHOLD) if found else 0.0,
        "length": length, "ref_length": ref,
        "roadmap_nodes": int(result.nodes), "roadmap_edges": int(result.edges),
        "build_ms": build, "query_ms": query, "plan_ms": build + query,
    }


def run_problem(problem: Problem, tasks: Sequence[Task]) -> list[dict[str, Any]]:
    """Run and score every task of one problem; one dict per task (task fields + metrics).

    The result depends only on the arguments, so running problems in any order, in any
    process, gives the same rows.
    """
    rows = []
    for task in tasks:
        metrics = score(problem, plan_once(problem, task))
        rows.append({"method": task.method, "nodes": task.nodes, "seed_index": task.seed_index,
                     "seed": task.seed, **metrics})
    return rows
