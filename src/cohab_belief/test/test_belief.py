"""The belief component: π_α = <O, I, G> and observation progression (section 2.1)."""

from __future__ import annotations

import pytest
from cohab_belief.belief import human_belief, load_beliefs, mentioned_objects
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
