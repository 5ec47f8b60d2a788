"""Parsing, checking and grounding PDDL (cohab_core.pddl)."""

from __future__ import annotations

import pytest
from cohab_core.errors import BeliefModelError
from cohab_core.pddl import ground_problem, load_domain, load_problem, load_task
from cohab_core.task import Fact, Literal
from cohab_testing.fixtures import USAR

MINI_DOMAIN = """(define (domain mini)
  (:requirements :strips :typing)
  (:types room)
  (:predicates (at ?r - room) (door ?a ?b - room))
  (:action go
    :parameters (?a ?b - room)
    :precondition (and (at ?a) (door ?a ?b))
    :effect (and (at ?b) (not (at ?a)))))
"""


def test_usar_commander_grounding_counts():
    """13 locations: 13x3 `at` atoms + 2 `has` + 1 `has_medkit` + 13 triage = 55 fluents.

    Operators: 13 connections x 2 directions (move, move_reverse) + 2 medkits x 13
    locations x 2 (pick up, drop off) + 13 triage = 91. Static: the 13 `connected` facts.
    """
    task = load_task(USAR / 'domain.pddl', USAR / 'commander.pddl')
    assert len(task.facts) == 55
    assert len(task.operators) == 26 + 26 + 26 + 13
    assert all(f.predicate == 'connected' for f in task.static)
    assert len(task.static) == 13  # 12 connections of the map + room8-room5
    assert Fact('connected', ('room1', 'hall1')) not in task.index  # static: removed
    assert all(op.cost == 1 for op in task.operators)
    assert {str(f) for f in task.facts_of(task.init)} == {
        '(at commander room8)', '(at mk1 room2)', '(at mk2 room3)'}
    pick = task.operator('pick_up_medkit', ['commander', 'mk1', 'room2'])
    assert pick is not None
    assert [task.facts[i] for i in pick.pre_neg] == [Fact('has_medkit', ('commander',))]
    assert task.goal == (Literal(Fact('conducted_triage', ('commander', 'room1'))),
                         Literal(Fact('has_medkit', ('commander',)), False))


def test_reachability_pruning(write):
    """A room with no door in is never reached: no atom, no operator for it."""
    dom = write('d.pddl', MINI_DOMAIN)
    prob = write('p.pddl', """(define (problem p) (:domain mini)
      (:objects a b c - room) (:init (at a) (door a b)) (:goal (at b)))""")
    task = load_task(dom, prob)
    assert [str(f) for f in task.facts] == ['(at a)', '(at b)']
    assert [op.label for op in task.operators] == ['(go a b)']


def test_action_costs_read_from_effects(write):
    dom = write('d.pddl', MINI_DOMAIN.replace(':typing)', ':typing :action-costs)')
                .replace('(:action', '(:functions (total-cost) - number)\n  (:action', 1)
                .replace('(not (at ?a)))', '(not (at ?a)) (increase (total-cost) 5))'))
    prob = write('p.pddl', """(define (problem p) (:domain mini)
      (:objects a b - room) (:init (at a) (door a b) (= (total-cost) 0)) (:goal (at b))
      (:metric minimize (total-cost)))""")
    task = load_task(dom, prob)
    assert [op.cost for op in task.operators] == [5]


