"""The belief component: π_α = <O, I, G> and observation progression (section 2.1)."""

from __future__ import annotations

import pytest
from cohab_belief.belief import (
    MAX_STEP_GAP,
    REORDER_WINDOW,
    human_belief,
    load_beliefs,
    mentioned_objects,
)
from cohab_core.errors import BeliefModelError
from cohab_core.human import Observation
from cohab_core.pddl import load_domain, load_problem


@pytest.fixture
def belief(usar_scenario):
    return load_beliefs(usar_scenario)['commander']


def obs(text: str, step: int = 0) -> Observation:
    return Observation.parse('commander', text, step)


def test_objects_are_those_mentioned_in_init_and_goal(write):
    """O_α = objects of I_α ∪ G_α: a declared but unmentioned object is left out."""
    domain = load_domain(write('d.pddl', """(define (domain d) (:requirements :strips :typing)
      (:types room) (:predicates (at ?r - room) (door ?a ?b - room))
      (:action go :parameters (?a ?b - room) :precondition (and (at ?a) (door ?a ?b))
       :effect (and (at ?b) (not (at ?a)))))"""))
    problem = load_problem(write('p.pddl', """(define (problem p) (:domain d)
      (:objects a b c attic - room) (:init (at a) (door a b)) (:goal (at c)))"""), domain)
    assert mentioned_objects(problem, problem.init, problem.goal) == {
        'a': 'room', 'b': 'room', 'c': 'room'}
    belief = human_belief(domain, problem)
    assert 'attic' not in belief.task.objects


def test_progression(belief):
    assert belief.observe(obs('(move commander room8 room5)')).accepted
    assert belief.observe(obs('(move commander room5 hall5)')).accepted
    assert {str(f) for f in belief.believed_facts()} == {
        '(at commander hall5)', '(at mk1 room2)', '(at mk2 room3)'}
    assert belief.step == 2
    assert [o.step for o in belief.observations] == [1, 2]


def test_inapplicable_observation_is_recorded_not_applied(belief):
    before = belief.state
    result = belief.observe(obs('(pick_up_medkit commander mk1 room2)'))
    assert not result.accepted
    assert 'unmet (at commander room2)' in result.reason
    assert belief.state == before and belief.step == 0
    assert [r.observation.label for r in belief.rejected] == [
        '(pick_up_medkit commander mk1 room2)']


def test_duplicate_observation_is_ignored(belief):
    belief.observe(obs('(move commander room8 room5)', 1))
    result = belief.observe(obs('(move commander room8 room5)', 1))
    assert result.duplicate and not result.accepted
    assert belief.step == 1 and not belief.rejected


def test_reset(belief):
    belief.observe(obs('(move commander room8 room5)'))
    belief.reset()
    assert belief.step == 0 and belief.state == belief.task.init


@pytest.mark.parametrize(('text', 'fragment'), [
    ('(fly commander room8 room1)', "unknown action 'fly' (domain 'usar' has: conduct_triage"),
    ('(move commander room8)', "action 'move' takes 3 argument(s), given 2"),
    ('(move commander room8 attic)', "unknown object 'attic'"),
    ('(move mk1 room2 hall2)', "'mk1' is a medkit, parameter ?a of 'move' needs a agent"),
])
def test_malformed_observation_raises_and_changes_nothing(belief, text, fragment):
    with pytest.raises(BeliefModelError) as info:
        belief.observe(obs(text))
    assert fragment in str(info.value)
    assert belief.step == 0 and not belief.rejected


def test_observation_of_another_agent(belief):
    with pytest.raises(BeliefModelError, match="belief is about 'commander'"):
        belief.observe(Observation.parse('robot', '(move robot room1 hall1)'))


# -- the step rule: observations applied in step order -------------------------------------
CYCLE = ('(move commander room8 room5)', '(move_reverse commander room5 room8)')
"""Back and forth between room8 and room5: step k is CYCLE[(k - 1) % 2] from step 1 on."""


def cycle(steps) -> list[Observation]:
    return [obs(CYCLE[(k - 1) % 2], k) for k in steps]


def test_gaps_are_steps_the_human_waited(belief):
    """Steps 1, 2, 5: he waited at 3 and 4 (a waiting human is not observed)."""
    for o in (obs('(move commander room8 room5)', 1), obs('(move commander room5 hall5)', 2),
              obs('(move_reverse commander hall5 hall4)', 5)):
        assert belief.observe(o).accepted
    assert [o.step for o in belief.observations] == [1, 2, 5] and belief.step == 5


