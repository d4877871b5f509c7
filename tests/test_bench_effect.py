"""The instruction-effect benchmark: its statistic on fixtures with known answers, and the
path measurements it rests on."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from igprm.bench.effect import clearance_held, crosses, effect_statistic, path_clearance
from igprm.envs.building import clearance_m
from igprm.experiments.wholemaps import far_pairs, synthetic_steps
from igprm.grid import Grid


def test_clearance_rule_boundaries():
    assert clearance_held(0.30, 0.10) and not clearance_held(0.29, 0.10)   # + 0.2 m dominates
    assert clearance_held(0.90, 0.60) and not clearance_held(0.89, 0.60)   # x 1.5 dominates
    assert clearance_held(0.2, 0.0) and not clearance_held(0.19, 0.0)


def test_statistic_on_a_known_fixture():
    e = lambda p10, length: {"p10": p10, "length": length}  # noqa: E731
    pairs = [
        # 2 wide x 2 rapid = 4 comparisons; clearance holds for 3 (0.3 vs 0.25 fails), length for 4
        {"wide": [e(1.0, 10.0), e(0.3, 10.0)], "rapid": [e(0.1, 9.0), e(0.25, 10.2)]},
        # 1 x 2: one rapid path missing -> 1 comparison (holds, but rapid is 5 % longer)
        {"wide": [e(0.8, 20.0)], "rapid": [None, e(0.2, 21.0)]},
    ]
    got = effect_statistic(pairs)
    assert got["comparisons"] == 5 and got["missing"] == 1
    assert got["clearance_held_frac"] == pytest.approx(4 / 5)
    assert got["rapid_not_longer_frac"] == pytest.approx(4 / 5)
    assert effect_statistic([]) == {"comparisons": 0, "missing": 0, "clearance_held_frac": None,
                                    "rapid_not_longer_frac": None}


@settings(max_examples=30, deadline=None)
@given(w=st.lists(st.floats(0, 3), min_size=1, max_size=4), r=st.lists(st.floats(0, 3), min_size=1, max_size=4))
def test_statistic_counts_every_combination(w, r):
    pairs = [{"wide": [{"p10": v, "length": 1.0} for v in w], "rapid": [{"p10": v, "length": 1.0} for v in r]}]
    got = effect_statistic(pairs)
    want = np.mean([clearance_held(a, b) for a in w for b in r])
    assert got["comparisons"] == len(w) * len(r)
    assert got["clearance_held_frac"] == pytest.approx(want)
    assert got["rapid_not_longer_frac"] == 1.0


def corridor(res: float = 0.1) -> Grid:
    """A 2.0 m wide, 10 m long corridor between 0.2 m walls (rows from the top)."""
    occ = np.ones((24, 104), dtype=bool)
    occ[2:22, 2:102] = False
    return Grid(occ, res)


def test_path_clearance_and_length_in_metres():
    g = corridor()
    clear = clearance_m(g.occupancy, g.resolution)
    centre = g.pixel_to_world(np.array([[5.5, 12.0], [95.5, 12.0]]))
    p10, length = path_clearance(centre, g, clear)
    assert length == pytest.approx(9.0)
    assert p10 == pytest.approx(1.0, abs=0.11)   # 10 px from the centre line to the wall cells
    hug = g.pixel_to_world(np.array([[5.5, 2.5], [95.5, 2.5]]))
    p10_hug, _ = path_clearance(hug, g, clear)
    assert p10_hug == pytest.approx(0.1, abs=1e-6)
    assert clearance_held(p10, p10_hug)


def test_crossing_a_mask_is_found_between_vertices():
    g = corridor()
    mask = np.zeros(g.shape, dtype=bool)
    mask[10:14, 50:52] = True
    path = g.pixel_to_world(np.array([[5.5, 12.0], [95.5, 12.0]]))  # vertices far from the mask
    assert crosses(path, g, mask)
    assert not crosses(g.pixel_to_world(np.array([[5.5, 4.0], [95.5, 4.0]])), g, mask)


def test_far_pairs_and_steps_are_valid_and_seeded():
    occ = np.ones((120, 200), dtype=bool)
    occ[2:118, 2:198] = False
    occ[60:62, 2:150] = True  # a wall with a gap on the right
    g = Grid(occ, 0.1)
    clear = clearance_m(occ, 0.1)
    pairs = far_pairs(g, clear, 8, np.random.default_rng(1))
    assert len(pairs) == 8
    assert [p[0].tolist() for p in pairs] == [p[0].tolist() for p in far_pairs(g, clear, 8, np.random.default_rng(1))]
    for s, t in pairs:
        assert np.hypot(*(s - t)) >= 8.0 - 1e-9
        for p in (s, t):
            col, row = (int(v) for v in np.floor(g.world_to_pixel(p)))
            assert not occ[row, col] and clear[row, col] >= 0.4
    steps = synthetic_steps(g, clear, np.random.default_rng(2))
    assert steps.any() and not (steps[occ] > 0).any()
    assert set(np.unique(steps).tolist()) <= {0.0, 0.5, 1.0}


@pytest.mark.slow
def test_bundled_building_model_separates_wide_from_rapid_on_a_real_map():
    from igprm.bench.effect import run_effect_benchmark

    out = run_effect_benchmark(maps=("avz",), pairs=3, steps=False)
    assert out["refusals"] == 0 and out["failures"] == 0 and out["comparisons"] == 27
    assert out["clearance_held_frac"] >= 0.85 and out["rapid_not_longer_frac"] >= 0.85
    assert out["readings"]["Keep to the wide corridors."]["passage"] == "wide"
