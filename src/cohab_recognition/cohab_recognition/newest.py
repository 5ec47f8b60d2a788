"""A small cache of the newest values, keyed by the identity of the object they belong to.

Projections, SAS+ texts and resource tables are computed from a ground task (or from a
projection of it) and kept for the next search or update. The key holds ``id(owner)``; the
owner is kept beside the value so that a key whose id a later object reuses never answers.
"""

from __future__ import annotations

import threading
from collections.abc import Hashable
from typing import Generic, TypeVar

V = TypeVar('V')


class Newest(Generic[V]):
    """At most ``size`` values, the newest; thread-safe."""

    def __init__(self, size: int) -> None:
        self.size = size
        self._values: dict[Hashable, tuple[object, V]] = {}
        self._lock = threading.Lock()

    def get(self, key: Hashable, owner: object) -> V | None:
        """The value kept for ``key`` if it belongs to ``owner``, else None."""
        found = self._values.get(key)
        return found[1] if found is not None and found[0] is owner else None

    def put(self, key: Hashable, owner: object, value: V) -> V:
        """Keep ``value`` (the oldest go past ``size``); returns it."""
        with self._lock:
            while len(self._values) >= self.size:
                del self._values[next(iter(self._values))]
            self._values[key] = (owner, value)
        return value
