"""Values kept per object, found by the object's identity and valid only while it lives.

Several caches keep what was computed for a task object (its ξ tables, its state graph, its
optimal plan): the task is large, so hashing its contents on every look-up would cost more
than the look-up saves, and its identity is the key. ``id`` alone is not a safe key: once an
object is freed, a new one may get its id and would find the old entry. An
``IdentityCache`` keeps a weak reference with each entry and returns it only while that
reference is the object asked about. Safe to share between threads (a look-up is one dict
read; keeping a value takes a lock).
"""

from __future__ import annotations

import threading
import weakref
from collections.abc import Callable, Hashable
from typing import Generic, TypeVar

V = TypeVar('V')


class KeyedCache(Generic[V]):
    """Values per hashable key (a file's contents, say), at most ``size`` (the oldest go first).

    Safe to share between threads: a look-up is one dict read; keeping a value takes a lock.
    """

    def __init__(self, size: int) -> None:
        if size < 1:
            raise ValueError(f'cache size {size} must be >= 1')
        self.size = size
        self._items: dict[Hashable, V] = {}
        self._lock = threading.Lock()

    def __len__(self) -> int:
        return len(self._items)

    def get(self, key: Hashable) -> V | None:
        """The value kept for ``key``, None if none."""
        return self._items.get(key)

    def put(self, key: Hashable, value: V) -> V:
        """Keep ``value`` for ``key`` (the oldest go past ``size``); return it."""
        with self._lock:
            while key not in self._items and len(self._items) >= self.size:
                self._items.pop(next(iter(self._items)))
            self._items[key] = value
        return value

    def get_or_make(self, key: Hashable, make: Callable[[], V]) -> V:
        """The value kept for ``key``, made (and kept) on a miss."""
        found = self.get(key)
        return found if found is not None else self.put(key, make())

    def pop(self, key: Hashable) -> None:
        """Forget the value kept for ``key``, if any."""
        self._items.pop(key, None)

    def clear(self) -> None:
        """Forget every value."""
        self._items.clear()


class IdentityCache(Generic[V]):
    """Values per (object, extra key), at most ``size`` of them (the oldest go first).

    A ``KeyedCache`` on (id, extra) whose entries carry a weak reference to their object.
    """

    def __init__(self, size: int) -> None:
        self._store: KeyedCache[tuple[weakref.ref, V]] = KeyedCache(size)
        self.size = size

    def __len__(self) -> int:
        return len(self._store)

    def get(self, obj: object, extra: Hashable = ()) -> V | None:
        """The value kept for ``obj`` (and ``extra``), None if none or its object is gone."""
        hit = self._store.get((id(obj), extra))
        if hit is None or hit[0]() is not obj:
            return None
        return hit[1]

    def put(self, obj: object, value: V, extra: Hashable = ()) -> V:
        """Keep ``value`` for ``obj`` (and ``extra``); return it."""
        self._store.put((id(obj), extra), (weakref.ref(obj), value))
        return value

    def get_or_make(self, obj: object, make: Callable[[], V], extra: Hashable = ()) -> V:
        """The value kept for ``obj``, made (and kept) on a miss."""
        found = self.get(obj, extra)
        return found if found is not None else self.put(obj, make(), extra)

    def pop(self, obj: object, extra: Hashable = ()) -> None:
        """Forget the value kept for ``obj`` (and ``extra``), if any."""
        self._store.pop((id(obj), extra))

    def clear(self) -> None:
        """Forget every value."""
        self._store.clear()
