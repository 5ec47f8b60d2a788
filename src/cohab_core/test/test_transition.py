"""Applying an action or a plan: NOOP leaves the state as it is, a failure stops the plan."""

from __future__ import annotations

import pytest
from cohab_core.errors import BeliefModelError
from cohab_core.task import Fact, GroundTask, Operator
from cohab_core.transition import NOOP, apply, parse_step, run_plan


@pytest.fixture(scope='module')
def line() -> GroundTask:
    """Three places in a row; ``go_a_b`` twice (variants: the second needs ``(lit)``)."""
    facts = (Fact('at', ('a',)), Fact('at', ('b',)), Fact('at', ('c',)), Fact('lit'))
    ops = (Operator.make('go', ('a', 'b'), 1, [0], [], [1], [0]),
           Operator.make('go', ('b', 'c'), 1, [1], [3], [2], [1]),
           Operator.make('go', ('c', 'a'), 1, [2], [], [0], [2], variant=0),
           Operator.make('go', ('c', 'a'), 1, [3], [], [0, 3], [], variant=1))
    return GroundTask(facts, ops, 1 << 0, (), {}, name='line')


def test_noop_keeps_the_state_and_counts_as_a_step(line):
    go_ab = line.operator('go', ['a', 'b'])
    assert apply(line.init, None) == line.init
    run = run_plan([None, go_ab, None], line.init)
    assert run.ok and run.failed is None
    assert run.states == (line.init, line.init, go_ab.apply(line.init), go_ab.apply(line.init))
    assert run_plan([parse_step(line, NOOP), parse_step(line, 'NOOP')], line.init).ok


def test_a_failing_step_stops_the_plan_where_it_is_taken(line):
    go_ab, go_bc = line.operator('go', ['a', 'b']), line.operator('go', ['b', 'c'])
    assert apply(line.init, go_bc) is None
    lit = line.init | 1 << 3
    after = go_ab.apply(lit)
    run = run_plan([go_ab, go_bc, None], lit)  # go_bc needs (not (lit))
    assert not run.ok and run.failed == 1 and run.blocked == go_bc
    assert run.states == (lit, after) and run.final == after
    assert [str(u) for u in run.unmet(line)] == ['(not (lit))']


def test_variants_take_the_first_applicable_and_none_is_a_failure(line):
    first, second = line.variants('go', ['c', 'a'])
    at_c = 1 << 2
    assert apply(at_c, (first, second)) == first.apply(at_c)
    assert apply(1 << 3, (first, second)) == second.apply(1 << 3)
    run = run_plan([(first, second)], 0)
    assert run.failed == 0 and run.blocked == first
    assert [str(u) for u in run.unmet(line)] == ['(at c)']
    empty = run_plan([()], line.init)  # an action the task does not contain
    assert not empty.ok and empty.blocked is None and empty.unmet(line) == ()


def test_steps_from_text(line):
    assert parse_step(line, '(go a b)') == line.variants('go', ['a', 'b'])
    assert parse_step(line, ('GO', ['A', 'B'])) == line.variants('go', ['a', 'b'])
    with pytest.raises(BeliefModelError, match=r"unknown or unreachable action \(go a c\)"):
        parse_step(line, '(go a c)')
