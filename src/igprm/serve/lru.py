"""A bounded, thread-safe least-recently-used store, and a cache that builds each missing
value once even when several threads ask for it together."""

from __future__ import annotations

import threading
from collections import OrderedDict
from typing import Callable, Generic, Hashable, TypeVar

from igprm.errors import ParameterError

K = TypeVar("K", bound=Hashable)
V = TypeVar("V")


class LRUStore(Generic[K, V]):
    """At most ``capacity`` values; adding one more drops the least recently used."""

    def __init__(self, capacity: int) -> None:
        if isinstance(capacity, bool) or not isinstance(capacity, int) or capacity < 1:
            raise ParameterError(f"capacity must be a positive integer, got {capacity!r}")
        self.capacity = capacity
        self._items: OrderedDict[K, V] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: K) -> V | None:
        """The value of ``key`` (marked as just used), or None."""
        with self._lock:
            if key not in self._items:
                return None
            self._items.move_to_end(key)
            return self._items[key]

    def put(self, key: K, value: V) -> None:
        """Store ``value`` under ``key``, dropping the oldest values above capacity."""
        with self._lock:
            self._items[key] = value
            self._items.move_to_end(key)
            while len(self._items) > self.capacity:
                self._items.popitem(last=False)

    def __contains__(self, key: object) -> bool:
        with self._lock:
            return key in self._items

    def __len__(self) -> int:
        with self._lock:
            return len(self._items)

    def keys(self) -> list[K]:
        """Keys from least to most recently used."""
        with self._lock:
            return list(self._items)


class BuildCache(Generic[K, V]):
    """An :class:`LRUStore` whose :meth:`get_or_build` runs ``build()`` once per missing key;
    other threads asking for the same key wait for that result (a failed build is not
    stored, so the next caller tries again)."""

    def __init__(self, capacity: int) -> None:
        self.store: LRUStore[K, V] = LRUStore(capacity)
        self._locks: dict[K, threading.Lock] = {}
        self._guard = threading.Lock()

    def get_or_build(self, key: K, build: Callable[[], V]) -> tuple[V, bool]:
        """(value, hit): the stored value (hit True) or the one ``build()`` returns."""
        value = self.store.get(key)
        if value is not None:
            return value, True
        with self._guard:
            lock = self._locks.setdefault(key, threading.Lock())
        with lock:
            value = self.store.get(key)
            if value is not None:
                return value, True
            try:
                value = build()
                self.store.put(key, value)
            finally:
                with self._guard:
                    self._locks.pop(key, None)
            return value, False
