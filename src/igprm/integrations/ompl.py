"""igprm cost maps inside OMPL (the Open Motion Planning Library, ``pip install ompl``).

States are OMPL ``RealVectorStateSpace(2)`` states holding planner points (x, y) in pixel
units, bounds ``[0, W] x [0, H]``; validity and motions follow igprm's exact closed-cell
collision rule (:mod:`igprm.planning.collision`).

* :class:`CostMapObjective` (a Python ``ob.OptimizationObjective``): the state-cost integral
  over the cost map, ``stateCost(s) = floor + c(s)`` and ``motionCost(a, b)`` = igprm's
  IG-PRM edge weight, the cost integral over the cells the motion passes with each cell
  charged for at least ``step`` px (:func:`igprm.planning.edgecost.segment_weight`), so OMPL
  planners minimise the same path cost as IG-PRM.
* :class:`CostBiasedSampler` (a Python ``ob.ValidStateSampler``): free cells drawn with
  probability ``∝ 1 / (c + eps)`` (IG-PRM's rule, :func:`igprm.planning.sampling.inverse_cost_weights`),
  a ``uniform_fraction`` share drawn uniformly, plus a uniform sub-pixel offset.
* :class:`ExactMotionValidator` (a Python ``ob.MotionValidator``): igprm's exact segment test.
* :func:`make_space_information`, :func:`set_cost_biased_sampler`, :func:`plan_with_ompl`.

What the OMPL 2.0.1 nanobind bindings allow (measured, see docs/ompl.md): Python
subclasses of OptimizationObjective, ValidStateSampler and MotionValidator work, but
``solve()`` holds the GIL while PRM/PRM* search for a solution in a second C++ thread; a
Python objective then deadlocks ``PRM.solve``. :func:`plan_with_ompl` therefore grows the
PRM* roadmap with OMPL in the calling thread (``growRoadmapPtc``: OMPL's sampling loop and
k-PRM* connection rule with this module's sampler, validator and objective) and answers the
query with igprm's :meth:`~igprm.planning.roadmap.Roadmap.query` (start and goal joined by
the same k-PRM* rule, then Dijkstra; A* in OMPL finds the same optimum). RRT* is
single-threaded and runs ``solve`` with the Python objective as is. Do not pass
:class:`CostMapObjective` to ``PRM.solve`` / ``PRMstar.solve`` yourself.

OMPL's random seed is global: :func:`plan_with_ompl` sets it (``seed + 1``, OMPL ignores 0)
before it creates anything random, so a call with ``max_iterations`` and the same seed gives
the same path; runs cut short by ``time_limit`` depend on the machine's speed.
"""

from __future__ import annotations

import functools
import logging
import math
import time
from types import SimpleNamespace
from typing import Any

import numpy as np

from igprm.costmap import check_cost_map
from igprm.errors import MapError, ParameterError
from igprm.planning.collision import CollisionMaps, as_occupancy, check_point, collision_maps, segments_free_fast
from igprm.planning.edgecost import DEFAULT_FLOOR, DEFAULT_STEP, check_floor_step, edge_weights, segment_weight
from igprm.planning.result import PlanResult
from igprm.planning.roadmap import DEFAULT_UNIFORM_FRACTION, Roadmap, prm_star_k
from igprm.planning.sampling import DEFAULT_EPS, inverse_cost_weights

log = logging.getLogger(__name__)

#: Planner names :func:`plan_with_ompl` accepts.
PLANNERS: tuple[str, ...] = ("prmstar", "rrtstar")
INSTALL_HINT = "ompl is not installed: pip install 'igprm[ompl]'"
#: Classes built on first use (they subclass OMPL types, so they need ompl imported).
_LAZY_CLASSES = ("CostMapObjective", "CostBiasedSampler", "ExactMotionValidator")
#: Points the sampler draws at a time.
_SAMPLE_BLOCK = 256


# ------------------------------------------------------------------- grid helpers
def _inside(shape: tuple[int, int], x: float, y: float) -> bool:
    return 0.0 <= x < shape[1] and 0.0 <= y < shape[0]


def _point_free(maps: CollisionMaps, x: float, y: float) -> bool:
    """igprm's closed-cell rule for one point (x, y) in px."""
    if not (math.isfinite(x) and math.isfinite(y) and _inside(maps.shape, x, y)):
        return False
    if maps.clearance[int(y), int(x)] > 0.0:  # the whole cell square is away from obstacles
        return True
    p = np.array([[x, y]])
    return bool(segments_free_fast(maps, p, p)[0])


