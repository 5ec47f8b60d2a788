"""The paper's three plans of section 3, reproduced listing for listing."""

from __future__ import annotations

import pytest
from cohab_core.task import Fact
from cohab_core.transition import NOOP
from cohab_core.validate import validate_plan
from cohab_planner.oracle import plan_violations
from cohab_planner.profiles_io import read_profiles
from cohab_planner.solve import solve

from .conftest import DATA, LISTINGS, commander_profiles, indices, paper


def _steps(result):
    return [NOOP if op is None else op for op in result.steps]


def test_fixture_file_is_the_commanders_plan():
    assert read_profiles(DATA) == commander_profiles()


@pytest.mark.parametrize('encoding', ['factored', 'auto'])
@pytest.mark.parametrize('behaviour', list(LISTINGS))
def test_listing(usar, behaviour, encoding):
    problem = paper(usar, behaviour)
    result = solve(problem, encoding=encoding)
    assert result.status == 'OPTIMAL'
    assert result.listing() == LISTINGS[behaviour]
    assert plan_violations(problem, indices(problem, result.steps)) == []


def test_compromise_takes_mk2_at_a_higher_cost(usar):
    result = solve(paper(usar, 'compromise'), encoding='factored')
    assert result.cost == 12
    assert result.terms['conflict'] == 0
    assert result.objective == pytest.approx(12 - 0.1)
    assert validate_plan(usar[1], _steps(result))  # mk2 is where the robot believes


def test_opportunism_waits_for_mk1_in_room1(usar):
    problem = paper(usar, 'opportunism')
    result = solve(problem, encoding='factored')
    assert result.objective == pytest.approx(6 - 0.1)
    task = usar[1]
    world = task.init & ~(1 << task.index[Fact('at', ('mk1', 'room2'))])
    world |= 1 << task.index[Fact('at', ('mk1', 'room1'))]
    assert validate_plan(task, _steps(result), state=world)  # the commander's delivery


def test_negotiation_returns_mk1_and_asks(usar):
    result = solve(paper(usar, 'negotiation'), encoding='factored')
    assert result.terms['deviation'] == pytest.approx(3)
    assert result.objective == pytest.approx(10 + 3 - 0.1)
    assert [r.sentence for r in result.requests] == [
        'Can you please not use mk1 from step 7 to 9?']
    assert result.requests[0].agent == 'commander'
    final = validate_plan(usar[1], _steps(result)).final_state
    assert final >> usar[1].index[Fact('at', ('mk1', 'room2'))] & 1  # (5a) restored
