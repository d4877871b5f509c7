"""Shared types of the evaluation environments: :class:`Scene` (one map with its start and
goal, shared by every intent) and :class:`Instance` (a scene under one intent, with its
instruction, expert cost map and ground-truth path), and the ground truth. What differs per
environment (scenes, expert costs, source maps) comes from its row of
:data:`igprm.envs.registry.ENVIRONMENTS`.

Shapes and units: maps are ``(H, W)`` arrays, row 0 at the top; points are ``(x, y)``
float pixel coordinates (x along columns); cost maps are float32 in ``[0, 1]``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from igprm.envs import INTENTS, check_env, check_intent
from igprm.envs.registry import env_spec
from igprm.errors import DatasetError
from igprm.grid import Grid

#: Cost at or above which a cell counts as "avoid": a ground-truth path never enters one.
AVOID_COST = 0.5


def _check_point(name: str, point: Any, shape: tuple[int, int]) -> np.ndarray:
    p = np.asarray(point, dtype=np.float64)
    if p.shape != (2,) or not np.all(np.isfinite(p)):
        raise DatasetError(f"{name} must be a finite (x, y) pair, got {point!r}")
    h, w = shape
    if not (0 <= p[0] < w and 0 <= p[1] < h):
        raise DatasetError(f"{name} {tuple(p)} lies outside the {w}x{h} map")
    return p


def _check_map(name: str, arr: Any, shape: tuple[int, int] | None, dtype: type) -> np.ndarray:
    a = np.asarray(arr)
    if a.ndim != 2 or (shape is not None and a.shape != shape):
        want = "a 2-D (H, W) array" if shape is None else f"shape {shape}"
        raise DatasetError(f"{name} must have {want}, got shape {a.shape}")
    return np.ascontiguousarray(a, dtype=dtype)


@dataclass
class Scene:
    """One map of an environment with its start/goal query, shared by all its intents.

    Attributes:
        env: environment name (a key of :data:`igprm.envs.registry.ENVIRONMENTS`).
        occupancy: bool (H, W), True = obstacle (walls; indoor steps are *not* obstacles).
        layers: named float32 (H, W) maps; indoor has "step_height" (0 floor, 0.5 low step,
            1.0 high step); synthetic has none.
        masks: named bool (H, W) masks the expert cost needs; synthetic has "narrow" and
            "wide" (the passage cells, see :mod:`igprm.envs.synthetic`); indoor has none.
        start, goal: float (2,) pixel points (x, y) at cell centres, free and off any step.
        tags: JSON-serialisable description (walls, building, crop offset, seed, ...).
    """

    env: str
    occupancy: np.ndarray
    start: np.ndarray
    goal: np.ndarray
    layers: dict[str, np.ndarray] = field(default_factory=dict)
    masks: dict[str, np.ndarray] = field(default_factory=dict)
    tags: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_env(self.env)
        self.occupancy = _check_map("occupancy", self.occupancy, None, bool)
        shape = self.occupancy.shape
        self.layers = {k: _check_map(f"layer {k!r}", v, shape, np.float32) for k, v in self.layers.items()}
        self.masks = {k: _check_map(f"mask {k!r}", v, shape, bool) for k, v in self.masks.items()}
        self.start = _check_point("start", self.start, shape)
        self.goal = _check_point("goal", self.goal, shape)

    @property
    def shape(self) -> tuple[int, int]:
        """(H, W) in pixels."""
        return self.occupancy.shape  # type: ignore[return-value]

    def grid(self) -> Grid:
        """The scene as a :class:`Grid` (resolution 1 px, origin 0) with its layers."""
        return Grid(self.occupancy.copy(), layers={k: v.copy() for k, v in self.layers.items()})


@dataclass
class Instance:
    """A problem instance: a scene under one intent with its instruction and ground truth.

    Attributes:
        env: environment name.
        occupancy: bool (H, W), True = obstacle.
        layers: named float32 (H, W) maps (indoor: "step_height" with 0 = floor,
            0.5 = low step, 1.0 = high step; synthetic: none).
        start, goal: float (2,) pixel points (x, y) at cell centres.
        intent: one of ``igprm.envs.INTENTS[env]``.
        instruction: the sentence given to the planner for this instance.
        expert_cost: float32 (H, W) with values in {0, 1}; 1 = avoid.
        gt_path: float (N, 2) pixel points (x, y) from start to goal, never entering a cell
            whose expert cost is >= 0.5.
        tags: JSON-serialisable extras (split, instruction_split, building, map_seed, ...).
    """

    env: str
    occupancy: np.ndarray
    layers: dict[str, np.ndarray]
    start: np.ndarray
    goal: np.ndarray
    intent: str
    instruction: str
    expert_cost: np.ndarray
    gt_path: np.ndarray
    tags: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_intent(self.env, self.intent)
        self.occupancy = _check_map("occupancy", self.occupancy, None, bool)
        shape = self.occupancy.shape
        self.layers = {k: _check_map(f"layer {k!r}", v, shape, np.float32) for k, v in self.layers.items()}
        self.expert_cost = _check_map("expert_cost", self.expert_cost, shape, np.float32)
        self.start = _check_point("start", self.start, shape)
        self.goal = _check_point("goal", self.goal, shape)
        path = np.asarray(self.gt_path, dtype=np.float64)
        if path.ndim != 2 or path.shape[1] != 2:
            raise DatasetError(f"gt_path must have shape (N, 2), got {path.shape}")
        self.gt_path = path
        if not isinstance(self.instruction, str):
            raise DatasetError(f"instruction must be a string, got {type(self.instruction).__name__}")

    @property
    def shape(self) -> tuple[int, int]:
        """(H, W) in pixels."""
        return self.occupancy.shape  # type: ignore[return-value]

    def grid(self) -> Grid:
        """The instance's map as a :class:`Grid` (resolution 1 px, origin 0) with its layers."""
        return Grid(self.occupancy.copy(), layers={k: v.copy() for k, v in self.layers.items()})