def _segment_free(maps: CollisionMaps, x0: float, y0: float, x1: float, y1: float) -> bool:
    """igprm's exact test of the closed segment (x0, y0) -> (x1, y1) in px."""
    if not (math.isfinite(x0) and math.isfinite(y0) and math.isfinite(x1) and math.isfinite(y1)):
        return False
    if not (_inside(maps.shape, x0, y0) and _inside(maps.shape, x1, y1)):
        return False
    clr = maps.clearance
    if math.hypot(x1 - x0, y1 - y0) < clr[int(y0), int(x0)] + clr[int(y1), int(x1)]:
        return True  # every point is within an end cell's clearance of that end
    return bool(segments_free_fast(maps, np.array([[x0, y0]]), np.array([[x1, y1]]))[0])


def _check_seed(seed: Any) -> int:
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError(f"seed must be an integer >= 0, got {seed!r}")
    if seed >= 2**32 - 1:
        raise ParameterError(f"seed must be below 2**32 - 1 (OMPL's seed is 32-bit), got {seed}")
    return int(seed)


def _check_fraction(name: str, value: Any) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.number)) \
            or not 0.0 <= float(value) <= 1.0:
        raise ParameterError(f"{name} must lie in [0, 1], got {value!r}")
    return float(value)


def _check_eps(eps: Any) -> float:
    if isinstance(eps, (bool, np.bool_)) or not isinstance(eps, (int, float, np.number)) \
            or not (math.isfinite(eps) and eps > 0):
        raise ParameterError(f"eps must be a positive number, got {eps!r}")
    return float(eps)


def _space_shape(si: Any) -> tuple[int, int]:
    """(H, W) from the bounds of a 2-D RealVectorStateSpace built by make_space_information."""
    bounds = si.getStateSpace().getBounds()
    low, high = list(bounds.low), list(bounds.high)
    if len(low) != 2 or low != [0.0, 0.0] or any(h <= 0 or h != int(h) for h in high):
        raise ParameterError(f"the state space must be 2-D with bounds [0, W] x [0, H] in px "
                             f"(see make_space_information), got low {low}, high {high}")
    return int(high[1]), int(high[0])


# ------------------------------------------------------------------- lazy OMPL
@functools.cache
def _ompl() -> SimpleNamespace:
    """ompl's base/geometric/util modules and this module's OMPL subclasses (built once)."""
    try:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou
    except ImportError as exc:
        raise ParameterError(INSTALL_HINT) from exc
    if ou.getLogLevel().value < ou.LOG_WARN.value:
        ou.setLogLevel(ou.LOG_WARN)  # OMPL logs at debug level by default
    ns = SimpleNamespace(ob=ob, og=og, ou=ou)
    ns.CostMapObjective = _objective_class(ob)
    ns.CostBiasedSampler = _sampler_class(ob)
    ns.ExactMotionValidator = _validator_class(ob)
    return ns


