"""Goal extension: the hypothesis goal set Ψ and its priors (section 2.2.1)."""

from __future__ import annotations

import pytest
from cohab_belief.belief import human_belief
from cohab_belief.hypotheses import extend_goal, load_hypotheses, priors
from cohab_core.errors import BeliefModelError
from cohab_core.pddl import Problem, load_domain, load_problem
from cohab_core.relaxed import relaxed_levels
from cohab_core.task import Fact, Literal, goal_name, parse_goal
from cohab_testing.fixtures import USAR


@pytest.fixture(scope='module')
def commander_problem() -> Problem:
    """The commander's problem as the robot believes it."""
    return load_problem(USAR / 'commander.pddl', load_domain(USAR / 'domain.pddl'))


@pytest.fixture(scope='module')
def belief(commander_problem, usar_scenario):
    return human_belief(commander_problem.domain, commander_problem, usar_scenario.humans[0])


def test_relaxed_levels_are_move_distances(belief):
    task = belief.task
    levels = relaxed_levels(task)
    level = {str(f): levels[i] for i, f in enumerate(task.facts)}
    assert level['(at commander room8)'] == 0
    assert level['(at commander room2)'] == 6  # room8 room5 hall5 hall4 hall3 hall2 room2
    assert level['(has commander mk1)'] == 7
    # relaxed: room1 is 6 moves away via room7 and room6, mk2 is picked at level 6
    assert level['(at commander room1)'] == 6
    assert level['(conducted_triage commander room1)'] == 7


def test_filtered_goal_set(belief):
    """Filter (conducted_triage commander ?l) + extra literal: one goal per location."""
    goals = [h.goal for h in belief.hypotheses]
    assert len(goals) == 13
    assert goals[0] == belief.believed_goal
    no_kit = Literal(Fact('has_medkit', ('commander',)), False)
    assert all(g[1] == no_kit and g[0].fact.predicate == 'conducted_triage' for g in goals)
    assert pytest.approx(sum(h.prior for h in belief.hypotheses)) == 1.0


def test_unfiltered_goal_set_is_every_reachable_atom(belief):
    task = belief.task
    goals = extend_goal(task, task.goal)
    assert goals[0] == task.goal
    assert len(goals) == 1 + len(task.facts)  # every fluent is relaxed-reachable here
    assert (Literal(Fact('has', ('commander', 'mk2'))),) in goals


def test_priors_weighted_and_rejected():
    goals = [parse_goal('(a x)'), parse_goal('(b y)')]
    assert priors(goals, {'(a x)': 3, '(b y)': 1}) == [0.75, 0.25]
    with pytest.raises(BeliefModelError, match='not in Ψ'):
        priors(goals, {'(c z)': 1})
    with pytest.raises(BeliefModelError, match='empty hypothesis goal set'):
        priors([])


def test_hypotheses_file(write, commander_problem):
    path = write('hyps.dat', '(conducted_triage commander room1),(not (has_medkit commander))\n'
                 '\n(conducted_triage commander hall3)\n')
    goals = load_hypotheses(path, commander_problem)
    assert [goal_name(g) for g in goals] == [
        '(conducted_triage commander room1) & (not (has_medkit commander))',
        '(conducted_triage commander hall3)']


def test_hypotheses_file_errors(write, commander_problem):
    path = write('hyps.dat', '(conducted_triage commander room1)\n(teleported commander)\n')
    with pytest.raises(BeliefModelError) as info:
        load_hypotheses(path, commander_problem)
    assert str(info.value) == f"{path}:2: goal: unknown predicate 'teleported'"
    empty = write('empty.dat', '\n\n')
    with pytest.raises(BeliefModelError, match='empty Ψ'):
        load_hypotheses(empty, commander_problem)
