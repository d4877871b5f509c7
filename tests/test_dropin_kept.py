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