def __getattr__(name: str) -> Any:
    if name in _LAZY_CLASSES:
        value = getattr(_ompl(), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _objective_class(ob: Any) -> type:
    class CostMapObjective(ob.OptimizationObjective):
        """OMPL objective: the integral of ``floor + c`` over the path (IG-PRM edge rule).

        Args:
            si: SpaceInformation from :func:`make_space_information` (states in px).
            cost: float (H, W) cost map in [0, 1], 1 = avoid, the map's shape.
            floor: cost per px of length where ``c = 0`` (igprm's default 0.02).
            step: smallest length in px charged to every cell a motion passes.

        ``stateCost(s) = floor + c(s)``; ``motionCost(a, b)`` = igprm's
        :func:`~igprm.planning.edgecost.edge_weights` of the segment;
        ``motionCostHeuristic(a, b) = floor * |b - a|`` (admissible). Costs add up.
        """

        def __init__(self, si: Any, cost: Any, *, floor: float = DEFAULT_FLOOR,
                     step: float = DEFAULT_STEP) -> None:
            super().__init__(si)
            shape = _space_shape(si)
            self.cost = check_cost_map(cost, shape)
            self.floor, self.step = check_floor_step(floor, step)
            self._h, self._w = shape
            self._cost64 = self.cost.astype(np.float64)
            self._flat = self._cost64.ravel().tolist()
            self._base = float(self._cost64.min())

        def _c(self, x: float, y: float) -> float:
            row = min(max(int(math.floor(y)), 0), self._h - 1)
            col = min(max(int(math.floor(x)), 0), self._w - 1)
            return self._flat[row * self._w + col]

        def stateCost(self, s: Any) -> Any:  # noqa: N802 (OMPL's name)
            return ob.Cost(self.floor + self._c(s[0], s[1]))

        def motionCost(self, s1: Any, s2: Any) -> Any:  # noqa: N802
            return ob.Cost(self.segment_cost(s1[0], s1[1], s2[0], s2[1]))

        def segment_cost(self, x0: float, y0: float, x1: float, y1: float) -> float:
            """IG-PRM weight of the segment (x0, y0) -> (x1, y1) in px, one at a time:
            :func:`~igprm.planning.edgecost.segment_weight`, the plain-Python form of
            :func:`~igprm.planning.edgecost.edge_weights` (pinned by a test)."""
            return segment_weight(x0, y0, x1, y1, self._cost64, floor=self.floor, step=self.step, base=self._base)

        def motionCostHeuristic(self, s1: Any, s2: Any) -> Any:  # noqa: N802
            return ob.Cost(self.floor * math.hypot(s2[0] - s1[0], s2[1] - s1[1]))

    return CostMapObjective


def _sampler_class(ob: Any) -> type:
    class CostBiasedSampler(ob.ValidStateSampler):
        """OMPL valid-state sampler with IG-PRM's node distribution.

        Each draw is uniform over free cells with probability ``uniform_fraction``, else
        picks a free cell with probability ``∝ 1 / (c + eps)``; then a uniform sub-pixel
        offset; points touching an obstacle square (closed-cell rule) are redrawn.
        Deterministic for a given ``seed`` (an int or a numpy Generator).
        """

        def __init__(self, si: Any, occupancy: Any, cost: Any, *, seed: int | np.random.Generator = 0,
                     uniform_fraction: float = DEFAULT_UNIFORM_FRACTION, eps: float = DEFAULT_EPS) -> None:
            super().__init__(si)
            self.setName("igprm_cost_biased")
            occ = as_occupancy(occupancy)
            if occ.shape != _space_shape(si):
                raise MapError(f"occupancy has shape {occ.shape}, the state space bounds give "
                               f"{_space_shape(si)}")
            c = check_cost_map(cost, occ.shape)
            self.uniform_fraction = _check_fraction("uniform_fraction", uniform_fraction)
            _check_eps(eps)
            self._rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(_check_seed(seed))
            keep = getattr(si, "_igprm", None)
            self._maps = keep.maps if keep is not None and keep.occupancy is occ else collision_maps(occ)
            self._shape = occ.shape
            self._free = np.flatnonzero(~occ.ravel())
            if len(self._free) == 0:
                raise MapError("the map has no free cell to sample from")
            self._weights = inverse_cost_weights(c.ravel()[self._free], float(eps))
            self._cum_uniform = np.arange(1, len(self._free) + 1, dtype=np.float64)
            self._cum_weighted = np.cumsum(self._weights)
            self._block = np.zeros((0, 2))
            self._next = 0

        def _pick(self, cum: np.ndarray, u: np.ndarray) -> np.ndarray:
            return np.minimum(np.searchsorted(cum, u * cum[-1], side="right"), len(cum) - 1)

        def _draw_block(self) -> None:
            n = _SAMPLE_BLOCK
            uniform = self._rng.random(n) < self.uniform_fraction
            u = self._rng.random(n)
            offsets = self._rng.random((n, 2))
            pick = np.where(uniform, self._pick(self._cum_uniform, u), self._pick(self._cum_weighted, u))
            rows, cols = np.divmod(self._free[pick], self._shape[1])
            pts = np.stack([cols + offsets[:, 0], rows + offsets[:, 1]], axis=1)
            self._block = pts[segments_free_fast(self._maps, pts, pts)]
            self._next = 0

        def draw(self) -> tuple[float, float]:
            """The next sample point (x, y) in px."""
            while self._next >= len(self._block):
                self._draw_block()
            x, y = self._block[self._next]
            self._next += 1
            return float(x), float(y)

        def sample(self, state: Any) -> bool:
            state[0], state[1] = self.draw()
            return True

        def sampleNear(self, state: Any, near: Any, distance: float) -> bool:  # noqa: N802
            """A sample within ``distance`` px of ``near`` (same distribution, restricted)."""
            nx, ny, d = float(near[0]), float(near[1]), float(distance)
            if not (math.isfinite(nx) and math.isfinite(ny) and math.isfinite(d) and d >= 0):
                return False
            h, w = self._shape
            r0, r1 = max(int(math.floor(ny - d)), 0), min(int(math.floor(ny + d)), h - 1)
            c0, c1 = max(int(math.floor(nx - d)), 0), min(int(math.floor(nx + d)), w - 1)
            if r0 > r1 or c0 > c1:
                return False
            rows, cols = np.divmod(self._free, w)
            inwin = (rows >= r0) & (rows <= r1) & (cols >= c0) & (cols <= c1)
            if not inwin.any():
                return False
            cells, weights = self._free[inwin], self._weights[inwin]
            cum_u = np.arange(1, len(cells) + 1, dtype=np.float64)
            cum_w = np.cumsum(weights)
            for _ in range(max(self.getNrAttempts(), 1)):
                cum = cum_u if self._rng.random() < self.uniform_fraction else cum_w
                row, col = divmod(int(cells[self._pick(cum, self._rng.random(1))[0]]), w)
                ox, oy = self._rng.random(2)
                x, y = col + ox, row + oy
                if math.hypot(x - nx, y - ny) <= d and _point_free(self._maps, x, y):
                    state[0], state[1] = x, y
                    return True
            return False

    return CostBiasedSampler


def _validator_class(ob: Any) -> type:
    class ExactMotionValidator(ob.MotionValidator):
        """OMPL motion validator using igprm's exact closed-cell segment test (no resolution)."""

        def __init__(self, si: Any, occupancy: Any) -> None:
            super().__init__(si)
            occ = as_occupancy(occupancy)
            self.maps = collision_maps(occ)

        def checkMotion(self, s1: Any, s2: Any) -> bool:  # noqa: N802
            return _segment_free(self.maps, s1[0], s1[1], s2[0], s2[1])

    return ExactMotionValidator


# ------------------------------------------------------------------- public API
def map_state_space(ob: Any, width: int, height: int) -> Any:
    """OMPL's RealVectorStateSpace(2) over a W x H pixel map: states are points (x, y) in
    [0, W] x [0, H]. ``ob`` is ``ompl.base`` (passed in so callers choose when to import it)."""
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0.0)
    bounds.setHigh(0, float(width))
    bounds.setHigh(1, float(height))
    space.setBounds(bounds)
    return space


