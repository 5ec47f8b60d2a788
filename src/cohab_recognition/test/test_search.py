"""A* with h_max: optimal costs, unsolvable tasks, limits, several optimal plans."""

from __future__ import annotations

import math

from cohab_core.search import HmaxCache, SearchLimits, astar, relevant_facts
from cohab_core.task import Literal, parse_goal
from cohab_core.transition import run_plan


def test_usar_commander_plan_is_the_papers(usar_belief):
    """Section 3: room8 -> room2 in 6 moves, pick mk1 at 7, 3 moves, triage 11, drop 12."""
    belief = usar_belief
    found = astar(belief.task, belief.task.goal)
    labels = [op.label for op in found.plans[0]]
    assert found.cost == 12
    assert labels[6] == '(pick_up_medkit commander mk1 room2)'
    assert labels[10:] == ['(conduct_triage commander room1)', '(drop_off commander mk1 room1)']
    task = belief.task
    assert task.satisfies(task.goal, run_plan(found.plans[0], task.init).final)


def test_optimal_costs_in_the_evaluation_world(gr_task):
    """From room7: room2 is 4 moves (room6, hall1, hall2, room2) + pick, triage, drop = 7."""
    cache = HmaxCache(gr_task)
    goal = parse_goal('(conducted_triage commander room2),(not (has_medkit commander))')
    assert astar(gr_task, goal, cache=cache).cost == 7
    room3 = parse_goal('(conducted_triage commander room3),(not (has_medkit commander))')
    assert astar(gr_task, room3, cache=cache).cost == 7


def test_unsolvable_ends_with_infinity(diamond):
    """Facts x, y are relaxed-reachable but never hold together: the open list runs dry."""
    found = astar(diamond, parse_goal('(x),(y)'))
    assert found.cost == math.inf and found.complete and not found.plans
    assert found.expanded > 0


def test_contradictory_goal_is_infinite_without_search(diamond):
    """G = (g) & not (g): no state satisfies it."""
    found = astar(diamond, (Literal(diamond.facts[3]), Literal(diamond.facts[3], False)))
    assert found.cost == math.inf and found.expanded == 0


def test_node_limit_reports_incomplete(gr_task):
    """A limit ends the search with cost inf and complete=False, never a hang."""
    goal = parse_goal('(conducted_triage commander room1),(not (has_medkit commander))')
    found = astar(gr_task, goal, limits=SearchLimits(max_nodes=3))
    assert found.cost == math.inf and not found.complete


def test_several_optimal_plans(diamond):
    """Both cost-2 plans are enumerated, the cost-3 one is not; max_plans bounds them."""
    goal = parse_goal('(g)')
    one = astar(diamond, goal)
    both = astar(diamond, goal, max_plans=10)
    assert one.cost == both.cost == 2 and len(one.plans) == 1
    assert sorted(tuple(o.schema for o in p) for p in both.plans) == [('a1', 'b1'), ('a2', 'b2')]
    assert len(astar(diamond, goal, max_plans=1).plans) == 1


def test_relevance_drops_other_triage_atoms(gr_task):
    """Facts in no precondition and not in the goal are projected away."""
    goal = parse_goal('(conducted_triage commander room1),(not (has_medkit commander))')
    pos, neg = gr_task.goal_masks(goal)
    mask = relevant_facts(gr_task, pos | neg)
    kept = {str(f) for i, f in enumerate(gr_task.facts) if mask >> i & 1}
    assert '(conducted_triage commander room1)' in kept
    assert not any(f.startswith('(conducted_triage') and 'room1' not in f for f in kept)
    assert '(at mk1 room2)' in kept and '(has commander mk2)' in kept


def test_search_from_another_state(gr_task):
    """``init=`` starts elsewhere: from hall2 with mk1 in room2, room2 triage costs 4."""
    s = gr_task.state_of([f for f in gr_task.facts_of(gr_task.init)
                          if str(f) != '(at commander room7)'])
    s |= 1 << gr_task.index[parse_goal('(at commander hall2)')[0].fact]
    goal = parse_goal('(conducted_triage commander room2),(not (has_medkit commander))')
    assert astar(gr_task, goal, init=s).cost == 4
