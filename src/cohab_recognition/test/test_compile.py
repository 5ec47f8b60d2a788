"""The observation compilation: implicit product search equals the explicit task."""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import pytest
from cohab_core.search import ObservationMode, astar
from cohab_core.task import Fact, Goal, GroundTask, Literal, Operator, parse_goal
from cohab_recognition.compile import embeds, matched_positions

GOALS = ['(conducted_triage commander room3),(not (has_medkit commander))',
         '(conducted_triage commander room1),(not (has_medkit commander))',
         '(conducted_triage commander hall5),(not (has_medkit commander))']
THETAS = [
    ['(move commander room7 hall5)'],
    ['(move commander room7 hall5)', '(move_reverse commander hall5 hall4)'],
    ['(move commander room7 room6)', '(move commander room6 hall1)'],
    # gaps: room7 -> hall5 -> hall4 -> room4 -> room3, the 2nd and 3rd move unobserved
    ['(move commander room7 hall5)', '(move_reverse commander room4 room3)'],
    ['(pick_up_medkit commander mk2 room3)'],
    # never applicable in this world: (at mk1 room7) cannot hold before a drop there
    ['(pick_up_medkit commander mk1 room5)', '(move commander room7 hall5)'],
]


def compile_task(task: GroundTask, goal: Goal, observations: Sequence[Operator | None],
                 ) -> tuple[GroundTask, Goal, Goal]:
    """The explicit compiled task of ``compile``'s docstring, its goals G+θ and G−θ."""
    n = len(observations)
    base = len(task.facts)
    counters = tuple(Fact('explained', (str(k),)) for k in range(n + 1))
    ops: list[Operator] = []
    for op in task.operators:
        ks = [k for k, o in enumerate(observations) if o == op]
        for k in ks:
            ops.append(Operator.make(
                op.schema, op.args, op.cost, (*op.pre, base + k), op.pre_neg,
                (*op.add, base + k + 1), (*op.delete, base + k)))
        ops.append(Operator.make(op.schema, op.args, op.cost, op.pre,
                                 (*op.pre_neg, *(base + k for k in ks)), op.add, op.delete))
    # GroundTask indexes operators by label; the copies share labels, so keep the list only.
    compiled = GroundTask(task.facts + counters, tuple(ops), task.init | 1 << base,
                          tuple(goal), task.objects, task.static, f'{task.name}+obs')
    return compiled, (*goal, Literal(counters[n])), (*goal, Literal(counters[n], False))


def ops_of(task, texts):
    """θ as operators."""
    out = []
    for t in texts:
        words = t.strip('()').split()
        out.append(task.operator(words[0], words[1:]))
    return out


@pytest.mark.parametrize(('goal', 'theta'), list(itertools.product(GOALS, THETAS)))
def test_implicit_equals_explicit(gr_task, goal, theta):
    """C(G+θ), C(G−θ) by the counter in the node = by the explicit compiled task."""
    g = parse_goal(goal)
    observed = ops_of(gr_task, theta)
    compiled, plus_goal, minus_goal = compile_task(gr_task, g, observed)
    plus = astar(gr_task, g, observed, ObservationMode.EMBED).cost
    minus = astar(gr_task, g, observed, ObservationMode.AVOID).cost
    assert plus == astar(compiled, plus_goal).cost
    assert minus == astar(compiled, minus_goal).cost
    assert min(plus, minus) == astar(gr_task, g).cost


def test_compiled_costs_by_hand(gr_task):
    """Room3 via hall5 is optimal (7): embedding that move costs 7, avoiding it 8.

    Avoiding (move room7 hall5): room7 -> room6 -> hall1 -> hall2 -> hall3 -> hall4 ->
    room4 -> room3 is 7 moves (every other way out of room7 goes through room6), + pick,
    triage, drop = 10; so Δ = C(G−θ) − C(G+θ) = 3.
    """
    g = parse_goal(GOALS[0])
    observed = ops_of(gr_task, THETAS[0])
    assert astar(gr_task, g, observed, ObservationMode.EMBED).cost == 7
    assert astar(gr_task, g, observed, ObservationMode.AVOID).cost == 10


def test_plus_plan_embeds_and_minus_plan_avoids(gr_task):
    """The plans found respect θ as the compilation promises (greedy subsequence)."""
    g = parse_goal(GOALS[1])
    observed = ops_of(gr_task, THETAS[3])
    plus = astar(gr_task, g, observed, ObservationMode.EMBED).plans[0]
    minus = astar(gr_task, g, observed, ObservationMode.AVOID).plans[0]
    assert embeds(plus, observed) and not embeds(minus, observed)
    assert len(matched_positions(plus, observed)) == 2


def test_impossible_observation_makes_plus_infinite(gr_task):
    """An action the task does not contain (None) can never be embedded."""
    g = parse_goal(GOALS[0])
    assert astar(gr_task, g, [None], ObservationMode.EMBED).cost == math.inf
    assert astar(gr_task, g, [None], ObservationMode.AVOID).cost == 7