def make_space_information(occupancy: Any) -> Any:
    """An OMPL SpaceInformation for a bool (H, W) occupancy (True = obstacle) or Grid.

    RealVectorStateSpace(2) with bounds [0, W] x [0, H] (states are pixel points (x, y)); a
    state is valid under igprm's closed-cell rule; motions are checked exactly by
    :class:`ExactMotionValidator`. Already set up. ``si._igprm`` keeps the occupancy.
    """
    lib = _ompl()
    ob = lib.ob
    occ = as_occupancy(occupancy)
    if occ.all():
        raise MapError("the map has no free cell")
    h, w = occ.shape
    si = ob.SpaceInformation(map_state_space(ob, w, h))
    validator = lib.ExactMotionValidator(si, occ)
    maps = validator.maps
    si.setStateValidityChecker(lambda s: _point_free(maps, s[0], s[1]))
    si.setMotionValidator(validator)
    si.setup()
    si._igprm = SimpleNamespace(occupancy=occ, maps=maps, validator=validator, samplers=[])
    return si


def set_cost_biased_sampler(si: Any, cost: Any, *, occupancy: Any | None = None, seed: int = 0,
                            uniform_fraction: float = DEFAULT_UNIFORM_FRACTION,
                            eps: float = DEFAULT_EPS) -> None:
    """Make ``si`` hand out :class:`CostBiasedSampler` s (``si.setValidStateSamplerAllocator``).

    ``occupancy`` defaults to the one :func:`make_space_information` stored on ``si``. The
    k-th sampler allocated gets the k-th child seed of ``seed`` (numpy SeedSequence), so runs
    are repeatable. Used by planners that draw valid states (PRM, PRM*); RRT* draws with the
    state space's own sampler.
    """
    lib = _ompl()
    keep = getattr(si, "_igprm", None)
    if occupancy is None:
        if keep is None:
            raise ParameterError("pass occupancy=..., or build si with make_space_information")
        occupancy = keep.occupancy
    occ = as_occupancy(occupancy)
    cost_map = check_cost_map(cost, occ.shape)
    uniform_fraction = _check_fraction("uniform_fraction", uniform_fraction)
    _check_eps(eps)
    seq = np.random.SeedSequence(_check_seed(seed))
    made: list[Any] = keep.samplers if keep is not None else []

    def allocate(space_info: Any) -> Any:
        child = np.random.default_rng(seq.spawn(1)[0])
        sampler = lib.CostBiasedSampler(space_info, occ, cost_map, seed=child,
                                        uniform_fraction=uniform_fraction, eps=eps)
        made.append(sampler)  # keep the Python object alive while OMPL holds it
        return sampler

    si.setValidStateSamplerAllocator(allocate)


