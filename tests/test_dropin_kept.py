"""Roadmaps kept per process by what they are built from (igprm.dropin.build.kept_roadmap):
the same reading in other words re-uses the roadmap, anything else builds its own, and a
kept roadmap equals a fresh one."""

from __future__ import annotations

import numpy as np
import pytest

from igprm.costs import memo
from igprm.dropin import build_map_roadmap
from igprm.dropin.build import forget_roadmaps
from igprm.grid import Grid


@pytest.fixture()
def grid():
    forget_roadmaps()
    memo.forget()
    occ = np.zeros((60, 90), dtype=bool)
    occ[:, 40:42] = True
    occ[25:31, 40:42] = False                       # a door
    yield Grid(occ, 0.1)
    forget_roadmaps()
    memo.forget()


def test_the_same_reading_in_other_words_shares_one_roadmap(grid):
    a = build_map_roadmap(grid, "move carefully", cost_source="expert")
    b = build_map_roadmap(grid, "go carefully please", cost_source="expert")
    assert b.roadmap is a.roadmap
    assert b.instruction == "go carefully please"
    ra, rb = a.query((1.0, 1.0), (8.5, 5.5)), b.query((1.0, 1.0), (8.5, 5.5))
    assert ra.success
    np.testing.assert_array_equal(ra.path_pixels, rb.path_pixels)


def test_another_reading_seed_or_node_count_builds_its_own(grid):
    base = build_map_roadmap(grid, "move carefully", cost_source="expert")
    assert build_map_roadmap(grid, "take the wide corridors", cost_source="expert").roadmap is not base.roadmap
    assert build_map_roadmap(grid, "move carefully", cost_source="expert", seed=1).roadmap is not base.roadmap
    assert build_map_roadmap(grid, "move carefully", cost_source="expert", nodes=200).roadmap is not base.roadmap


def test_a_kept_roadmap_equals_a_fresh_build(grid):
    kept = build_map_roadmap(grid, "move carefully", cost_source="expert").roadmap
    forget_roadmaps()
    fresh = build_map_roadmap(grid, "move carefully", cost_source="expert").roadmap
    assert fresh is not kept
    for name in ("points", "edges", "weights"):
        np.testing.assert_array_equal(getattr(fresh, name), getattr(kept, name))


def test_a_place_avoided_carries_the_readings_roadmap_over():
    """"..., and avoid the kitchen" starts from the roadmap of the reading alone (kept) and
    checks again only what the blocked region changes; the path keeps out of it, and the
    same request fresh gives the same roadmap."""
    from test_dropin_places import GOAL, START, two_corridors

    from igprm.dropin import plan_on_map
    from igprm.regions import regions_from_masks

    forget_roadmaps()
    grid, masks = two_corridors()
    regions = regions_from_masks(masks, grid)
    plain = build_map_roadmap(grid, "move carefully", regions=regions, cost_source="expert", nodes=300, seed=3)
    avoid = build_map_roadmap(grid, "move carefully, and avoid the kitchen", regions=regions, cost_source="expert",
                              nodes=300, seed=3)
    assert avoid.roadmap is not plain.roadmap and avoid.roadmap.n_nodes <= plain.roadmap.n_nodes
    kept_points = {tuple(p) for p in plain.roadmap.points}
    assert sum(tuple(p) in kept_points for p in avoid.roadmap.points) >= 0.8 * avoid.roadmap.n_nodes
    result = plan_on_map(grid, START, GOAL, "move carefully, and avoid the kitchen", regions=regions, pixels=True,
                         cost_source="expert", nodes=300, seed=3)
    assert result.success
    cells = np.floor(result.path_pixels).astype(int)
    assert not masks["kitchen"][cells[:, 1], cells[:, 0]].any()
    forget_roadmaps()
    fresh = build_map_roadmap(grid, "move carefully, and avoid the kitchen", regions=regions, cost_source="expert",
                              nodes=300, seed=3)
    np.testing.assert_array_equal(fresh.roadmap.points, avoid.roadmap.points)
    np.testing.assert_array_equal(fresh.roadmap.edges, avoid.roadmap.edges)
    forget_roadmaps()
