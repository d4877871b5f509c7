"""Path shortcutting and smoothing: free under independent checks, never costlier."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from igprm.errors import ParameterError, PointError
from igprm.planning.edgecost import edge_weights
from igprm.planning.roadmap import build_roadmap
from igprm.planning.smoothing import (_LADDER, SHORTCUT_PASSES, SMOOTH_SLACK, PathRefiner, refine_path,
                                      shortcut_path)
from test_planning_reference import fine_path_free, grid_strategy, ref_segment_free


@st.composite
def planned(draw):
    """(occupancy, cost or None, a roadmap path) on a small random map."""
    occ = draw(grid_strategy(min_size=6, max_size=16, max_density=0.3))
    free = np.argwhere(~occ)
    assume(len(free) >= 2)
    seed = draw(st.integers(0, 10_000))
    rng = np.random.default_rng(seed)
    with_cost = draw(st.booleans())
    cost = (rng.random(occ.shape) ** 3).astype(np.float32) if with_cost else None
    i, j = rng.choice(len(free), 2, replace=len(free) < 2)
    start = (free[i][1] + rng.uniform(0.1, 0.9), free[i][0] + rng.uniform(0.1, 0.9))
    goal = (free[j][1] + rng.uniform(0.1, 0.9), free[j][0] + rng.uniform(0.1, 0.9))
    rm = build_roadmap(occ, cost, nodes=40, policy="prm" if cost is None else "igprm", seed=seed, k=8)
    result = rm.query(start, goal)
    assume(result.success and len(result.path) > 2)
    return occ, cost, result.path


def _cost(path, cost):
    return float(edge_weights(path[:-1], path[1:], cost).sum())


def _assert_free(occ, path):
    assert fine_path_free(occ, path)
    assert all(ref_segment_free(occ, a, b) for a, b in zip(path[:-1], path[1:]))


@settings(max_examples=60, deadline=None)
@given(planned())
def test_shortcuts_keep_the_path_free_and_never_raise_its_cost(case):
    occ, cost, path = case
    out = shortcut_path(path, occ, cost)
    np.testing.assert_array_equal(out[0], path[0])
    np.testing.assert_array_equal(out[-1], path[-1])
    assert len(out) <= len(path)
    _assert_free(occ, out)
    assert _cost(out, cost) <= _cost(path, cost) + 1e-9
    # Every kept waypoint is one of the input's (shortcuts only remove waypoints).
    assert {tuple(p) for p in out} <= {tuple(p) for p in path}


@settings(max_examples=40, deadline=None)
@given(planned(), st.sampled_from([0.0, 1.0, 2.0]))
def test_smoothing_keeps_the_path_free_and_within_its_slack(case, clearance):
    occ, cost, path = case
    refiner = PathRefiner(occ, cost)
    short = refiner.shortcut(path)
    out = refiner.refine(path, smooth=True, clearance=clearance)
    np.testing.assert_array_equal(out[0], path[0])
    np.testing.assert_array_equal(out[-1], path[-1])
    _assert_free(occ, out)
    # Each move may cost at most SMOOTH_SLACK more than what it replaced, and all of them
    # together no more than the shortcuts saved: never costlier than the input.
    assert _cost(out, cost) <= _cost(short, cost) * (1 + SMOOTH_SLACK) ** 7 + 1e-9
    assert _cost(out, cost) <= _cost(path, cost) * (1 + 1e-12) + 1e-12
    np.testing.assert_array_equal(out, PathRefiner(occ, cost).refine(path, smooth=True, clearance=clearance))


def reference_shortcut(path, occ, cost):
    """PathRefiner.shortcut's greedy written plainly, one candidate at a time: per pass, from
    each waypoint the farthest target of the ladder whose segment is free by the exact
    rational test and weighs (edge_weights) no more than the waypoints it replaces, then the
    chain of those targets from the start; passes until nothing changes."""
    pts = np.asarray(path, dtype=float)
    for _ in range(SHORTCUT_PASSES):
        n = len(pts)
        if n <= 2:
            break
        cum = np.concatenate([[0.0], np.cumsum(edge_weights(pts[:-1], pts[1:], cost))])
        best = list(range(1, n)) + [n - 1]
        for i in range(n - 2):
            for off in _LADDER:
                j = i + int(off)
                if j < n and j > best[i] and ref_segment_free(occ, pts[i], pts[j]) \
                        and edge_weights(pts[i:i + 1], pts[j:j + 1], cost)[0] <= cum[j] - cum[i]:
                    best[i] = j
        chain = [0]
        while chain[-1] < n - 1:
            chain.append(best[chain[-1]])
        if len(chain) == n:
            break
        pts = pts[chain]
    return pts


@settings(max_examples=60, deadline=None)
@given(planned())
def test_shortcut_equals_the_plain_reference(case):
    """The vectorised pass (cheap rejects by samples and a cost bound, farthest candidates
    first) finds exactly the targets of testing every candidate one by one."""
    occ, cost, path = case
    np.testing.assert_allclose(shortcut_path(path, occ, cost), reference_shortcut(path, occ, cost), rtol=0, atol=0)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000))
def test_shortcut_equals_the_reference_on_long_zigzags(seed):
    """Long paths (every offset of the ladder, many cheap rejects) on a map with walls and a
    smooth cost."""
    rng = np.random.default_rng(seed)
    occ = np.zeros((48, 64), dtype=bool)
    occ[rng.integers(0, 48, 6), :] = rng.random((6, 64)) < 0.7
    yy, xx = np.mgrid[0:48, 0:64]
    cost = (0.5 + 0.5 * np.sin(xx / rng.uniform(3, 9)) * np.cos(yy / rng.uniform(3, 9))).astype(np.float32)
    rm = build_roadmap(occ, cost, nodes=300, seed=seed, k=10)
    free = np.argwhere(~occ)
    a, b = free[rng.choice(len(free), 2, replace=False)]
    result = rm.query((a[1] + 0.5, a[0] + 0.5), (b[1] + 0.5, b[0] + 0.5))
    assume(result.success and len(result.path) > 6)
    path = result.path
    np.testing.assert_allclose(shortcut_path(path, occ, cost), reference_shortcut(path, occ, cost), rtol=0, atol=0)


def test_shortcut_straightens_a_zigzag_in_open_space():
    occ = np.zeros((20, 20), dtype=bool)
    path = np.array([[1.5, 1.5], [4.5, 8.5], [7.5, 2.5], [12.5, 10.5], [18.5, 18.5]])
    out = shortcut_path(path, occ)
    np.testing.assert_array_equal(out, path[[0, -1]])


def test_shortcut_goes_around_a_wall_not_through_it():
    occ = np.zeros((20, 20), dtype=bool)
    occ[0:15, 10] = True
    path = np.array([[2.5, 2.5], [5.5, 17.5], [15.5, 17.5], [17.5, 2.5]])
    out = shortcut_path(path, occ)
    _assert_free(occ, out)
    assert len(out) >= 3


def test_shortcut_refuses_a_cheaper_length_through_costly_cells():
    occ = np.zeros((20, 20), dtype=bool)
    cost = np.zeros((20, 20), np.float32)
    cost[0:15, 9:11] = 1.0                       # a costly band with a cheap way round below
    path = np.array([[2.5, 2.5], [5.5, 17.5], [15.5, 17.5], [17.5, 2.5]])
    out = shortcut_path(path, occ, cost)
    assert _cost(out, cost) <= _cost(path, cost)
    assert cost[np.floor(out[:, 1]).astype(int), np.floor(out[:, 0]).astype(int)].max() == 0.0
    # Without the cost map the straight line is taken.
    np.testing.assert_array_equal(shortcut_path(path, occ), path[[0, -1]])


def test_smoothing_moves_a_waypoint_off_a_wall_corner():
    occ = np.zeros((30, 30), dtype=bool)
    occ[0:20, 14:16] = True
    # Hugs the wall's end, after a detour the shortcut removes: the smoothing may spend what
    # that saved (never more, so that the refined path costs no more than the input).
    path = np.array([[5.5, 5.5], [2.5, 14.5], [13.9, 20.1], [16.1, 20.1], [25.5, 5.5]])
    refiner = PathRefiner(occ)
    _assert_free(occ, path)
    out = refiner.refine(path, smooth=True, clearance=2.0)
    _assert_free(occ, out)
    corner = np.array([[14.0, 20.0], [16.0, 20.0]])

    def clearance(pts):
        return min(np.hypot(*(p - c)) for p in pts[1:-1] for c in corner)

    assert clearance(out) > clearance(path)
    assert len(out) > len(path)                 # the corner was rounded


def test_refine_path_checks_its_input():
    occ = np.zeros((10, 10), dtype=bool)
    occ[5, :] = True
    with pytest.raises(ParameterError, match="collides"):
        refine_path(np.array([[1.5, 1.5], [1.5, 8.5]]), occ, None)
    with pytest.raises(PointError):
        refine_path(np.array([[1.5, 5.5], [1.5, 8.5]]), occ, None)
    with pytest.raises(ParameterError, match="finite"):
        refine_path(np.array([[1.5, np.nan], [1.5, 2.5]]), occ, None)
    with pytest.raises(ParameterError, match="clearance"):
        refine_path(np.array([[1.5, 1.5], [3.5, 2.5]]), occ, None, clearance=-1)


def test_refine_path_is_deterministic_and_keeps_a_two_point_path():
    occ = np.zeros((16, 16), dtype=bool)
    occ[4:12, 8] = True
    path = np.array([[2.5, 8.5], [8.5, 13.5], [14.5, 8.5]])
    a = refine_path(path, occ, None, smooth=True)
    b = refine_path(path, occ, None, smooth=True)
    np.testing.assert_array_equal(a, b)
    two = np.array([[2.5, 2.5], [14.5, 2.5]])
    np.testing.assert_array_equal(refine_path(two, occ, None, smooth=True), two)


@st.composite
def segments_on_a_map(draw):
    """(occupancy, cost, p0, p1): segments on a small random map, their end points often on
    grid lines, cell centres or corners (where the closed-square contacts lie)."""
    occ = draw(grid_strategy(min_size=4, max_size=12, max_density=0.4))
    h, w = occ.shape
    rng = np.random.default_rng(draw(st.integers(0, 10_000)))
    n = draw(st.integers(1, 30))
    pts = rng.uniform(0.0, 1.0, size=(2 * n, 2)) * [w, h]
    snap = rng.integers(0, 4, size=(2 * n, 2))
    pts = np.where(snap == 1, np.floor(pts), pts)                      # on a grid line
    pts = np.where(snap == 2, np.floor(pts) + 0.5, pts)                # a cell centre
    pts = np.minimum(pts, [w - 1e-6, h - 1e-6])
    cost = (rng.random(occ.shape) ** 2).astype(np.float32)
    return occ, cost, pts[:n], pts[n:]


@settings(max_examples=150, deadline=None)
@given(segments_on_a_map())
def test_measure_free_equals_the_exact_test(case):
    """measure() decides collisions from its one cell traversal (the exact break-point test
    only near grid lines): the same answers as the exact test and the rational reference."""
    from igprm.planning.collision import exact_free

    occ, cost, p0, p1 = case
    refiner = PathRefiner(occ, cost)
    free, weight, _ = refiner.measure(p0, p1)
    assert np.array_equal(free, exact_free(refiner.maps, p0, p1))
    assert np.array_equal(free, [ref_segment_free(occ, a, b) for a, b in zip(p0, p1)])
    assert np.allclose(weight, edge_weights(p0, p1, cost), rtol=1e-12, atol=1e-12)


def _tries_one_by_one(refiner, base, shift, a, b, room, replaced):
    """The tries of PathRefiner._tries tested one after another (the reference)."""
    h, w = refiner.occupancy.shape
    chosen = np.full((len(base), 2), np.nan)
    todo = np.ones(len(base), dtype=bool)
    shift = shift.copy()
    for _ in range(3):
        k = np.flatnonzero(todo)
        if len(k) == 0:
            break
        q = base[k] + shift[k]
        on_map = (q[:, 0] >= 0) & (q[:, 0] < w) & (q[:, 1] >= 0) & (q[:, 1] < h)
        q = np.where(on_map[:, None], q, base[k])
        old = [a[k], base[k], b[k]] if replaced else [a[k], b[k]]
        ok = refiner._accept(old, [a[k], q, b[k]], room, on_map)
        chosen[k[ok]] = q[ok]
        todo[k[ok]] = False
        shift[k] /= 2.0
    return chosen


@settings(max_examples=80, deadline=None)
@given(planned(), st.floats(0.0, 3.0), st.booleans(), st.integers(0, 1000))
def test_tries_measured_together_equal_tries_one_by_one(case, room0, replaced, seed):
    """The smoothing measures a move's three tries in one call and spends the room try by
    try: the same points accepted and the same room left as testing them in turn."""
    occ, cost, path = case
    refiner = PathRefiner(occ, cost)
    rng = np.random.default_rng(seed)
    k = np.arange(1, len(path) - 1, 2)
    a, base, b = path[k - 1], path[k], path[k + 1]
    if not replaced:
        base = a + rng.uniform(0.2, 0.8, size=(len(k), 1)) * (b - a)
    shift = rng.normal(0.0, 1.5, size=base.shape)
    room_a, room_b = [room0], [room0]
    together = refiner._tries(base, shift, a, b, room_a, replaced)
    one_by_one = _tries_one_by_one(refiner, base, shift, a, b, room_b, replaced)
    assert np.array_equal(together, one_by_one, equal_nan=True)
    assert room_a == room_b


@settings(max_examples=60, deadline=None)
@given(planned(), st.sampled_from([1.0, 2.0, 3.0]))
def test_refinement_reading_cells_on_demand_equals_the_whole_map_tables(case, clearance):
    """Above LAZY_TABLE_CELLS the refiner reads the cells it needs instead of building
    whole-map tables: the same refined path."""
    import igprm.planning.smoothing as smoothing

    occ, cost, path = case
    table = PathRefiner(occ, cost)
    tables = table.refine(path, smooth=True, clearance=clearance)
    assert cost is None or table._low is not None
    with pytest.MonkeyPatch.context() as m:
        m.setattr(smoothing, "LAZY_TABLE_CELLS", 0)
        refiner = PathRefiner(occ, cost)
        lazy = refiner.refine(path, smooth=True, clearance=clearance)
        assert refiner._low is None and not refiner._near
    np.testing.assert_array_equal(lazy, tables)


@settings(max_examples=40, deadline=None)
@given(grid_strategy(min_size=4, max_size=20, max_density=0.3), st.integers(0, 10_000),
       st.sampled_from([0.5, 1.0, 2.0, 3.0]))
def test_near_wall_flags_and_cost_bounds_read_on_demand_equal_the_tables(occ, seed, clearance):
    import igprm.planning.smoothing as smoothing

    rng = np.random.default_rng(seed)
    cost = rng.random(occ.shape).astype(np.float32)
    h, w = occ.shape
    points = rng.random((50, 2)) * [w, h]
    cells = rng.integers(0, h * w, 50)
    table = PathRefiner(occ, cost)
    want = table._near_walls(points, clearance), table._low_excess(cells)
    assert table._low is not None and table._near
    with pytest.MonkeyPatch.context() as m:
        m.setattr(smoothing, "LAZY_TABLE_CELLS", 0)
        lazy = PathRefiner(occ, cost)
        got = lazy._near_walls(points, clearance), lazy._low_excess(cells)
    np.testing.assert_array_equal(got[0], want[0])
    np.testing.assert_array_equal(got[1], want[1])
