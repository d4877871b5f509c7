"""Edge weights: length for PRM; for IG-PRM the cost integral over every cell a segment
passes, each cell charged for at least ``step`` px."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from igprm.errors import ParameterError
from igprm.metrics import path_cells
from igprm.planning.edgecost import (DEFAULT_FLOOR, DEFAULT_STEP, check_floor_step, edge_cost, edge_weights,
                                     segment_cells, segment_weight)


def _ref_cells(p0, p1, shape=(10**9, 10**9)):
    """Reference traversal: every grid line crossed (found by scanning all lines), the
    pieces between consecutive crossings, cells by the point convention (floor) of the
    crossing points and of the piece midpoints, as metrics.path_cells collects them.
    Returns {(row, col): length in px inside the cell}."""
    (x0, y0), (x1, y1) = p0, p1
    length = math.hypot(x1 - x0, y1 - y0)
    ts = [0.0, 1.0]
    for a0, a1 in ((x0, x1), (y0, y1)):
        if a1 != a0:
            for k in range(int(math.floor(min(a0, a1))) - 1, int(math.floor(max(a0, a1))) + 2):
                with np.errstate(over="ignore"):
                    t = (k - a0) / (a1 - a0)
                if 0.0 <= t <= 1.0:
                    ts.append(t)
    ts.sort()
    out: dict[tuple[int, int], float] = {}

    def point(t):
        return x0 + t * (x1 - x0), y0 + t * (y1 - y0)

    def cell(x, y):  # the cell a point lies in; a point that rounds onto the far edge stays on the map
        return min(math.floor(y), shape[0] - 1), min(math.floor(x), shape[1] - 1)

    for t in ts:
        out.setdefault(cell(*point(t)), 0.0)
    for ta, tb in zip(ts[:-1], ts[1:]):
        key = cell(*point(0.5 * (ta + tb)))
        out[key] = out.get(key, 0.0) + (tb - ta) * length
    return out


def _ref_weight(p0, p1, cost, floor, step):
    """The documented rule, cell by cell, on the reference traversal."""
    length = math.hypot(p1[0] - p0[0], p1[1] - p0[1])
    if length == 0:
        return 0.0
    base = float(cost.min())
    extra = sum((float(cost[r, c]) - base) * max(l, step) for (r, c), l in _ref_cells(p0, p1, cost.shape).items())
    return (floor + base) * length + extra


def _on_grid_line(a, b) -> bool:
    """Whether the segment a -> b lies on a grid line (x or y constant and integral)."""
    (x0, y0), (x1, y1) = a, b
    return (x0 == x1 and float(x0).is_integer()) or (y0 == y1 and float(y0).is_integer())


def _near_corner_cells(a, b, tol=1e-9):
    """The four cells around every grid corner the segment a -> b passes within ``tol`` px of."""
    out = set()
    (x0, y0), (x1, y1) = a, b
    if x1 != x0:
        for k in range(math.ceil(min(x0, x1)), math.floor(max(x0, x1)) + 1):
            y = y0 + (k - x0) / (x1 - x0) * (y1 - y0)
            j = round(y)
            if abs(y - j) <= tol:
                out |= {(j - 1, k - 1), (j - 1, k), (j, k - 1), (j, k)}
    return out


@st.composite
def segments_on(draw, h: int = 8, w: int = 9, count: int = 12, quantum: int | None = None):
    """(E, 2) start and end points on an h x w map; multiples of 1/quantum, or any floats."""
    def coord(size):
        if quantum is None:
            return st.floats(0, size, exclude_max=True, allow_nan=False)
        return st.integers(0, size * quantum - 1).map(lambda i: i / quantum)

    pts = draw(st.lists(st.tuples(coord(w), coord(h), coord(w), coord(h)), min_size=1, max_size=count))
    arr = np.array(pts, dtype=np.float64)
    return arr[:, :2], arr[:, 2:]


@settings(max_examples=150, deadline=None)
@given(segments_on(), st.integers(0, 2**31), st.floats(0, 0.2), st.sampled_from([0.1, 0.5, 1.0]))
def test_vectorised_weights_equal_the_cell_by_cell_reference(segs, seed, floor, step):
    p0, p1 = segs
    cost = np.random.default_rng(seed).random((8, 9)).astype(np.float32)
    got = edge_weights(p0, p1, cost, floor=floor, step=step)
    want = [_ref_weight(a, b, cost, floor, step) for a, b in zip(p0, p1)]
    # A pass within GRID_EPS of a grid corner counts as through it (the reference would
    # charge the corner cell that rounding clips by 1e-16 px): compare elsewhere.
    # A segment running along a grid line touches the cells on both sides, which the
    # midpoint reference cannot tell apart: compare elsewhere too.
    generic = [i for i, (a, b) in enumerate(zip(p0, p1))
               if not _near_corner_cells(a, b, 1e-8) and not _on_grid_line(a, b)]
    np.testing.assert_allclose(got[generic], np.array(want)[generic], rtol=1e-9, atol=1e-12)
    length = np.hypot(*(p1 - p0).T)
    assert np.all(got >= (floor + cost.min()) * length - 1e-12)
    # The prepared form with the flat-region quick accept gives the same numbers.
    np.testing.assert_allclose(edge_cost(cost, floor=floor, step=step).weights(p0, p1), got, rtol=1e-12, atol=1e-12)


@settings(max_examples=150, deadline=None)
@given(st.one_of(segments_on(), segments_on(quantum=4), segments_on(quantum=2)))
def test_segment_cells_are_the_cells_path_cells_reports(segs):
    # Quarter and half pixels put segments through cell centres, grid lines and corners.
    # Through a corner, path_cells may also list a corner cell that its rounding clips by
    # ~1e-16 px; the traversal counts a pass within 1e-9 px as through the corner.
    p0, p1 = segs
    seg, rows, cols, lengths = segment_cells(p0, p1, (8, 9))
    for i, (a, b) in enumerate(zip(p0, p1)):
        mine = list(zip(rows[seg == i].tolist(), cols[seg == i].tolist()))
        assert len(mine) == len(set(mine))                      # each cell once
        theirs = set(map(tuple, path_cells(np.stack([a, b])).tolist()))
        assert set(mine) <= theirs and theirs - set(mine) <= _near_corner_cells(a, b)
        assert lengths[seg == i].sum() == pytest.approx(np.hypot(*(b - a)), abs=1e-9)
        assert np.all(lengths[seg == i] >= -1e-12)
    # On generic segments (no corner within 1e-9 px) the two agree exactly.
    generic = [i for i, (a, b) in enumerate(zip(p0, p1)) if not _near_corner_cells(a, b)]
    for i in generic:
        mine = set(zip(rows[seg == i].tolist(), cols[seg == i].tolist()))
        assert mine == set(map(tuple, path_cells(np.stack([p0[i], p1[i]])).tolist()))


def test_diagonal_through_corners_is_charged_the_same_both_ways():
    # t at x = 2 is 0.12, not a binary fraction: t * dy lands within 1e-16 of y = 2.
    cost = np.random.default_rng(0).random((8, 9))
    a, b = np.array([[1.25, 1.25]]), np.array([[7.5, 7.5]])
    assert edge_weights(a, b, cost)[0] == pytest.approx(edge_weights(b, a, cost)[0], rel=1e-12)
    _, rows, cols, _ = segment_cells(a, b, (8, 9))
    assert list(zip(rows.tolist(), cols.tolist())) == [(i, i) for i in range(1, 8)]


@settings(max_examples=150, deadline=None)
@given(st.one_of(segments_on(count=4), segments_on(count=4, quantum=4)), st.integers(0, 2**31),
       st.sampled_from([0.0, 0.02, 0.3]), st.sampled_from([0.25, 0.5, 2.0]))
def test_scalar_segment_weight_matches_and_direction_does_not_matter(segs, seed, floor, step):
    p0, p1 = segs
    cost = np.random.default_rng(seed).random((8, 9))
    want = edge_weights(p0, p1, cost, floor=floor, step=step)
    back = edge_weights(p1, p0, cost, floor=floor, step=step)
    np.testing.assert_allclose(back, want, rtol=1e-12, atol=1e-12)
    for (x0, y0), (x1, y1), w in zip(p0, p1, want):
        assert segment_weight(x0, y0, x1, y1, cost, floor=floor, step=step) == pytest.approx(w, rel=1e-12, abs=1e-12)


@settings(max_examples=60, deadline=None)
@given(segments_on(), st.sampled_from([0.0, 0.25, 1.0]), st.floats(0, 0.2))
def test_constant_cost_weighs_exactly_in_proportion_to_length(segs, level, floor):
    p0, p1 = segs
    got = edge_weights(p0, p1, np.full((8, 9), level, np.float32), floor=floor)
    np.testing.assert_array_equal(got, (floor + float(np.float32(level))) * np.hypot(*(p1 - p0).T))


def test_prm_weights_are_lengths_and_zero_length_costs_nothing():
    p0 = np.array([[0.5, 0.5], [1.0, 1.0]])
    p1 = np.array([[3.5, 4.5], [1.0, 1.0]])
    np.testing.assert_allclose(edge_weights(p0, p1), [5.0, 0.0])
    cost = np.zeros((6, 6), np.float32)
    cost[1, 1] = 1.0
    assert edge_weights(p0, p1, cost)[1] == 0.0
    assert segment_weight(1.0, 1.0, 1.0, 1.0, cost) == 0.0
    assert edge_weights(np.zeros((0, 2)), np.zeros((0, 2)), cost).shape == (0,)


def test_clipping_a_costly_corner_is_charged_for_step():
    cost = np.zeros((4, 4), np.float32)
    cost[1, 1] = 1.0                                  # the square [1, 2] x [1, 2]
    # The line x + y = 2.01 cuts a 0.007 px sliver off the cell's top-left corner.
    w = edge_weights(np.array([[0.01, 2.0]]), np.array([[2.0, 0.01]]), cost, floor=DEFAULT_FLOOR)
    length = math.hypot(1.99, 1.99)
    assert w[0] == pytest.approx(DEFAULT_FLOOR * length + DEFAULT_STEP)
    # Passing 0.01 px outside it costs only the length.
    w = edge_weights(np.array([[0.0, 1.99]]), np.array([[1.99, 0.0]]), cost, floor=DEFAULT_FLOOR)
    assert w[0] == pytest.approx(DEFAULT_FLOOR * math.hypot(1.99, 1.99))


def test_crossing_a_costly_band_costs_its_width():
    cost = np.zeros((1, 20), dtype=np.float32)
    cost[0, 8:10] = 1.0                               # 2 px wide band of cost 1
    w = edge_weights(np.array([[0.0, 0.5]]), np.array([[20.0 - 1e-9, 0.5]]), cost, floor=DEFAULT_FLOOR)
    assert w[0] == pytest.approx(20 * DEFAULT_FLOOR + 2.0, abs=1e-6)
    # The default floor makes those 2 px outweigh a 60 px detour in cost-free space.
    assert 2.0 > 60 * DEFAULT_FLOOR


def test_moves_between_cell_centres():
    cost = np.array([[0.2, 0.4], [0.6, 0.8]], np.float32).astype(np.float64)
    f, base = 0.02, 0.2
    # Axis move: half a pixel in each cell.
    assert edge_weights(np.array([[0.5, 0.5]]), np.array([[1.5, 0.5]]), cost, floor=f)[0] == pytest.approx(
        f + 0.5 * (0.2 + 0.4))
    # Down-right diagonal through the corner (1, 1): the corner's cell is the end cell.
    diag = edge_weights(np.array([[0.5, 0.5]]), np.array([[1.5, 1.5]]), cost, floor=f)[0]
    assert diag == pytest.approx(math.sqrt(2) * (f + 0.5 * (0.2 + 0.8)))
    # Up-right diagonal: the corner (1, 1) lies in cell (row 1, col 1), touched for `step`.
    anti = edge_weights(np.array([[0.5, 1.5]]), np.array([[1.5, 0.5]]), cost, floor=f)[0]
    assert anti == pytest.approx(math.sqrt(2) * (f + 0.5 * (0.6 + 0.4)) + DEFAULT_STEP * (0.8 - base))


def test_check_floor_step():
    assert check_floor_step(0, 0.5) == (0.0, 0.5)
    for floor, step, match in [(-0.1, 0.5, "floor"), (np.nan, 0.5, "floor"), (0.1, 0, "step"),
                               ("a", 0.5, "numbers")]:
        with pytest.raises(ParameterError, match=match):
            check_floor_step(floor, step)
