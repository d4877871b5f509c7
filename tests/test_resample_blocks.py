"""block_max (the working map's any-obstacle and layer rule) equals the plain reshaped
maximum it replaced, on any shape, factor, padding and dtype (NaN included)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from igprm.resample import _pad_blocks, block_max


def reference(arr: np.ndarray, down: int, pad_value: object = None) -> np.ndarray:
    if down == 1:
        return np.ascontiguousarray(arr)
    a = _pad_blocks(np.asarray(arr), down, pad_value)
    h, w = a.shape
    return np.ascontiguousarray(a.reshape(h // down, down, w // down, down).max(axis=(1, 3)))


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 40), st.integers(1, 40), st.integers(1, 5), st.sampled_from(["bool", "float32", "uint8"]),
       st.booleans(), st.integers(0, 10_000))
def test_block_max_equals_the_reshaped_maximum(h, w, down, dtype, padded, seed):
    rng = np.random.default_rng(seed)
    if dtype == "bool":
        arr, pad = rng.random((h, w)) > 0.6, True
    elif dtype == "uint8":
        arr, pad = rng.integers(0, 256, (h, w)).astype(np.uint8), np.uint8(7)
    else:
        arr, pad = rng.random((h, w)).astype(np.float32), np.float32(1.0)
        arr[rng.random((h, w)) < 0.05] = np.nan
    value = pad if padded else None
    got, want = block_max(arr, down, value), reference(arr, down, value)
    assert got.dtype == want.dtype and got.shape == want.shape and got.flags.c_contiguous
    assert np.array_equal(got, want, equal_nan=dtype == "float32")