def expert_cost(env: str, scene: Scene, intent: str) -> np.ndarray:
    """The expert cost map of ``scene`` under ``intent``: float32 (H, W) in {0, 1}.

    The environment's generator computes it (:meth:`EnvSpec.expert_cost
    <igprm.envs.registry.EnvSpec.expert_cost>`); raises :class:`DatasetError` for an unknown
    environment or intent, or a scene of another environment.
    """
    check_intent(env, intent)
    if scene.env != env:
        raise DatasetError(f"scene belongs to environment {scene.env!r}, not {env!r}")
    return env_spec(env).expert_cost(scene, intent)


# ------------------------------------------------------------------ ground truth
#: Roadmap nodes of the ground-truth planner (the paper's PRM with 400 nodes).
GT_NODES = 400
#: Roadmap seeds tried per scene before the scene is drawn again.
GT_ATTEMPTS = 4
#: Scenes drawn per instance before giving up.
SCENE_ATTEMPTS = 20


def child_seed(seed: int, *key: int) -> int:
    """A 63-bit seed derived from ``seed`` and ``key`` (numpy SeedSequence spawn keys)."""
    ss = np.random.SeedSequence(int(seed), spawn_key=tuple(int(k) for k in key))
    return int(ss.generate_state(1, dtype=np.uint64)[0] >> np.uint64(1))


def avoid_mask(occupancy: np.ndarray, cost: np.ndarray) -> np.ndarray:
    """bool (H, W): cells a ground-truth path must not touch (obstacles, cost >= 0.5)."""
    return occupancy | (cost >= AVOID_COST)


def ground_truth_path(scene: Scene, cost: np.ndarray, seed: int, *, nodes: int = GT_NODES,
                      attempts: int = GT_ATTEMPTS) -> tuple[np.ndarray, int, int] | None:
    """The IG-PRM path of ``scene`` on the expert ``cost`` (float32 (H, W)), or None.

    The roadmap (policy "igprm", ``nodes`` nodes, the k-PRM* neighbour count
    ``prm_star_k(nodes)``, 25 at 400 nodes) is built on the expert cost with the cells of
    cost >= 0.5 treated as obstacles, so a found path never touches one (checked again
    exactly). Roadmap seeds are ``child_seed(seed, 1, a)`` for attempt ``a``; returns
    (path (N, 2), roadmap seed, attempt index) for the first attempt that succeeds.
    """
    from igprm.planning.collision import path_free
    from igprm.planning.roadmap import build_roadmap, prm_star_k

    blocked = avoid_mask(scene.occupancy, cost)
    k = prm_star_k(nodes)
    for a in range(attempts):
        rm_seed = child_seed(seed, 1, a)
        roadmap = build_roadmap(blocked, cost, nodes=nodes, policy="igprm", seed=rm_seed, k=k)
        result = roadmap.query(scene.start, scene.goal)
        if result.success and path_free(blocked, result.path):
            return np.asarray(result.path, dtype=np.float64), rm_seed, a
    return None


