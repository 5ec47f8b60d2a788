"""``(:types ...)`` must be a tree under ``object``: anything else is a file:line error.

A cycle (``a - b``, ``b - a``) or a type declared again under another parent was accepted and
silently changed what is a subtype of what (and so the posteriors); ``object`` has no parent.
"""

from __future__ import annotations

import pytest
from cohab_core.errors import BeliefModelError
from cohab_core.pddl import load_domain
from cohab_testing.fixtures import USAR

TYPES = """  (:types
    locatable location - object
    agent medkit - locatable)"""


def usar_with(write, types: str) -> str:
    text = (USAR / 'domain.pddl').read_text()
    assert TYPES in text
    return write('domain.pddl', text.replace(TYPES, types))


@pytest.mark.parametrize(('types', 'message'), [
    ('  (:types\n    locatable location - object\n    agent medkit - locatable\n'
     '    locatable - agent)',
     ":8: type 'locatable' declared again with parent 'agent' (parent 'object' at line 6)"),
    ('  (:types\n    locatable - agent location - object\n    agent medkit - locatable)',
     ':7: type cycle locatable - agent - locatable: every type must lead up to object'),
    ('  (:types\n    a - b b - a\n    locatable location - object\n    agent medkit - locatable)',
     ':6: type cycle a - b - a: every type must lead up to object'),
    ('  (:types\n    a - a locatable location - object\n    agent medkit - locatable)',
     ':6: type cycle a - a: every type must lead up to object'),
    ('  (:types\n    object - a a locatable location - object\n    agent medkit - locatable)',
     ":6: type 'object' is the root of every type; it has no parent ('a' given)"),
    ('  (:types\n    locatable location - object\n    agent medkit - thing)',
     ":7: unknown parent type 'thing' of type 'agent'"),
], ids=['declared-again', 'cycle', 'cycle-ab', 'own-parent', 'object-parent', 'unknown-parent'])
def test_a_type_hierarchy_that_is_not_a_tree_is_refused(write, types, message):
    path = usar_with(write, types)
    with pytest.raises(BeliefModelError) as caught:
        load_domain(path)
    assert str(caught.value) == f'{path}{message}'


def test_a_type_declared_twice_under_the_same_parent_is_one_type(write):
    types = TYPES.replace('agent medkit - locatable', 'agent medkit - locatable agent - locatable')
    domain = load_domain(usar_with(write, types))
    assert domain.types['agent'] == 'locatable'
    assert domain.is_subtype('medkit', 'object')
