"""Roadmap repair: bridges through one-pixel gaps, nodes only in free cells, same budget,
deterministic; grid joins of query points that see no node."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from igprm.errors import ParameterError
from igprm.metrics import path_success
from igprm.planning.edgecost import edge_weights
from igprm.planning.gridgraph import grid_edges
from igprm.planning.roadmap import build_roadmap
from test_planning_reference import fine_path_free, grid_strategy, ref_segment_free


def gap_map(size: int = 40) -> np.ndarray:
    """Two rooms split by a 2 px wall with a 1 px door at a random-looking row."""
    occ = np.zeros((size, size), dtype=bool)
    occ[:, size // 2:size // 2 + 2] = True
    occ[size // 3, size // 2:size // 2 + 2] = False
    return occ


def test_a_one_pixel_door_is_bridged_for_every_seed():
    occ = gap_map()
    start, goal = (4.5, 30.5), (35.5, 30.5)
    plain = [build_roadmap(occ, None, nodes=40, policy="prm", seed=s).query(start, goal).success for s in range(20)]
    repaired = []
    for s in range(20):
        rm = build_roadmap(occ, None, nodes=40, policy="prm", seed=s, repair=True)
        res = rm.query(start, goal)
        repaired.append(res.success)
        assert rm.n_nodes == 40
        if res.success:
            assert fine_path_free(occ, res.path)
            samples = np.concatenate([a + np.linspace(0, 1, 200)[:, None] * (b - a)
                                      for a, b in zip(res.path[:-1], res.path[1:])])
            assert np.any(np.floor(samples[:, 1]) == 40 // 3)     # through the door row
    assert all(repaired)
    assert not all(plain)            # the fixture does defeat the plain roadmap


def test_igprm_bridges_the_cheap_door_instead_of_crossing_the_costly_wall():
    occ = np.zeros((40, 40), dtype=bool)
    cost = np.zeros((40, 40), np.float32)
    cost[:, 20:22] = 1.0            # a costly band (a step): passable but to be avoided
    cost[12, 20:22] = 0.0           # one cheap row through it
    start, goal = (4.5, 30.5), (35.5, 30.5)
    for s in range(10):
        res = build_roadmap(occ, cost, nodes=60, seed=s).query(start, goal)
        assert res.success and path_success(res.path, occ, cost, 0.5)


@settings(max_examples=60, deadline=None)
@given(grid_strategy(min_size=6, max_size=20, max_density=0.4), st.integers(0, 1000), st.booleans(),
       st.integers(4, 60))
def test_repair_adds_nodes_only_in_free_cells_keeps_the_budget_and_valid_edges(occ, seed, with_cost, nodes):
    assume(not occ.all())
    cost = (np.random.default_rng(seed).random(occ.shape) ** 2).astype(np.float32) if with_cost else None
    rm = build_roadmap(occ, cost, nodes=nodes, policy="igprm" if with_cost else "prm", seed=seed, k=5,
                       repair=True)
    assert rm.n_nodes <= nodes
    h, w = occ.shape
    p = rm.points
    assert np.all((p[:, 0] >= 0) & (p[:, 0] < w) & (p[:, 1] >= 0) & (p[:, 1] < h))
    assert not occ[p[:, 1].astype(int), p[:, 0].astype(int)].any()
    i, j = rm.edges.T if len(rm.edges) else (np.array([], int), np.array([], int))
    assert np.all(i < j) and len(set(zip(i.tolist(), j.tolist()))) == len(rm.edges)
    assert all(ref_segment_free(occ, rm.points[a], rm.points[b]) for a, b in rm.edges)
    expected = edge_weights(p[i], p[j], cost) if with_cost else np.hypot(*(p[j] - p[i]).T)
    np.testing.assert_allclose(rm.weights, expected)


def test_repair_joins_every_component_of_a_free_region_when_the_budget_allows():
    occ = gap_map(48)
    occ[:, 10] = True
    occ[30, 10] = False              # a second one-pixel door
    for s in range(5):
        rm = build_roadmap(occ, None, nodes=60, policy="prm", seed=s, repair=True)
        n = rm.n_nodes
        g = coo_matrix((np.ones(rm.n_edges), (rm.edges[:, 0], rm.edges[:, 1])), shape=(n, n))
        assert connected_components(g, directed=False)[0] == 1


def test_same_seed_same_repaired_roadmap_and_path():
    occ = gap_map()
    cost = np.zeros(occ.shape, np.float32)
    cost[5:9, :] = 0.8
    a = build_roadmap(occ, cost, nodes=50, seed=3)
    b = build_roadmap(occ, cost, nodes=50, seed=np.random.default_rng(3))
    for name in ("points", "edges", "weights"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    ra, rb = a.query((4.5, 30.5), (35.5, 30.5)), b.query((4.5, 30.5), (35.5, 30.5))
    np.testing.assert_array_equal(ra.path, rb.path)
    np.testing.assert_array_equal(a.query((4.5, 30.5), (35.5, 30.5)).path, ra.path)


def test_a_query_point_in_a_closet_is_joined_whatever_the_seed():
    occ = np.zeros((30, 30), dtype=bool)
    occ[4:14, 4:16] = True
    occ[5:13, 5:15] = False           # a closet, rows 5-12, cols 5-14 ...
    occ[13, 14] = False               # ... with a one-pixel door at the bottom right
    start, goal = (5.5, 5.5), (25.5, 25.5)
    assert ndimage.label(~occ)[0][5, 5] == ndimage.label(~occ)[0][25, 25]
    for s in range(10):
        res = build_roadmap(occ, None, nodes=25, policy="prm", seed=s, repair=True).query(start, goal)
        assert res.success and fine_path_free(occ, res.path)
    plain = [build_roadmap(occ, None, nodes=25, policy="prm", seed=s).query(start, goal).success for s in range(10)]
    assert not all(plain)


def test_grid_edges_link_the_four_connected_cells_without_corner_cutting():
    mask = np.array([[1, 0, 1],
                     [0, 1, 1],
                     [1, 1, 0]], dtype=bool)
    u, v, w = grid_edges(mask)
    pairs = {tuple(sorted(p)) for p in zip(u.tolist(), v.tolist())}
    assert (0, 4) not in pairs        # diagonal past two blocked side cells
    assert (4, 5) in pairs and (2, 5) in pairs and (4, 7) in pairs and (6, 7) in pairs
    assert (2, 4) not in pairs        # its side cell (row 0, col 1) is blocked
    assert set(np.round(w, 6)) <= {1.0, round(np.sqrt(2), 6)}


def test_repair_flag_is_checked():
    with pytest.raises(ParameterError, match="repair"):
        build_roadmap(np.zeros((8, 8), bool), None, policy="prm", nodes=5, repair="yes")


def _rooms(seed: int, size: int = 96) -> np.ndarray:
    """A grid of rooms with 1-2 px doors at random places (many roadmap components)."""
    rng = np.random.default_rng(seed)
    occ = np.zeros((size, size), dtype=bool)
    for k in range(12, size, 16):
        occ[k:k + 2, :] = True
        occ[:, k:k + 2] = True
    for k in range(12, size, 16):
        for j in range(0, size, 16):
            d = j + int(rng.integers(2, 12))
            occ[k:k + 2, d:d + int(rng.integers(1, 3))] = False
            occ[d:d + int(rng.integers(1, 3)), k:k + 2] = False
    return occ


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), nodes=st.integers(30, 200), with_cost=st.booleans())
def test_bridges_searched_in_growing_rounds_equal_one_search_over_whole_regions(seed, nodes, with_cost):
    """The rounds of growing reach (only around components still unjoined) find the bridges
    that one multi-source search over every broken region finds."""
    import igprm.planning.repair as repair
    import igprm.planning.roadmap as roadmap

    monkeypatch = pytest.MonkeyPatch()
    occ = _rooms(seed)
    cost = None
    if with_cost:
        rng = np.random.default_rng(seed + 1)
        cost = ndimage.gaussian_filter(rng.random(occ.shape), 3).astype(np.float32)
        cost = (cost - cost.min()) / max(float(np.ptp(cost)), 1e-9)
    calls = []
    real = repair.find_bridges

    def record(*args):
        out = real(*args)
        calls.append((args, out))
        return out

    with monkeypatch.context() as m:
        m.setattr(roadmap, "find_bridges", record)
        build_roadmap(occ, cost, nodes=nodes, policy="igprm" if with_cost else "prm", seed=seed, repair=True)
    assume(any(out.joined for _, out in calls))
    for args, rounds in calls:
        with monkeypatch.context() as m:
            m.setattr(repair, "_REACH_LIMIT", 0.0)          # the first round is whole regions
            whole = repair.find_bridges(*args)
        assert rounds.joined == whole.joined
        np.testing.assert_array_equal(rounds.points, whole.points)
        np.testing.assert_array_equal(rounds.edges, whole.edges)
        np.testing.assert_allclose(rounds.weights, whole.weights)
