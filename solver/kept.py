"""The last few values built, by key, the least recently used dropped first: the stages of
one analysis (:class:`~solver.analysis.Stages`), and what analyses of one planform share in a
process (its DOF maps, its strips and their A₀)."""
from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Generic, TypeVar

V = TypeVar("V")


class Kept(Generic[V]):
    """Up to ``size`` values by key. Safe to share between threads: a value is built outside
    the lock (a build may ask another :class:`Kept`), so two threads asking at once may both
    build it, and the last one is kept."""

    def __init__(self, size: int):
        self.size = size
        self.items: OrderedDict[Hashable, V] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: Hashable, build: Callable[[], V]) -> V:
        """The value kept for ``key``, or ``build()`` kept for it."""
        with self._lock:
            if key in self.items:
                self.items.move_to_end(key)
                return self.items[key]
        value = build()
        with self._lock:
            self.items[key] = value
            while len(self.items) > self.size:
                self.items.popitem(last=False)
        return value
