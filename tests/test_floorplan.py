"""Procedural floor plans: invariants, determinism and bad input."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

from igprm.envs import floorplan
from igprm.envs.floorplan import generate_floorplan
from igprm.errors import DatasetError, IgprmError

_FOUR = ndimage.generate_binary_structure(2, 1)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), res=st.sampled_from([0.05, 0.1, 0.15]))
def test_plan_invariants(seed, res):
    plan = generate_floorplan(seed, resolution=res)
    occ, h = plan.occupancy, plan.step_height
    lo, hi = floorplan.SIZE_M
    assert lo / res - 1 <= occ.shape[0] <= hi / res + 1 and lo / res - 1 <= occ.shape[1] <= hi / res + 1
    # a closed building: the outer ring is wall
    assert occ[0].all() and occ[-1].all() and occ[:, 0].all() and occ[:, -1].all()
    # the free space is one 4-connected region, and most of the building is free
    _, n = ndimage.label(~occ, structure=_FOUR)
    assert n == 1
    assert (~occ).mean() > 0.4
    # steps lie on free floor only, with the documented heights
    assert set(np.unique(h).tolist()) <= {0.0, 0.5, 1.0}
    assert not (occ & (h > 0)).any()
    # corridors and doors have the documented widths (whole pixels: within half a pixel)
    half = res / 2 + 1e-9
    for width in plan.tags["corridors"]:
        assert floorplan.CORRIDOR_WIDTH_M[0] - half <= width <= floorplan.CORRIDOR_WIDTH_M[1] + half
    for width in plan.tags["doors"]:
        assert floorplan.DOOR_WIDTH_M[0] - half <= width <= floorplan.OPENING_WIDTH_M[1] + half
    assert plan.resolution == res


def test_same_seed_same_plan_and_seeds_differ():
    a, b, c = generate_floorplan(7), generate_floorplan(7), generate_floorplan(8)
    assert np.array_equal(a.occupancy, b.occupancy) and np.array_equal(a.step_height, b.step_height)
    assert a.tags == b.tags
    assert a.occupancy.shape != c.occupancy.shape or not np.array_equal(a.occupancy, c.occupancy)


def test_plans_vary_in_layout_features():
    plans = [generate_floorplan(s) for s in range(40)]
    assert sum(len(p.tags["corridors"]) > 0 for p in plans) >= 10
    assert sum(p.tags["steps"] > 0 for p in plans) >= 10
    assert sum(p.tags["clutter"] > 0 for p in plans) >= 10
    widths = [w for p in plans for w in p.tags["corridors"]]
    assert min(widths) < 1.3 and max(widths) > 2.5  # the whole documented range is used


@pytest.mark.parametrize("kwargs", [{"resolution": 0}, {"resolution": -0.1}, {"resolution": float("nan")},
                                    {"size_m": (5.0, 2.0)}, {"size_m": (0.0, 2.0)}, {"size_m": (0.3, 0.3)}])
def test_bad_arguments_raise_dataset_errors(kwargs):
    with pytest.raises(DatasetError):
        generate_floorplan(0, **kwargs)
    assert issubclass(DatasetError, IgprmError)