def make_instance(scene: Scene, intent: str, instruction: str, seed: int, *,
                  tags: dict[str, Any] | None = None, nodes: int = GT_NODES) -> Instance | None:
    """``scene`` under ``intent`` with its expert cost and ground-truth path, or None when
    no ground-truth path was found in :data:`GT_ATTEMPTS` roadmaps."""
    cost = expert_cost(scene.env, scene, intent)
    found = ground_truth_path(scene, cost, seed, nodes=nodes)
    if found is None:
        return None
    path, rm_seed, attempt = found
    all_tags = {**scene.tags, **(tags or {}), "gt_seed": rm_seed, "gt_attempt": attempt, "gt_nodes": nodes}
    return Instance(scene.env, scene.occupancy, dict(scene.layers), scene.start, scene.goal, intent,
                    instruction, cost, path, all_tags)


def generate_scene(env: str, seed: int, maps: Any = None) -> Scene:
    """A random scene of ``env`` from ``seed`` (``maps``: a sequence of
    :class:`igprm.envs.indoor.SourceMap`; indoor loads the bundled ones when None, building
    then draws floor plans only). Building: start and goal in the zero-cost region of the
    plain reading. Same seed -> identical scene."""
    return env_spec(env).draw_scene(seed, maps)


def generate_instance(env: str, intent: str, seed: int, *, instruction: str = "", maps: Any = None,
                      tags: dict[str, Any] | None = None, plans: bool = True) -> Instance:
    """A random instance of ``env`` under ``intent`` from ``seed``.

    Building: ``maps`` is a sequence of :class:`igprm.envs.indoor.SourceMap` (resized to 0.1 m/px by :func:`igprm.envs.building.load_building_maps`) (None or
    empty: floor plans only) and ``plans`` whether procedural floor plans may be drawn.

    Draws scene seeds ``child_seed(seed, 0, i)``; a scene whose ground-truth path is not
    found is drawn again (up to :data:`SCENE_ATTEMPTS` times). The scene seed is recorded in
    ``tags["map_seed"]``. Raises :class:`DatasetError` if every draw fails.
    """
    check_intent(env, intent)
    spec = env_spec(env)
    maps = spec.default_sources(maps)
    for i in range(SCENE_ATTEMPTS):
        map_seed = child_seed(seed, 0, i)
        # building: start and goal depend on the reading (one zero-cost region)
        scene = spec.draw_scene(map_seed, maps, intent=intent, plans=plans)
        inst = make_instance(scene, intent, instruction, seed,
                             tags={**(tags or {}), "seed": int(seed), "map_seed": map_seed})
        if inst is not None:
            return inst
    raise DatasetError(f"no {env} instance with a ground-truth path for intent {intent!r} "
                       f"in {SCENE_ATTEMPTS} scenes (seed {seed})")


def sample_scenes(env: str, n: int, seed: int, *, maps: Any = None) -> list[list[Instance]]:
    """``n`` random scenes of ``env``, each as one instance per intent (same map, start and
    goal; instruction empty), for figures. Row ``i`` tries scene seeds
    ``child_seed(seed, 2, i, j)``, j = 0, 1, ..., until every intent has a ground truth."""
    check_env(env)
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise DatasetError(f"number of scenes must be an integer >= 1, got {n!r}")
    maps = env_spec(env).default_sources(maps)
    rows = []
    for i in range(int(n)):
        for j in range(SCENE_ATTEMPTS):
            s = child_seed(seed, 2, i, j)
            scene = generate_scene(env, s, maps)
            row = [make_instance(scene, intent, "", s, tags={"map_seed": s}) for intent in INTENTS[env]]
            if all(r is not None for r in row):
                rows.append(row)
                break
        else:
            raise DatasetError(f"no {env} scene with ground truths for every intent in {SCENE_ATTEMPTS} draws")
    return rows  # type: ignore[return-value]
