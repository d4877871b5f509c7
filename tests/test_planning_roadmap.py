"""Roadmaps: valid paths, determinism, PRM/IG-PRM equivalence, instruction-following."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from igprm.errors import CostMapError, ParameterError, PointError
from igprm.grid import Grid
from igprm.planning.astar import astar
from igprm.planning.collision import collision_maps, segments_free
from igprm.planning.edgecost import edge_cost, edge_weights
from igprm.planning.roadmap import (build_roadmap, free_and_weights, neighbour_pairs, prm_star_k,
                                    prm_star_radius)
from test_planning_reference import fine_path_free, grid_strategy, ref_segment_free


@st.composite
def problems(draw, max_size: int = 14):
    """(occupancy, start, goal) with start and goal at random spots of free cells."""
    occ = draw(grid_strategy(min_size=4, max_size=max_size, max_density=0.35))
    free = np.argwhere(~occ)
    assume(len(free) >= 2)
    i = draw(st.integers(0, len(free) - 1))
    j = draw(st.integers(0, len(free) - 1))
    off = st.floats(0.05, 0.95)
    start = (free[i][1] + draw(off), free[i][0] + draw(off))
    goal = (free[j][1] + draw(off), free[j][0] + draw(off))
    return occ, start, goal


def _assert_valid_path(occ, result, start, goal):
    path = result.path
    np.testing.assert_array_equal(path[0], start)
    np.testing.assert_array_equal(path[-1], goal)
    assert fine_path_free(occ, path)
    assert all(ref_segment_free(occ, a, b) for a, b in zip(path[:-1], path[1:]))
    seg = np.diff(path, axis=0)
    assert result.length == pytest.approx(np.hypot(seg[:, 0], seg[:, 1]).sum())


@settings(max_examples=80, deadline=None)
@given(problems(), st.integers(0, 1000), st.sampled_from(["prm", "igprm"]), st.integers(2, 60))
def test_paths_are_collision_free_and_astar_agrees_on_solvability(problem, seed, policy, nodes):
    occ, start, goal = problem
    cost = np.random.default_rng(seed).random(occ.shape).astype(np.float32)
    roadmap = build_roadmap(occ, cost if policy == "igprm" else None, nodes=nodes, policy=policy, seed=seed, k=6)
    result = roadmap.query(start, goal)
    assert result.nodes == nodes and result.edges == len(roadmap.edges)
    if result.success:
        _assert_valid_path(occ, result, start, goal)
        assert astar(occ, cost, start, goal).success
    else:
        assert result.path.shape == (0, 2) and "no path" in result.message


@settings(max_examples=40, deadline=None)
@given(grid_strategy(min_size=4, max_size=14, max_density=0.35), st.integers(0, 1000))
def test_edges_are_unique_collision_free_and_weighted_by_the_rule(occ, seed):
    assume(not occ.all())
    cost = np.random.default_rng(seed).random(occ.shape).astype(np.float32)
    rm = build_roadmap(occ, cost, nodes=40, seed=seed, k=5, floor=0.05, step=0.25, repair=False)
    i, j = rm.edges.T if len(rm.edges) else (np.array([], int), np.array([], int))
    assert np.all(i < j) and len(set(zip(i.tolist(), j.tolist()))) == len(rm.edges)
    assert all(ref_segment_free(occ, rm.points[a], rm.points[b]) for a, b in rm.edges)
    np.testing.assert_allclose(rm.weights, edge_weights(rm.points[i], rm.points[j], rm.cost, floor=0.05, step=0.25))
    # Every candidate pair left out is in collision.
    kept = set(zip(i.tolist(), j.tolist()))
    for a, b in neighbour_pairs(rm.points, 5, None):
        if (a, b) not in kept:
            assert not ref_segment_free(occ, rm.points[a], rm.points[b])


@st.composite
def map_cost_segments(draw, quantum: int | None):
    """An occupancy, a cost map with flat regions (some obstacles cheap), and segments on the
    map; coordinates multiples of 1/quantum (None: any floats)."""
    occ = draw(grid_strategy(min_size=4, max_size=14, max_density=0.35))
    h, w = occ.shape
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    cost = np.where(rng.random(occ.shape) < draw(st.floats(0, 1)), rng.random(occ.shape), 0.1).astype(np.float32)
    n = draw(st.integers(1, 40))
    if quantum is None:
        p0, p1 = rng.random((n, 2)) * [w, h], rng.random((n, 2)) * [w, h]
    else:
        p0 = rng.integers(0, [w * quantum, h * quantum], (n, 2)) / quantum
        p1 = rng.integers(0, [w * quantum, h * quantum], (n, 2)) / quantum
    return occ, cost, p0, p1


@settings(max_examples=120, deadline=None)
@given(st.one_of(map_cost_segments(None), map_cost_segments(8), map_cost_segments(2)))
def test_one_traversal_gives_the_collision_test_and_the_edge_rule(data):
    occ, cost, p0, p1 = data
    ok, weights = free_and_weights(occ, collision_maps(occ, quick=False), edge_cost(cost, occupancy=occ), p0, p1)
    np.testing.assert_array_equal(ok, segments_free(occ, p0, p1))
    np.testing.assert_allclose(weights[ok], edge_weights(p0[ok], p1[ok], cost), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("seed", range(4))
def test_one_traversal_on_many_segments_with_the_box_trims(seed):
    # Hundreds of segments take the path that cuts the end boxes off first (twice).
    rng = np.random.default_rng(seed)
    occ = rng.random((48, 48)) < 0.08
    occ[20:22, 5:40] = True
    cost = np.where(rng.random(occ.shape) < 0.1, rng.random(occ.shape), 0.0).astype(np.float32)
    cost[occ] = 1.0
    for n in (100, 600):
        p0 = rng.random((n, 2)) * 48
        p1 = np.clip(p0 + rng.normal(0, 6, (n, 2)), 0, 47.999)
        p1[: n // 4] = np.round(p1[: n // 4] * 4) / 4 % 48     # some on quarter-pixel spots
        ok, weights = free_and_weights(occ, collision_maps(occ, quick=False), edge_cost(cost, occupancy=occ), p0, p1)
        np.testing.assert_array_equal(ok, segments_free(occ, p0, p1))
        np.testing.assert_allclose(weights[ok], edge_weights(p0[ok], p1[ok], cost), rtol=1e-12, atol=1e-12)


def test_free_and_weights_needs_a_cost_table_that_knows_the_obstacles():
    occ = np.zeros((4, 4), dtype=bool)
    with pytest.raises(ParameterError, match="occupancy"):
        free_and_weights(occ, collision_maps(occ), edge_cost(np.zeros((4, 4))), np.zeros((1, 2)), np.ones((1, 2)))


@settings(max_examples=40, deadline=None)
@given(problems(), st.integers(0, 1000), st.sampled_from([0.0, 0.4, 1.0]), st.floats(0, 1))
def test_igprm_on_a_uniform_cost_equals_prm(problem, seed, level, frac):
    occ, start, goal = problem
    prm = build_roadmap(occ, None, nodes=40, policy="prm", seed=seed, k=6)
    ig = build_roadmap(occ, np.full(occ.shape, level, np.float32), nodes=40, policy="igprm", seed=seed, k=6,
                       uniform_fraction=frac, repair=False)  # the paper's IG-PRM, unrepaired
    np.testing.assert_array_equal(prm.points, ig.points)
    np.testing.assert_array_equal(prm.edges, ig.edges)
    a, b = prm.query(start, goal), ig.query(start, goal)
    assert a.success == b.success
    np.testing.assert_array_equal(a.path, b.path)


def test_same_seed_same_roadmap_and_queries_repeat_exactly():
    occ = np.zeros((32, 32), dtype=bool)
    occ[10:12, 4:28] = True
    cost = np.zeros((32, 32), np.float32)
    cost[8:14, :] = 0.5
    a = build_roadmap(occ, cost, nodes=120, seed=7)
    b = build_roadmap(occ, cost, nodes=120, seed=np.random.default_rng(7))
    for name in ("points", "edges", "weights"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    c = build_roadmap(occ, cost, nodes=120, seed=8)
    assert not np.array_equal(a.points, c.points)
    r1, r2 = a.query((2.5, 2.5), (29.5, 29.5)), a.query((2.5, 2.5), (29.5, 29.5))
    assert r1.success
    np.testing.assert_array_equal(r1.path, r2.path)
    assert (r1.cost, r1.length) == (r2.cost, r2.length)
    assert set(r1.timings) == {"build_ms", "query_ms"} and r1.timings["build_ms"] == a.build_ms
    other = a.query((29.5, 2.5), (2.5, 29.5))          # many queries, one roadmap
    assert other.success and other.nodes == 120


def _wide_narrow_fixture():
    """A vertical wall with a 3 px gap on the straight start-goal line and a 10 px gap far up."""
    occ = np.zeros((64, 64), dtype=bool)
    occ[:, 30:32] = True
    occ[30:33, 30:32] = False                          # narrow gap, rows 30-32
    occ[2:12, 30:32] = False                           # wide gap, rows 2-11
    cost = occ.astype(np.float32)
    cost[30:33, 30:32] = 1.0                           # "prefer wide": the narrow gap costs 1
    return occ, cost, (4.5, 31.5), (59.5, 31.5)


def _crosses_rows(path: np.ndarray, lo: float, hi: float) -> bool:
    """Whether the path crosses the wall (x in [30, 32]) at heights within [lo, hi]."""
    for a, b in zip(path[:-1], path[1:]):
        for t in np.linspace(0, 1, 200):
            x, y = a + t * (b - a)
            if 30 <= x <= 32 and lo <= y <= hi:
                return True
    return False


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_igprm_takes_the_wide_gap_and_prm_the_shortest(seed):
    occ, cost, start, goal = _wide_narrow_fixture()
    ig = build_roadmap(occ, cost, seed=seed).query(start, goal)
    prm = build_roadmap(occ, None, policy="prm", seed=seed).query(start, goal)
    assert ig.success and prm.success
    assert _crosses_rows(ig.path, 2, 12) and not _crosses_rows(ig.path, 29, 34)
    assert _crosses_rows(prm.path, 30, 33) and not _crosses_rows(prm.path, 2, 12)
    assert prm.length < ig.length


def test_radius_and_k_neighbour_rules():
    occ = np.zeros((20, 20), dtype=bool)
    radius_only = build_roadmap(occ, None, policy="prm", nodes=80, k=None, radius=3.0)
    lengths = np.hypot(*(radius_only.points[radius_only.edges[:, 0]] - radius_only.points[radius_only.edges[:, 1]]).T)
    assert len(lengths) and lengths.max() <= 3.0
    both = build_roadmap(occ, None, policy="prm", nodes=80, k=4, radius=3.0)
    assert set(map(tuple, both.edges)) <= set(map(tuple, radius_only.edges))
    assert radius_only.query((1.5, 1.5), (18.5, 18.5)).success
    assert prm_star_k(300) == 24
    assert prm_star_radius(300, 4096) == pytest.approx(1.001 * 2 * np.sqrt(1.5 * 4096 / np.pi) * np.sqrt(np.log(300) / 300))


def test_disconnected_map_fails_with_a_plain_message():
    occ = np.zeros((16, 16), dtype=bool)
    occ[:, 7:9] = True
    result = build_roadmap(Grid(occ), None, policy="prm", nodes=50).query((2.5, 2.5), (13.5, 13.5))
    assert not result.success
    assert result.message == "no path: start and goal are not connected in the roadmap (50 nodes)"
    assert result.length == np.inf and result.path.shape == (0, 2)


def test_roadmap_rebuilt_from_plain_arrays_queries_the_same():
    from igprm.planning.roadmap import Roadmap

    occ = np.zeros((24, 24), dtype=bool)
    occ[10:12, 3:24] = True
    cost = np.zeros((24, 24), np.float32)
    cost[6:16, :] = 0.4
    for policy, c in (("igprm", cost), ("prm", None)):
        rm = build_roadmap(occ, c, nodes=100, policy=policy, seed=4)
        copy = Roadmap(rm.points.copy(), rm.edges.astype(np.int64), rm.weights.copy(), occ.astype(np.uint8),
                       cost if policy == "prm" else rm.cost, policy, rm.k, rm.radius, rm.floor, rm.step)
        a, b = rm.query((2.5, 2.5), (2.5, 21.5)), copy.query((2.5, 2.5), (2.5, 21.5))
        assert a.success
        np.testing.assert_array_equal(a.path, b.path)
        assert a.cost == b.cost                    # a PRM roadmap ignores a stored cost map
    with pytest.raises(ParameterError, match="edges"):
        Roadmap(rm.points, np.array([[0, 999]]), np.ones(1), occ, None, "prm", 5, None)
    with pytest.raises(CostMapError, match="needs its cost map"):
        Roadmap(rm.points, rm.edges, rm.weights, occ, None, "igprm", 5, None)


def test_direct_start_goal_segment_counts():
    occ = np.zeros((8, 8), dtype=bool)
    occ[0, 0] = True
    rm = build_roadmap(occ, None, policy="prm", nodes=2, k=1, seed=3)
    result = rm.query((3.2, 3.2), (3.4, 3.9))
    assert result.success and len(result.path) == 2
    assert result.cost == pytest.approx(np.hypot(0.2, 0.7))


def test_bad_inputs_raise_clear_errors():
    occ = np.zeros((10, 10), dtype=bool)
    cost = np.zeros((10, 10), np.float32)
    with pytest.raises(CostMapError, match="needs a cost map"):
        build_roadmap(occ)
    with pytest.raises(CostMapError, match="shape"):
        build_roadmap(occ, np.zeros((9, 10)))
    with pytest.raises(CostMapError, match="NaN"):
        build_roadmap(occ, np.full((10, 10), np.nan))
    with pytest.raises(CostMapError, match=r"\[0, 1\]"):
        build_roadmap(occ, np.full((10, 10), 1.5), policy="prm")
    for kwargs, match in [({"nodes": 1}, "nodes"), ({"nodes": 2.5}, "nodes"), ({"nodes": True}, "nodes"),
                          ({"k": 0}, "k must"), ({"policy": "rrt"}, "unknown policy"), ({"floor": -0.1}, "floor"),
                          ({"step": 0}, "step"), ({"k": None, "radius": None}, "both are None"),
                          ({"radius": -1.0}, "radius"), ({"uniform_fraction": 2}, "uniform_fraction"),
                          ({"seed": -1}, "seed"), ({"seed": "x"}, "seed"), ({"eps": 0}, "eps"),
                          ({"eps": "a"}, "eps"), ({"radius": "far"}, "radius")]:
        with pytest.raises(ParameterError, match=match):
            build_roadmap(occ, cost, **kwargs)
    rm = build_roadmap(occ, cost, nodes=20)
    with pytest.raises(PointError, match=r"start \(10, 5\) is outside the 10x10 map"):
        rm.query((10, 5), (5, 5))
    occ2 = occ.copy()
    occ2[5, 5] = True
    with pytest.raises(PointError, match=r"goal \(5\.5, 5\.5\) lies in obstacle cell \(row 5, col 5\).*nearest free"):
        build_roadmap(occ2, cost, nodes=20).query((1, 1), (5.5, 5.5))


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 10_000), st.booleans())
def test_roadmap_traversed_in_small_chunks_equals_one_traversal(seed, with_cost):
    """free_and_weights cuts its cell traversal into chunks to bound memory: same roadmap."""
    import igprm.planning.roadmap as roadmap

    rng = np.random.default_rng(seed)
    occ = rng.random((48, 64)) < 0.12
    cost = rng.random(occ.shape).astype(np.float32) ** 2 if with_cost else None
    policy = "igprm" if with_cost else "prm"
    whole = build_roadmap(occ, cost, nodes=120, policy=policy, seed=seed, repair=True)
    with pytest.MonkeyPatch.context() as m:
        m.setattr(roadmap, "_CHUNK_PIECES", 37)
        chunked = build_roadmap(occ, cost, nodes=120, policy=policy, seed=seed, repair=True)
    np.testing.assert_array_equal(chunked.points, whole.points)
    np.testing.assert_array_equal(chunked.edges, whole.edges)
    np.testing.assert_array_equal(chunked.weights, whole.weights)


def _room_map(seed):
    rng = np.random.default_rng(seed)
    occ = rng.random((50, 70)) < 0.08
    cost = (rng.random(occ.shape) ** 2).astype(np.float32)
    return occ, cost


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10_000), st.booleans(), st.booleans())
def test_a_carried_over_roadmap_equals_checking_and_weighing_every_edge_again(seed, block, zone):
    """derive_roadmap re-checks only edges near the change: every edge it keeps is free on
    the new map and weighs (and peaks) what the edge rule gives there, no node lies in a
    newly blocked cell."""
    from igprm.planning.roadmap import derive_roadmap

    occ, cost = _room_map(seed)
    base = build_roadmap(occ, cost, nodes=150, seed=seed)
    rng = np.random.default_rng(seed + 7)
    r, c = int(rng.integers(5, 35)), int(rng.integers(5, 50))
    occ1, cost1 = occ.copy(), cost.copy()
    if block:
        occ1[r:r + 10, c:c + 12] = True
    if zone:
        cost1[max(r - 8, 0):r + 4, c:c + 20] = np.maximum(cost1[max(r - 8, 0):r + 4, c:c + 20], 0.8)
    assume(block or zone)
    derived = derive_roadmap(base, occ1, cost1)
    p0, p1 = derived.points[derived.edges[:, 0]], derived.points[derived.edges[:, 1]]
    maps = collision_maps(occ1, quick=False)
    ok, w, pk = roadmap_mod().free_and_weights(occ1, maps, edge_cost(cost1, occupancy=occ1), p0, p1, peaks=True)
    assert ok.all()
    np.testing.assert_allclose(derived.weights, w, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(derived._peaks, pk)
    cells = derived.points.astype(int)
    assert not occ1[cells[:, 1], cells[:, 0]].any()
    assert derived.n_nodes <= base.n_nodes
    assert np.all(segments_free(occ1, p0, p1))


def roadmap_mod():
    import igprm.planning.roadmap as roadmap

    return roadmap


def test_carrying_over_checks_its_input():
    from igprm.planning.roadmap import derive_roadmap

    occ, cost = _room_map(1)
    base = build_roadmap(occ, cost, nodes=100, seed=1)
    assert derive_roadmap(base, occ, cost) is base                 # nothing changed
    freed = occ.copy()
    freed[occ] = False
    with pytest.raises(ParameterError, match="frees obstacle"):
        derive_roadmap(base, freed, cost)
    with pytest.raises(ParameterError, match="shape"):
        derive_roadmap(base, occ[:-1], cost[:-1])
    with pytest.raises(ParameterError, match="igprm"):
        derive_roadmap(build_roadmap(occ, None, nodes=100, policy="prm"), occ, cost)
