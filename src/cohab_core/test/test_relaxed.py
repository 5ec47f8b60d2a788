"""The delete relaxation: h_max and h_add by hand, levels equal the layered planning graph."""

from __future__ import annotations

import math
import random
from collections.abc import Sequence

import pytest
from cohab_core.pddl import load_task
from cohab_core.relaxed import RelaxedCosts, relaxed_levels
from cohab_core.task import Fact, GroundTask, Operator, State, bits
from cohab_testing.fixtures import USAR


def task_of(n_facts: int, ops: Sequence[tuple[int, Sequence[int], Sequence[int], Sequence[int],
                                              Sequence[int]]], init: Sequence[int]) -> GroundTask:
    """Facts (f0)..(fn-1); ops as (cost, pre, pre_neg, add, delete) of fact indices."""
    facts = tuple(Fact(f'f{i}') for i in range(n_facts))
    operators = tuple(Operator.make(f'o{j}', (), cost, pre, neg, add, dele)
                      for j, (cost, pre, neg, add, dele) in enumerate(ops))
    return GroundTask(facts, operators, bits(init), (), {})


def layered_levels(task: GroundTask, state: State) -> list[int | None]:
    """Reference: expand the relaxed planning graph layer by layer until it converges."""
    levels: list[int | None] = [0 if state >> i & 1 else None for i in range(len(task.facts))]
    reached, level, pending = state, 0, list(task.operators)
    while True:
        level += 1
        new, rest = 0, []
        for op in pending:
            if reached & op.pre_mask == op.pre_mask:
                new |= op.add_mask & ~reached
            else:
                rest.append(op)
        if not new:
            return levels
        for i in range(len(levels)):
            if new >> i & 1:
                levels[i] = level
        reached |= new
        pending = rest


@pytest.fixture
def chain() -> GroundTask:
    """f0 -o0(2)-> f1, f0 -o1(1)-> f2, f1 & f2 -o2(3)-> f3, o3 (free, 5) -> f4; o4 deletes f0."""
    return task_of(6, [(2, [0], [], [1], []), (1, [0], [], [2], []), (3, [1, 2], [], [3], []),
                       (5, [], [], [4], []), (1, [2], [5], [], [0])], [0])


def test_hmax_and_hadd_by_hand(chain):
    """h_max(f3) = 3 + max(2, 1) = 5, h_add(f3) = 3 + 2 + 1 = 6; a free operator costs itself."""
    hmax = RelaxedCosts(chain, 'max', 10).table(chain.init)
    hadd = RelaxedCosts(chain, 'sum', 10).table(chain.init)
    assert hmax[:5] == [0.0, 2.0, 1.0, 5.0, 5.0] and hmax[5] == math.inf
    assert hadd[:5] == [0.0, 2.0, 1.0, 6.0, 5.0] and hadd[5] == math.inf


def test_deleter_cost_and_unit_costs(chain):
    """Making f0 false takes o4 after f2 (1 + 1); with unit costs f3 is at level 2."""
    costs = RelaxedCosts(chain, 'max', 10)
    assert costs.deleter_cost(costs.table(chain.init), 0) == 2.0
    assert costs.deleter_cost(costs.table(chain.init), 3) == math.inf
    unit = RelaxedCosts(chain, 'max', 10, unit_costs=True).table(chain.init)
    assert unit[:5] == [0.0, 1.0, 1.0, 2.0, 1.0]
    assert relaxed_levels(chain) == [0, 1, 1, 2, 1, None]


def test_bad_combination():
    with pytest.raises(ValueError, match='neither'):
        RelaxedCosts(task_of(1, [], [0]), 'min', 1)  # type: ignore[arg-type]


def test_levels_equal_the_layered_graph_on_random_tasks():
    """Random tasks (costs, free and negated operators, several starts): same levels."""
    rng = random.Random(7)
    for _ in range(300):
        n = rng.randint(1, 9)
        ops = [(rng.randint(1, 4), rng.sample(range(n), rng.randint(0, min(3, n))),
                rng.sample(range(n), rng.randint(0, 1)),
                rng.sample(range(n), rng.randint(1, min(2, n))),
                rng.sample(range(n), rng.randint(0, min(2, n))))
               for _ in range(rng.randint(0, 12))]
        task = task_of(n, ops, rng.sample(range(n), rng.randint(0, n)))
        state = rng.getrandbits(n)
        assert relaxed_levels(task) == layered_levels(task, task.init)
        assert relaxed_levels(task, state) == layered_levels(task, state)


def test_levels_equal_the_layered_graph_on_usar():
    """The commander's and the robot's tasks of the section-3 scenario."""
    for problem in ('commander.pddl', 'robot.pddl'):
        task = load_task(USAR / 'domain.pddl', USAR / problem)
        assert relaxed_levels(task) == layered_levels(task, task.init)
        assert any(level and level > 3 for level in relaxed_levels(task))
