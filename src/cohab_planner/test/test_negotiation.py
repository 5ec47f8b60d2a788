"""Negotiation requests (section 3.3) and the fall-back to compromise."""

from __future__ import annotations

import pytest
from cohab_core.plan import StepInterval
from cohab_core.profile import ProfileKind, ResourceProfile, make_set
from cohab_planner.negotiation import asked_steps, requests, without_negotiation
from cohab_planner.profiles_io import read_profiles
from cohab_planner.solve import solve

from .conftest import DATA, indices, paper


@pytest.mark.parametrize('encoding', ['factored', 'auto'])
def test_request_sentence(usar, encoding):
    result = solve(paper(usar, 'negotiation'), encoding=encoding)
    assert len(result.requests) == 1
    request = result.requests[0]
    assert (request.resource, request.agent) == ('mk1', 'commander')
    assert request.intervals == (StepInterval(7, 9),)
    assert request.sentence == 'Can you please not use mk1 from step 7 to 9?'


def test_asked_steps_match_the_n_variables(usar):
    problem = paper(usar, 'negotiation')
    result = solve(problem, encoding='factored')  # requests from n_{λ,t}
    asked = asked_steps(problem, indices(problem, result.steps))
    assert requests(problem, asked) == result.requests


def test_refused_negotiation_falls_back_to_compromise(usar):
    problem = paper(usar, 'negotiation')
    compromise = without_negotiation(problem)
    assert not compromise.weights.negotiate and compromise.weights.k4 == 0
    result = solve(compromise, encoding='factored')
    assert result.behaviour == 'compromise'
    assert result.requests == ()
    assert result.cost == 12  # the plan of section 3.1
    assert 'PICK_UP_MEDKIT_ROBOT_MK2_ROOM3' in result.listing()[6]


def test_no_request_when_asking_costs_more_than_the_conflict(usar):
    # k4 >= k2: H = G is optimal; the same plan (the only one (5a) allows) pays the conflict.
    result = solve(paper(usar, 'negotiation', k4=20.0), encoding='factored')
    assert result.requests == ()
    assert (result.terms['conflict'], result.terms['deviation']) == (3.0, 0.0)
    assert result.objective == pytest.approx(10 + 10 * 3 - 0.1)


def test_one_request_per_agent(usar):
    base = read_profiles(DATA).profiles
    nurse = ResourceProfile('mk1', ProfileKind.USAGE,
                            tuple(1.0 if t == 9 else 0.0 for t in range(14)), None, 'nurse')
    problem = paper(usar, 'negotiation', profiles=make_set(0, [*base, nurse]))
    reqs = requests(problem, {'mk1': [7, 8, 9]})
    assert [(r.agent, r.sentence) for r in reqs] == [
        ('commander', 'Can you please not use mk1 from step 7 to 9?'),
        ('nurse', 'Can you please not use mk1 at step 9?')]


def test_requests_split_into_intervals(usar):
    reqs = requests(paper(usar, 'negotiation'), {'mk1': [7, 9, 8, 11, 12]})
    assert reqs[0].sentence == ('Can you please not use mk1 from step 7 to 9 '
                                'and from step 11 to 12?')
    assert requests(paper(usar, 'negotiation'), {'mk1': []}) == ()


def test_compromise_has_no_asked_steps(usar):
    problem = paper(usar, 'compromise')
    assert asked_steps(problem, [None] * problem.horizon) == {}