MALFORMED = [
    # (domain text or None for MINI_DOMAIN, problem text, expected message fragment, line)
    (None, '(define (problem p) (:domain mini)\n (:objects a - room)\n (:init (at a)\n',
     "missing ')'", 3),
    (None, '(define (problem p) (:domain mini)\n (:objects a - room)\n (:init (at a)\n'
     ' (window a))\n (:goal (at a)))', "unknown predicate 'window'", 4),
    (None, '(define (problem p) (:domain mini)\n (:objects a - room)\n'
     ' (:init (at a) (door a zz))\n (:goal (at a)))', 'unknown object zz', 3),
    (None, '(define (problem p) (:domain mini)\n (:objects a - room)\n'
     ' (:init (at a a))\n (:goal (at a)))', "takes 1 argument(s), given 2", 3),
    (None, '(define (problem p) (:domain mini)\n (:objects a - kitchen)\n'
     ' (:init (at a))\n (:goal (at a)))', "unknown type 'kitchen'", 2),
    (None, '(define (problem p) (:domain other)\n (:objects a - room)\n'
     ' (:init)\n (:goal (at a)))', "problem is for domain other", 1),
    (MINI_DOMAIN.replace('(door ?a ?b))\n', '(door ?a ?c))\n'), None,
     'undeclared variable ?c', 7),
    (MINI_DOMAIN.replace('(at ?b)', '(att ?b)'), None, 'unknown predicate att', 8),
    (MINI_DOMAIN.replace(':typing', ':typing :fluents'), None,
     'unsupported requirement :fluents', 2),
    (MINI_DOMAIN.replace('(at ?r - room)', '(at ?r - hall)'), None, "unknown type 'hall'", 4),
    # what the grounder cannot compile into STRIPS operators, refused where it is written
    (MINI_DOMAIN.replace(':typing', ':typing :adl'), None,
     'unsupported requirement :adl: it includes :conditional-effects', 2),
    (MINI_DOMAIN.replace(':typing', ':typing :conditional-effects'), None,
     'unsupported requirement :conditional-effects: conditional effects cannot be grounded', 2),
    (MINI_DOMAIN.replace('(not (at ?a)))', '(when (door ?b ?a) (not (at ?a))))'), None,
     "effect of 'go': conditional effects (when ...) are not supported", 8),
    (MINI_DOMAIN.replace(':typing', ':typing :quantified-preconditions'), None,
     'unsupported requirement :quantified-preconditions: it includes :universal', 2),
    (MINI_DOMAIN.replace('(door ?a ?b))\n', '(forall (?c - room) (door ?a ?c)))\n'), None,
     "precondition of 'go': universal preconditions (forall ...) are not supported", 7),
    # numeric fluents are action costs only, checked before Fast Downward sees them
    (MINI_DOMAIN.replace('(:action', '(:functions (total-cost) - umber)\n  (:action', 1), None,
     'function total-cost has type umber: only numeric functions', 5),
    (MINI_DOMAIN.replace('(:action', '(:functions total-cost)\n  (:action', 1), None,
     'malformed function declaration', 5),
    (MINI_DOMAIN.replace('(not (at ?a)))', '(not (at ?a)) (increase ?a ?b))'), None,
     "effect of 'go': the only numeric effect supported is (increase (total-cost) N)", 8),
    (MINI_DOMAIN.replace('(not (at ?a)))', '(not (at ?a)) (increase (total-cost) -1))'),
     None, 'the only numeric effect supported', 8),
    (MINI_DOMAIN.replace('(not (at ?a)))', '(not (at ?a)) (decrease (total-cost) 1))'),
     None, 'the only numeric effect supported', 8),
    (MINI_DOMAIN.replace('(door ?a ?b))\n', '(increase (total-cost) 1))\n'), None,
     "precondition of 'go': (increase ...) is an effect, not a condition", 7),
    (MINI_DOMAIN.replace(':typing)', ':typing (:strips))'), None,
     'expected a requirement such as :strips, found a list', 2),
    (MINI_DOMAIN.replace('(at ?b)', '(and ' * 100 + '(at ?b)' + ')' * 100), None,
     'lists nested deeper than 100 levels', 8),
]


@pytest.mark.parametrize(('domain', 'problem', 'fragment', 'line'), MALFORMED)
def test_malformed_input_names_file_and_line(write, domain, problem, fragment, line):
    dom = write('domain.pddl', domain or MINI_DOMAIN)
    prob = write('problem.pddl', problem or '(define (problem p) (:domain mini)\n'
                 ' (:objects a - room) (:init (at a)) (:goal (at a)))')
    with pytest.raises(BeliefModelError) as info:
        load_problem(prob, load_domain(dom))
    bad = dom if problem is None else prob
    assert str(info.value).startswith(f'{bad}:{line}: ')
    assert fragment in str(info.value)


def test_the_parts_of_adl_that_ground_are_accepted(write):
    """Disjunctive and existential preconditions, imply, universal effects: FD compiles them."""
    dom = write('d.pddl', MINI_DOMAIN.replace(
        ':typing)', ':typing :disjunctive-preconditions :existential-preconditions)').replace(
        '(at ?r - room)', '(at ?r - room) (seen ?r - room)').replace(
        '(and (at ?a) (door ?a ?b))',
        '(and (at ?a) (or (door ?a ?b) (door ?b ?a)) (exists (?c - room) (imply (at ?c) '
        '(door ?c ?c))))').replace(
        '(not (at ?a)))', '(not (at ?a)) (forall (?c - room) (seen ?c)))'))
    prob = write('p.pddl', """(define (problem p) (:domain mini)
      (:objects a b - room) (:init (at a) (door b a)) (:goal (at b)))""")
    task = load_task(dom, prob)
    assert {op.label for op in task.operators} == {'(go a b)', '(go b a)'}  # via (door b a)
    assert {str(f) for f in task.facts} == {'(at a)', '(at b)', '(seen a)', '(seen b)'}


def test_what_fast_downward_refuses_is_one_line(write):
    """FD's ParseError spans lines (its parsing trail, Syntax:, Got:); ours is one."""
    dom = write('d.pddl', MINI_DOMAIN.replace('(:types room)', '(:types room number)'))
    prob = write('p.pddl', """(define (problem p) (:domain mini)
      (:objects a b - room) (:init (at a)) (:goal (at b)))""")
    with pytest.raises(BeliefModelError) as info:
        load_task(dom, prob)
    assert str(info.value).startswith(f'{dom}: Fast Downward rejected task ')
    assert 'reserved type' in str(info.value) and '\n' not in str(info.value)


def test_unreadable_file_is_named(tmp_path):
    with pytest.raises(BeliefModelError, match='cannot read file'):
        load_domain(tmp_path / 'missing.pddl')


def test_ground_problem_keeps_declared_objects(usar_domain, commander_problem):
    task = ground_problem(commander_problem)
    assert set(task.objects) == set(commander_problem.objects)