def _seed_ompl(ou: Any, seed: int) -> None:
    """Seed OMPL's global generator; silence its 'already started' error (it still applies)."""
    level = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)
    try:
        ou.RNG.setSeed(seed + 1)
    finally:
        ou.setLogLevel(level)


def _check_run_limits(time_limit: Any, max_iterations: Any) -> tuple[float, int | None]:
    try:
        t = float(time_limit)
    except (TypeError, ValueError):
        raise ParameterError(f"time_limit must be a positive number of seconds, got {time_limit!r}") from None
    if not (math.isfinite(t) and t > 0):
        raise ParameterError(f"time_limit must be a positive number of seconds, got {time_limit!r}")
    if max_iterations is not None:
        if isinstance(max_iterations, (bool, np.bool_)) or not isinstance(max_iterations, (int, np.integer)) \
                or max_iterations < 1:
            raise ParameterError(f"max_iterations must be an integer >= 1 or None, got {max_iterations!r}")
        max_iterations = int(max_iterations)
    return t, max_iterations


def _states_xy(states: Any) -> np.ndarray:
    return np.array([[s[0], s[1]] for s in states], dtype=np.float64).reshape(-1, 2)


def _roadmap_graph(ob: Any, si: Any, planner: Any) -> tuple[np.ndarray, np.ndarray]:
    """(points (N, 2), undirected edges (E, 2) with i < j) of an OMPL roadmap or tree."""
    data = ob.PlannerData(si)
    planner.getPlannerData(data)
    n = data.numVertices()
    points = _states_xy(data.getVertex(i).getState() for i in range(n))
    pairs = [(i, j) for i in range(n) for j in data.getEdges(i) if i != j]
    edges = np.sort(np.array(pairs, dtype=np.intp).reshape(-1, 2), axis=1)
    return points, np.unique(edges, axis=0) if len(edges) else edges


