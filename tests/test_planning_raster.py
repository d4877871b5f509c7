"""planning.raster: the numpy versions equal scipy.ndimage's (3 x 3 dilation and minimum,
chessboard distance, 4-connected labels), which a fresh ``igprm plan`` does not import."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

from igprm.planning.raster import dilate3, min3, numpy_chessboard_distance, numpy_label4
from test_planning_reference import grid_strategy


@settings(max_examples=150, deadline=None)
@given(grid_strategy(min_size=1, max_size=24, max_density=0.6))
def test_numpy_raster_operations_equal_ndimage(mask):
    np.testing.assert_array_equal(dilate3(mask), ndimage.maximum_filter(mask, size=3, mode="constant", cval=False))
    labels, count = numpy_label4(mask)
    ref, ref_count = ndimage.label(mask)
    assert count == ref_count
    np.testing.assert_array_equal(labels, ref)
    if mask.any():
        np.testing.assert_array_equal(numpy_chessboard_distance(mask),
                                      ndimage.distance_transform_cdt(~mask, metric="chessboard"))


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 20), st.integers(1, 20), st.integers(0, 10_000))
def test_min3_equals_the_minimum_filter(h, w, seed):
    values = np.random.default_rng(seed).random((h, w)).astype(np.float32)
    np.testing.assert_array_equal(min3(values), ndimage.minimum_filter(values, size=3, mode="nearest"))


def test_a_building_map_gives_the_same_distances_and_labels():
    from igprm.mapio import bundled_map_path, load_map

    occ = load_map(bundled_map_path("willow-full-0.05")).occupancy[::2, ::2]
    near = dilate3(occ)
    np.testing.assert_array_equal(numpy_chessboard_distance(near),
                                  ndimage.distance_transform_cdt(~near, metric="chessboard"))
    labels, count = numpy_label4(~occ)
    ref, ref_count = ndimage.label(~occ)
    assert count == ref_count
    np.testing.assert_array_equal(labels, ref)
