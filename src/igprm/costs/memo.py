"""Predicted cost maps kept per process, so that a new sentence re-uses the map's work.

A cost network sees a request only through its conditioning vector (for the building
model, the code of the reading's fields: 27 intents), and the map only through its input
channels. Two sentences read alike on one map ("go carefully", "take it slowly please",
or "stay out of the kitchen" then "stay out of the lab", whose places are composed after
the prediction) therefore get the same prediction, bit for bit: it is computed once per
(network fingerprint, input channels, vector, tiling) and kept in a bounded store
(:class:`igprm.kept.KeptStore`, :data:`MEMO_BYTES` in all). A kept prediction is the one
a fresh process computes (tested). Networks without a fingerprint are not remembered.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from igprm.kept import KeptStore, content_key

#: Bytes of cost maps kept in all (a Willow-size working map at 0.1 m/px is 1.1 MB).
MEMO_BYTES = 256 * 2**20

_kept: KeptStore[np.ndarray] = KeptStore(MEMO_BYTES, lambda a: a.nbytes)


def input_key(network: Any, channels: np.ndarray, vector: np.ndarray, *settings: Any) -> bytes | None:
    """The content key of a prediction: the network's fingerprint, its float32 input
    ``channels`` (C, H, W), conditioning ``vector`` (d,) and ``settings`` (tile, margin);
    None for a network without a fingerprint."""
    fingerprint = getattr(network, "fingerprint", None)
    if not isinstance(fingerprint, str):
        return None
    return content_key("prediction", fingerprint, np.asarray(channels, dtype=np.float32),
                       np.asarray(vector, dtype=np.float32), settings)


def remembered(key: bytes | None, compute: Callable[[], np.ndarray]) -> np.ndarray:
    """The prediction kept under ``key`` (:func:`input_key`), or ``compute()``'s, kept.
    Returns a copy the caller may change."""
    if key is None:
        return compute()
    return _kept.get_or_compute(key, lambda: _read_only(compute())).copy()


def _read_only(values: np.ndarray) -> np.ndarray:
    values.flags.writeable = False
    return values


def forget() -> None:
    """Drop every kept prediction (benchmarks of the cold path; tests)."""
    _kept.clear()
