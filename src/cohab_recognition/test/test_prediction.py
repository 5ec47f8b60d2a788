"""Plan prediction: continuations from now, the spread over optimal plans, l(π)."""

from __future__ import annotations

import pytest
from cohab_core.errors import RecognitionError
from cohab_core.task import parse_goal
from cohab_core.transition import run_plan
from cohab_recognition.prediction import continuations, current_state, plan_weights, predict


def test_spread_over_two_optimal_plans(diamond):
    """Goals g and f have two optimal plans each; each plan gets half of its goal's mass.

    Posteriors (0.6, 0.4) for (g, f). g: a1 b1 | a2 b2 -> 0.3 each. f: a1 b1 e | a2 b2 e
    -> 0.2 each.
    """
    goals = [parse_goal('(g)'), parse_goal('(f)')]
    preds = predict(diamond, goals, [0.6, 0.4], [], max_plans=8)
    assert [len(p.plans) for p in preds] == [2, 2]
    assert [pl.weight for pl in preds[0].plans] == pytest.approx([0.3, 0.3])
    assert [pl.weight for pl in preds[1].plans] == pytest.approx([0.2, 0.2])
    one = predict(diamond, goals, [0.6, 0.4], [], max_plans=1)
    assert [pl.weight for p in one for pl in p.plans] == pytest.approx([0.6, 0.4])


def test_likelihood_readings_by_hand():
    """Posteriors (0.6, 0.4); goal 1 has plans of length 4 and 4, goal 2 one of length 2.

    spread: (0.3, 0.3 | 0.4). goal: raw (0.6, 0.6 | 0.4) / 1.6 = (0.375, 0.375 | 0.25).
    length: raw (2.4, 2.4 | 0.8) / 5.6 = (0.428571, 0.428571 | 0.142857).
    """
    lengths = [[4, 4], [2]]
    assert sum(plan_weights([0.6, 0.4], lengths, 'spread'), []) == pytest.approx([0.3, 0.3, 0.4])
    assert sum(plan_weights([0.6, 0.4], lengths, 'goal'), []) == \
        pytest.approx([0.375, 0.375, 0.25])
    assert sum(plan_weights([0.6, 0.4], lengths, 'length'), []) == \
        pytest.approx([0.428571, 0.428571, 0.142857], abs=1e-6)
    with pytest.raises(RecognitionError, match="unknown plan likelihood 'paper'"):
        plan_weights([1.0], [[1]], 'paper')


def test_prediction_starts_from_the_believed_state(gr_task):
    """After 2 moves toward room3 the remainder starts in hall4 and has 2 moves + 3 acts."""
    goal = parse_goal('(conducted_triage commander room3),(not (has_medkit commander))')
    observed = [gr_task.operator('move', ['commander', 'room7', 'hall5']),
                gr_task.operator('move_reverse', ['commander', 'hall5', 'hall4'])]
    state = current_state(gr_task, observed)
    cont = continuations(gr_task, goal, observed, max_plans=4)
    assert all(start == state for start, _ in cont.plans)
    assert [op.label for op in cont.plans[0][1]] == [
        '(move_reverse commander hall4 room4)', '(move_reverse commander room4 room3)',
        '(pick_up_medkit commander mk2 room3)', '(conduct_triage commander room3)',
        '(drop_off commander mk2 room3)']


def test_states_along_a_plan(diamond):
    """run_plan: s_0..s_m by δ; it stops at an inapplicable action."""
    a1, b1, e = (diamond.operator(name, ()) for name in ('a1', 'b1', 'e'))
    states = run_plan([a1, b1, e], diamond.init).states
    assert [diamond.facts_of(s) for s in states] == [
        [diamond.facts[0]], [diamond.facts[1]], [diamond.facts[3]], [diamond.facts[4]]]
    assert run_plan([e], states[2]).states == states[2:]
    assert run_plan([b1], diamond.init).failed == 0
    assert current_state(diamond, [a1, b1]) == states[2]
    assert current_state(diamond, [b1]) is None


def test_gapped_observations_use_the_plus_plans(gr_task):
    """θ = <room7->hall5, room4->room3> has a gap: the remainder follows the last match."""
    goal = parse_goal('(conducted_triage commander room3),(not (has_medkit commander))')
    observed = [gr_task.operator('move', ['commander', 'room7', 'hall5']),
                gr_task.operator('move_reverse', ['commander', 'room4', 'room3'])]
    assert current_state(gr_task, observed) is None
    cont = continuations(gr_task, goal, observed, max_plans=4)
    start, actions = cont.plans[0]
    assert gr_task.facts[gr_task.index[parse_goal('(at commander room3)')[0].fact]] \
        in gr_task.facts_of(start)
    assert [op.schema for op in actions] == ['pick_up_medkit', 'conduct_triage', 'drop_off']


def test_zero_posterior_goals_get_no_plans(diamond):
    """Goals with posterior 0 are not planned for."""
    preds = predict(diamond, [parse_goal('(g)'), parse_goal('(f)')], [1.0, 0.0], [])
    assert preds[1].plans == ()