def test_out_of_order_observations_are_applied_in_step_order(belief):
    """Step 4 before 3: 4 cannot apply before 3, so it waits; 3 makes it apply."""
    assert belief.observe(cycle([1])[0]).accepted
    assert belief.observe(cycle([2])[0]).accepted
    four, three = cycle([4, 3])
    result = belief.observe(four)
    assert result.pending and 'unmet (at commander room5)' in result.reason
    assert belief.step == 2 and belief.pending == [four]
    result = belief.observe(three)
    assert result.accepted and result.applied == (four,)
    assert [o.step for o in belief.observations] == [1, 2, 3, 4] and not belief.pending
    assert belief.state == belief.task.init  # two round trips: back in room8
    assert not belief.rejected


def test_an_earlier_step_is_put_before_the_later_ones(belief):
    """Step 5 applies at once (3 and 4 waited?); then 3 arrives: 5 waits again, 4 restores it."""
    five, three, four = cycle([5, 3, 4])
    assert belief.observe(five).accepted and belief.step == 5
    result = belief.observe(three)
    assert result.accepted and result.withdrawn == (five,)
    assert belief.step == 3 and belief.pending == [five]
    result = belief.observe(four)
    assert result.accepted and result.applied == (five,)
    assert [o.step for o in belief.observations] == [3, 4, 5]


@pytest.mark.parametrize('seed', range(5))
def test_arrival_order_within_the_window_does_not_matter(usar_scenario, seed):
    import random

    steps = [k for k in range(1, 61) if k % 7]  # he waited at steps 7, 14, ...
    stream = [obs(CYCLE[i % 2], k) for i, k in enumerate(steps)]
    in_order = load_beliefs(usar_scenario)['commander']
    assert all(in_order.observe(o).accepted for o in stream)
    shuffled = load_beliefs(usar_scenario)['commander']
    arrivals = list(stream)
    random.Random(seed).shuffle(arrivals)
    for o in arrivals:
        shuffled.observe(o)
    assert shuffled.observations == stream
    assert shuffled.state == in_order.state and not shuffled.pending


def test_a_step_already_held_takes_a_duplicate_or_a_conflict(belief):
    first = obs('(move commander room8 room5)', 1)
    belief.observe(first)
    assert belief.observe(first).duplicate
    result = belief.observe(obs('(move_reverse commander room8 room5)', 1))
    assert result.outcome == 'conflict' and not result.accepted
    assert 'step 1 already holds (move commander room8 room5)' in result.reason
    assert belief.observations == [first] and len(belief.rejected) == 1


def test_a_pending_observation_is_replaced_by_one_that_applies(belief):
    wrong = obs('(move commander room1 hall1)', 3)
    assert belief.observe(wrong).pending
    right = obs('(move commander room8 room5)', 3)
    result = belief.observe(right)
    assert result.accepted and [r.observation for r in result.dropped] == [wrong]
    assert belief.observations == [right] and not belief.pending


def test_not_applicable_with_nothing_missing_before_it_is_rejected_at_once(belief):
    belief.observe(obs('(move commander room8 room5)', 1))
    result = belief.observe(obs('(move commander room1 hall1)', 2))
    assert result.outcome == 'not applicable' and 'unmet (at commander room1)' in result.reason
    assert not belief.pending and belief.step == 1


def test_the_window_closes_behind_the_belief(belief):
    stray = obs('(move commander room1 hall1)', 2)  # might apply once step 1 arrives
    assert belief.observe(stray).pending
    last = REORDER_WINDOW + 3
    results = [belief.observe(o) for o in cycle(range(3, last + 1))]
    assert all(r.accepted for r in results)
    expired = [r for res in results for r in res.dropped]
    assert [r.observation for r in expired] == [stray]
    assert 'no earlier step made it apply' in expired[0].reason
    late = belief.observe(obs('(move commander room8 room5)', 1))
    assert late.outcome == 'late' and 'after the window closed it' in late.reason
    assert belief.step == last and len(belief.observations) == last - 2
    early = belief.observe(cycle([last - REORDER_WINDOW + 1])[0])  # still open: held
    assert early.duplicate


def test_a_step_far_ahead_is_rejected(belief):
    result = belief.observe(obs('(move commander room8 room5)', 4_294_967_295))
    assert result.outcome == 'ahead' and not result.accepted
    assert f'more than {MAX_STEP_GAP} steps after' in result.reason
    assert belief.step == 0 and not belief.observations
    assert belief.observe(obs('(move commander room8 room5)', MAX_STEP_GAP)).accepted


def test_unstamped_observations_take_the_next_step(belief):
    belief.observe(obs('(move commander room8 room5)', 4))
    result = belief.observe(obs('(move_reverse commander room5 room8)'))
    assert result.accepted and result.step == 5
    result = belief.observe(obs('(move commander room1 hall1)'))
    assert result.outcome == 'not applicable' and not belief.pending


def test_reset_forgets_the_window(belief):
    belief.observe(cycle([5])[0])
    belief.observe(obs('(move commander room1 hall1)', 9))
    belief.reset()
    assert not belief.observations and not belief.pending and belief.step == 0
    assert belief.observe(cycle([1])[0]).accepted
