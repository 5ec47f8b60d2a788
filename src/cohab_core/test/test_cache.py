"""IdentityCache: an entry is found by identity and never outlives its object."""

from __future__ import annotations

import pytest
from cohab_core.cache import IdentityCache


class Task:
    """A stand-in for a ground task (any weak-referenceable object)."""


def reused_id() -> tuple[IdentityCache[str], Task]:
    """A cache holding an entry of a freed object and a new object with the same id."""
    for _ in range(10_000):
        cache: IdentityCache[str] = IdentityCache(8)
        old = Task()
        cache.put(old, 'old')
        key = id(old)
        del old
        new = Task()
        if id(new) == key:
            return cache, new
    pytest.skip('the interpreter never reused an id')


def test_a_freed_objects_entry_is_not_found_by_its_successor():
    cache, new = reused_id()
    assert cache.get(new) is None  # an id-keyed dict would answer 'old' here
    assert cache.get_or_make(new, lambda: 'new') == 'new'


def test_entries_per_object_and_extra_key_bounded_by_size():
    cache: IdentityCache[int] = IdentityCache(2)
    a, b, c = Task(), Task(), Task()
    cache.put(a, 1)
    cache.put(a, 2, extra='x')
    assert (cache.get(a), cache.get(a, 'x'), cache.get(b)) == (1, 2, None)
    cache.put(c, 3)  # the oldest entry goes
    assert (cache.get(a), cache.get(a, 'x'), cache.get(c), len(cache)) == (None, 2, 3, 2)
    cache.pop(c)
    assert cache.get(c) is None
    with pytest.raises(ValueError):
        IdentityCache(0)
