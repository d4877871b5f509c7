"""Bridge-test narrow-passage sampling."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from igprm.errors import ParameterError
from igprm.planning.roadmap import build_roadmap
from igprm.planning.sampling import bridge_nodes
from test_planning_reference import grid_strategy


def door_map() -> np.ndarray:
    """A 40 x 40 map split by a 2 px wall (columns 20-21) with a 1 px door at row 13."""
    occ = np.zeros((40, 40), dtype=bool)
    occ[:, 20:22] = True
    occ[13, 20:22] = False
    return occ


def test_bridge_nodes_land_in_the_one_pixel_door():
    occ = door_map()
    pts = bridge_nodes(occ, 20, np.random.default_rng(0))
    assert 5 <= len(pts) <= 20
    # The wall is convex but for the door, so a bridge's midpoint can only be in the door.
    np.testing.assert_array_equal(np.floor(pts[:, 1]), 13)
    assert np.all((pts[:, 0] >= 20) & (pts[:, 0] < 22))


def test_bridge_nodes_make_the_door_roadmap_connect_more_often():
    occ = door_map()
    start, goal = (4.5, 30.5), (35.5, 30.5)
    plain = sum(build_roadmap(occ, None, nodes=30, policy="prm", seed=s).query(start, goal).success
                for s in range(20))
    bridged = sum(build_roadmap(occ, None, nodes=30, policy="prm", seed=s, bridge_fraction=0.1)
                  .query(start, goal).success for s in range(20))
    assert bridged == 20 and plain < 20


@settings(max_examples=60, deadline=None)
@given(grid_strategy(min_size=3, max_size=16, max_density=0.6), st.integers(0, 10_000), st.integers(0, 30))
def test_bridge_nodes_are_in_free_cells_and_repeat_for_a_seed(occ, seed, n):
    a = bridge_nodes(occ, n, np.random.default_rng(seed))
    b = bridge_nodes(occ, n, np.random.default_rng(seed))
    np.testing.assert_array_equal(a, b)
    assert len(a) <= n
    if len(a):
        h, w = occ.shape
        assert np.all((a[:, 0] >= 0) & (a[:, 0] < w) & (a[:, 1] >= 0) & (a[:, 1] < h))
        assert not occ[a[:, 1].astype(int), a[:, 0].astype(int)].any()


def test_bridge_options_are_checked():
    occ = door_map()
    with pytest.raises(ParameterError, match="sigma"):
        bridge_nodes(occ, 3, np.random.default_rng(0), sigma=0)
    with pytest.raises(ParameterError, match="bridge_fraction"):
        build_roadmap(occ, None, policy="prm", nodes=10, bridge_fraction=1.5)
    assert bridge_nodes(np.zeros((5, 5), bool), 4, np.random.default_rng(0)).shape == (0, 2)