def plan_with_ompl(occupancy: Any, cost: Any, start: Any, goal: Any, *, planner: str = "prmstar",
                   time_limit: float = 1.0, seed: int = 0, max_iterations: int | None = None,
                   floor: float = DEFAULT_FLOOR, step: float = DEFAULT_STEP,
                   uniform_fraction: float = DEFAULT_UNIFORM_FRACTION) -> PlanResult:
    """Plan from ``start`` to ``goal`` with OMPL's PRM* or RRT* on an igprm cost map.

    Args:
        occupancy: bool (H, W), True = obstacle, or a Grid.
        cost: float (H, W) in [0, 1] (1 = avoid): :class:`CostMapObjective` and, for PRM*,
            :class:`CostBiasedSampler`; None: OMPL's path-length objective and its uniform
            valid-state sampler (plain OMPL).
        start, goal: pixel points (x, y).
        planner: "prmstar" (roadmap grown by OMPL, query by igprm; module docstring) or
            "rrtstar" (``og.RRTstar.solve``).
        time_limit: seconds of planning (roadmap growth or RRT* iterations).
        seed: OMPL's global seed is set to ``seed + 1``, the sampler's to ``seed``.
        max_iterations: stop after this many PRM* milestones / RRT* iterations (or at
            ``time_limit``, whichever comes first); set it for repeatable results.
        floor, step: the objective's edge-cost rule; uniform_fraction: PRM* sampler mix.

    Returns:
        PlanResult with planner "ompl-prmstar" / "ompl-rrtstar", the path in px, its
        length, its cost under the objective (IG-PRM rule, or length when ``cost`` is None),
        nodes/edges of the roadmap or tree, timings {"plan_ms", "query_ms"}.

    Raises:
        ParameterError: ompl missing, unknown planner, bad limits or seed.
        MapError, CostMapError, PointError: bad map, cost map, start or goal.
    """
    if planner not in PLANNERS:
        raise ParameterError(f"unknown OMPL planner {planner!r}; expected one of {', '.join(PLANNERS)}")
    lib = _ompl()
    ob, og = lib.ob, lib.og
    occ = as_occupancy(occupancy)
    cost_map = None if cost is None else check_cost_map(cost, occ.shape)
    floor, step = check_floor_step(floor, step)
    uniform_fraction = _check_fraction("uniform_fraction", uniform_fraction)
    limit, max_iter = _check_run_limits(time_limit, max_iterations)
    seed = _check_seed(seed)
    s = check_point(occ, start, "start")
    g = check_point(occ, goal, "goal")

    t0 = time.perf_counter()
    _seed_ompl(lib.ou, seed)
    si = make_space_information(occ)
    pdef = ob.ProblemDefinition(si)
    st, gl = si.allocState(), si.allocState()
    st[0], st[1] = float(s[0]), float(s[1])
    gl[0], gl[1] = float(g[0]), float(g[1])
    pdef.setStartAndGoalStates(st, gl)
    if cost_map is None:
        objective = ob.PathLengthOptimizationObjective(si)
    else:
        objective = lib.CostMapObjective(si, cost_map, floor=floor, step=step)
    pdef.setOptimizationObjective(objective)
    name = f"ompl-{planner}"

    if planner == "prmstar":
        if cost_map is not None:
            set_cost_biased_sampler(si, cost_map, seed=seed, uniform_fraction=uniform_fraction)
        algo = og.PRMstar(si)
        algo.setProblemDefinition(pdef)  # growRoadmap without one segfaults
        algo.setup()
        deadline = t0 + limit
        ptc = ob.PlannerTerminationCondition(
            lambda: time.perf_counter() >= deadline or (max_iter is not None and algo.milestoneCount() >= max_iter))
        algo.growRoadmapPtc(ptc)
        points, edges = _roadmap_graph(ob, si, algo)
        plan_ms = (time.perf_counter() - t0) * 1e3
        if len(points) == 0:
            return PlanResult.failure(name, "no path: OMPL grew no roadmap milestone in time",
                                      timings={"plan_ms": plan_ms})
        weights = edge_weights(points[edges[:, 0]], points[edges[:, 1]], cost_map, floor=floor, step=step)
        roadmap = Roadmap(points, edges, weights, occ, cost_map, "prm" if cost_map is None else "igprm",
                          prm_star_k(len(points)), None, floor, step, plan_ms)
        res = roadmap.query(s, g)
        res.planner = name
        res.timings = {"plan_ms": plan_ms, "query_ms": res.timings.get("query_ms", 0.0)}
        log.info("%s: %d milestones, %d edges, %.1f ms, %s", name, res.nodes, res.edges, plan_ms, res.message)
        return res

    algo = og.RRTstar(si)
    algo.setProblemDefinition(pdef)
    algo.setup()
    deadline = t0 + limit
    ptc = ob.PlannerTerminationCondition(
        lambda: time.perf_counter() >= deadline or (max_iter is not None and algo.numIterations() >= max_iter))
    algo.solve(ptc)
    plan_ms = (time.perf_counter() - t0) * 1e3
    points, edges = _roadmap_graph(ob, si, algo)
    timings = {"plan_ms": plan_ms, "query_ms": 0.0}
    if not pdef.hasExactSolution():
        return PlanResult.failure(name, f"no path: RRT* reached no exact solution in "
                                  f"{algo.numIterations()} iterations ({plan_ms:.0f} ms)",
                                  nodes=len(points), edges=len(edges), timings=timings)
    path = _states_xy(pdef.getSolutionPath().getStates())
    seg = np.diff(path, axis=0)
    length = float(np.hypot(seg[:, 0], seg[:, 1]).sum())
    path_cost = float(edge_weights(path[:-1], path[1:], cost_map, floor=floor, step=step).sum())
    log.info("%s: %d iterations, %.1f ms, cost %.3f", name, algo.numIterations(), plan_ms, path_cost)
    return PlanResult(True, path, length, path_cost, name, len(points), len(edges), timings,
                      f"path found through {len(path) - 2} tree states, length {length:.1f} px")


__all__ = ["INSTALL_HINT", "PLANNERS", "make_space_information", "plan_with_ompl", "set_cost_biased_sampler",
           *_LAZY_CLASSES]
