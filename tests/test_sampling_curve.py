"""The Hilbert index of the sampler's curve order equals the plain masked-assignment form."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from igprm.planning.sampling import _hilbert_index


def reference(side: int, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    x, y = x.copy(), y.copy()
    d = np.zeros(x.shape, dtype=np.int64)
    s = side // 2
    while s > 0:
        rx = (x & s) > 0
        ry = (y & s) > 0
        d += s * s * ((3 * rx.astype(np.int64)) ^ ry.astype(np.int64))
        flip = ~ry & rx
        x[flip] = side - 1 - x[flip]
        y[flip] = side - 1 - y[flip]
        swap = ~ry
        x[swap], y[swap] = y[swap], x[swap]
        s //= 2
    return d


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 12), st.integers(1, 300), st.integers(0, 10_000))
def test_hilbert_index_equals_the_reference(bits, n, seed):
    side = 1 << bits
    rng = np.random.default_rng(seed)
    x, y = rng.integers(0, side, n, dtype=np.int64), rng.integers(0, side, n, dtype=np.int64)
    got = _hilbert_index(side, x, y)
    assert got.dtype == np.int64 and np.array_equal(got, reference(side, x, y))


def test_hilbert_index_is_a_permutation_of_the_grid():
    side = 64
    rows, cols = np.divmod(np.arange(side * side, dtype=np.int64), side)
    assert np.array_equal(np.sort(_hilbert_index(side, cols, rows)), np.arange(side * side))
