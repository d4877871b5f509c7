"""Predicted cost maps kept per process, so that a new sentence re-uses the map's work.

A cost network sees a request only through its conditioning vector (for the building
model, the code of the reading's fields: 27 intents), and the map only through its input
channels. Two sentences read alike on one map ("go carefully", "take it slowly please",
or "stay out of the kitchen" then "stay out of the lab", whose places are composed after
the prediction) therefore get the same prediction, bit for bit: it is computed once per
(network, input channels, vector, tiling) and kept in a bounded store (least recently used
first out, :data:`MEMO_BYTES` in all). A result never depends on what was asked before:
a kept prediction is the one a fresh process computes (tested).
"""

from __future__ import annotations

import hashlib
import logging
import threading
import weakref
from collections import OrderedDict
from typing import Any, Callable

import numpy as np

logger = logging.getLogger(__name__)

#: Bytes of cost maps kept in all (a Willow-size working map at 0.1 m/px is 1.1 MB).
MEMO_BYTES = 256 * 2**20

_lock = threading.Lock()
#: (id of the network, input key) -> (weak reference to the network, read-only cost map).
_kept: "OrderedDict[tuple[int, bytes], tuple[weakref.ref[Any], np.ndarray]]" = OrderedDict()


def input_key(channels: np.ndarray, vector: np.ndarray, *extra: Any) -> bytes:
    """A digest of what a network's prediction depends on: its float32 input ``channels``
    (C, H, W), its conditioning ``vector`` (d,) and ``extra`` settings (tile, margin)."""
    h = hashlib.blake2b(digest_size=20)
    c = np.ascontiguousarray(channels, dtype=np.float32)
    h.update(repr((c.shape, extra)).encode())
    h.update(np.ascontiguousarray(vector, dtype=np.float32).tobytes())
    h.update(c.tobytes())
    return h.digest()


def remembered(network: Any, key: bytes, compute: Callable[[], np.ndarray]) -> np.ndarray:
    """The prediction of ``network`` under ``key`` (:func:`input_key`): kept, or computed by
    ``compute()`` and kept. Returns a copy the caller may change. A network that cannot
    be weakly referenced is not remembered."""
    try:
        ref = weakref.ref(network)
    except TypeError:
        return compute()
    slot = (id(network), key)
    with _lock:
        entry = _kept.get(slot)
        if entry is not None and entry[0]() is network:
            _kept.move_to_end(slot)
            logger.debug("cost map re-used (same network input on this map)")
            return entry[1].copy()
    out = compute()
    kept = np.array(out, copy=True)
    kept.flags.writeable = False
    if kept.nbytes <= MEMO_BYTES:
        with _lock:
            _kept[slot] = (ref, kept)
            _kept.move_to_end(slot)
            held = sum(a.nbytes for r, a in _kept.values() if r() is not None)
            for old in [s for s, (r, _) in _kept.items() if r() is None]:
                del _kept[old]                      # its network is gone
            while held > MEMO_BYTES and _kept:
                _, (_, dropped) = _kept.popitem(last=False)
                held -= dropped.nbytes
    return out


def forget() -> None:
    """Drop every kept prediction (benchmarks of the cold path; tests)."""
    with _lock:
        _kept.clear()
