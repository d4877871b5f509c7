"""Results kept per process: a bounded, thread-safe store of values computed from content.

A :class:`KeptStore` maps a content key (:func:`content_key`: a digest of the arrays and
settings a result is computed from) to the result, least recently used first out beyond a
byte budget. Since the key names everything the result depends on, a kept result is the
one a fresh computation gives: what a caller gets never depends on what was asked before.
Used for the cost network's predictions (:mod:`igprm.costs.memo`) and the drop-in
planner's roadmaps (:mod:`igprm.dropin.build`).
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from typing import Callable, Generic, TypeVar

from igprm.hashing import content_key as content_key  # the keys; importable from here too

T = TypeVar("T")


class KeptStore(Generic[T]):
    """At most ``max_bytes`` of values (each counted as ``size(value)`` bytes), least
    recently used dropped first. A value larger than the budget is never kept."""

    def __init__(self, max_bytes: int, size: Callable[[T], int]) -> None:
        self.max_bytes = int(max_bytes)
        self._size = size
        self._lock = threading.Lock()
        self._items: OrderedDict[bytes, tuple[T, int]] = OrderedDict()
        self._held = 0

    def get(self, key: bytes) -> T | None:
        """The value kept under ``key`` (now the most recently used), or None."""
        with self._lock:
            item = self._items.get(key)
            if item is None:
                return None
            self._items.move_to_end(key)
            return item[0]

    def put(self, key: bytes, value: T) -> None:
        """Keep ``value`` under ``key``, dropping the least recently used beyond the budget."""
        nbytes = int(self._size(value))
        if nbytes > self.max_bytes:
            return
        with self._lock:
            old = self._items.pop(key, None)
            if old is not None:
                self._held -= old[1]
            self._items[key] = (value, nbytes)
            self._held += nbytes
            while self._held > self.max_bytes and self._items:
                _, (_, dropped) = self._items.popitem(last=False)
                self._held -= dropped

    def get_or_compute(self, key: bytes, compute: Callable[[], T]) -> T:
        """The value kept under ``key``, or ``compute()``'s, kept. Two threads missing the
        same key may both compute it (the same value); the store is not locked meanwhile."""
        found = self.get(key)
        if found is None:
            found = compute()
            self.put(key, found)
        return found

    def clear(self) -> None:
        """Drop every kept value."""
        with self._lock:
            self._items.clear()
            self._held = 0

    def __len__(self) -> int:
        return len(self._items)
