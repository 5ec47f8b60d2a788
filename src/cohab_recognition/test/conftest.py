"""Fixtures: hand-made ground tasks and the USAR worlds (no ROS)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import pytest
from cohab_belief.belief import HumanBelief, load_beliefs
from cohab_core.pddl import load_task
from cohab_core.scenario import ResourceSpec, load_scenario, resolve
from cohab_core.task import Fact, GroundTask, Operator, bits

USAR = resolve('usar').parent
USAR_GR = resolve('usar').parent.parent / 'usar_gr'


def make_task(facts: Sequence[str], ops: Sequence[tuple], init: Sequence[str]) -> GroundTask:
    """A task from fact texts and (name, cost, pre, pre_neg, add, delete) of fact texts."""
    parsed = tuple(Fact.parse(f) for f in facts)
    index = {f: i for i, f in enumerate(parsed)}

    def ids(texts: Sequence[str]) -> list[int]:
        return [index[Fact.parse(t)] for t in texts]

    operators = tuple(Operator.make(name, (), cost, ids(pre), ids(neg), ids(add), ids(dele))
                      for name, cost, pre, neg, add, dele in ops)
    return GroundTask(parsed, operators, bits(ids(init)), (), {})


@pytest.fixture(scope='session')
def gr_task() -> GroundTask:
    """The commander of the evaluation world (room7, mk1 room2, mk2 room3)."""
    return load_task(USAR_GR / 'domain.pddl', USAR_GR / 'commander.pddl')


@pytest.fixture(scope='session')
def make() -> object:
    """The ``make_task`` builder."""
    return make_task


@pytest.fixture
def diamond(make) -> GroundTask:
    """Two optimal plans s-a1-m1-b1-g and s-a2-m2-b2-g (cost 2), and a direct c (cost 3).

    Also a far goal (f) reachable only through g, and an unreachable pair (x & y).
    """
    return make(['(s)', '(m1)', '(m2)', '(g)', '(f)', '(x)', '(y)'], [
        ('a1', 1, ['(s)'], [], ['(m1)'], ['(s)']),
        ('a2', 1, ['(s)'], [], ['(m2)'], ['(s)']),
        ('b1', 1, ['(m1)'], [], ['(g)'], ['(m1)']),
        ('b2', 1, ['(m2)'], [], ['(g)'], ['(m2)']),
        ('c', 3, ['(s)'], [], ['(g)'], ['(s)']),
        ('e', 1, ['(g)'], [], ['(f)'], ['(g)']),
        ('tx', 1, ['(y)'], [], ['(x)'], ['(y)']),
        ('ty', 1, ['(x)'], [], ['(y)'], ['(x)']),
        ('sx', 1, ['(f)'], [], ['(x)'], ['(f)']),
    ], ['(s)'])


@pytest.fixture(scope='session')
def usar_belief() -> HumanBelief:
    """The commander of the bundled section-3 scenario (room8)."""
    return load_beliefs(load_scenario(USAR))['commander']


@pytest.fixture(scope='session')
def usar_dir() -> Path:
    """The bundled section-3 scenario folder."""
    return USAR


@pytest.fixture(scope='session')
def gr_dir() -> Path:
    """The folder of the shipped benchmark-format USAR instances."""
    return USAR_GR


@pytest.fixture(scope='session')
def res() -> ResourceSpec:
    """Λ = {mk1, mk2}, Γ = (at λ ?l), in use = (has ?agent λ), as in the scenario."""
    return ResourceSpec(('mk1', 'mk2'), ('(at {resource} ?l)',), ('(has ?agent {resource})',))
