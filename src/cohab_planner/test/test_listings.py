"""The paper's three plans of section 3, reproduced listing for listing."""

from __future__ import annotations

from pathlib import Path

import pytest
from cohab_belief.pddl import load_task
from cohab_belief.profile import ProfileKind, ResourceProfile, make_set
from cohab_belief.scenario import load_scenario
from cohab_belief.task import Fact
from cohab_belief.validate import NOOP, validate_plan
from cohab_planner.oracle import plan_violations
from cohab_planner.problem import PlanningProblem, preset
from cohab_planner.profiles_io import read_profiles
from cohab_planner.solve import solve

DATA = Path(__file__).parent / 'data' / 'commander_profiles.yaml'
SCENARIO = Path(__file__).resolve().parents[2] / 'cohab_bringup' / 'scenarios' / 'usar'

COMPROMISE = """01 MOVE_ROBOT_ROOM1_HALL1
02 MOVE_ROBOT_HALL1_HALL2
03 MOVE_ROBOT_HALL2_HALL3
04 MOVE_ROBOT_HALL3_HALL4
05 MOVE_REVERSE_ROBOT_HALL4_ROOM4
06 MOVE_REVERSE_ROBOT_ROOM4_ROOM3
07 PICK_UP_MEDKIT_ROBOT_MK2_ROOM3
08 MOVE_ROBOT_ROOM3_ROOM4
09 MOVE_ROBOT_ROOM4_HALL4
10 MOVE_REVERSE_ROBOT_HALL4_HALL3
11 CONDUCT_TRIAGE_ROBOT_HALL3
12 DROP_OFF_ROBOT_MK2_HALL3""".splitlines()

OPPORTUNISM = [f'{t:02d} NOOP' for t in range(1, 14)] + """14 PICK_UP_MEDKIT_ROBOT_MK1_ROOM1
15 MOVE_ROBOT_ROOM1_HALL1
16 MOVE_ROBOT_HALL1_HALL2
17 MOVE_ROBOT_HALL2_HALL3
18 CONDUCT_TRIAGE_ROBOT_HALL3
19 DROP_OFF_ROBOT_MK1_HALL3
20 NOOP""".splitlines()

NEGOTIATION = """01 MOVE_ROBOT_ROOM1_HALL1
02 MOVE_ROBOT_HALL1_HALL2
03 MOVE_REVERSE_ROBOT_HALL2_ROOM2
04 PICK_UP_MEDKIT_ROBOT_MK1_ROOM2
05 MOVE_ROBOT_ROOM2_HALL2
06 MOVE_ROBOT_HALL2_HALL3
07 CONDUCT_TRIAGE_ROBOT_HALL3
08 MOVE_REVERSE_ROBOT_HALL3_HALL2
09 MOVE_REVERSE_ROBOT_HALL2_ROOM2
10 DROP_OFF_ROBOT_MK1_ROOM2
11 NOOP
12 NOOP""".splitlines()

LISTINGS = {'compromise': COMPROMISE, 'opportunism': OPPORTUNISM, 'negotiation': NEGOTIATION}


def commander_profiles(length: int = 14):
    """Build the commander's predicted plan (mk1 held 7..12, dropped in room1)."""
    usage, fluent = ProfileKind.USAGE, ProfileKind.FLUENT
    steps = range(length)
    return make_set(0, [
        ResourceProfile('mk1', usage, [float(7 <= t <= 12) for t in steps], None, 'commander'),
        ResourceProfile('mk1', fluent, [float(t <= 6) for t in steps],
                        Fact('at', ('mk1', 'room2')), 'commander'),
        ResourceProfile('mk1', fluent, [float(t >= 13) for t in steps],
                        Fact('at', ('mk1', 'room1')), 'commander'),
        ResourceProfile('mk2', fluent, [1.0] * length, Fact('at', ('mk2', 'room3')),
                        'commander'),
    ])


@pytest.fixture(scope='module')
def usar():
    scenario = load_scenario(SCENARIO)
    return scenario, load_task(scenario.robot.domain, scenario.robot.problem)


def problem_for(usar, behaviour: str, horizon: int | None = None) -> PlanningProblem:
    scenario, task = usar
    weights, default = preset(behaviour)
    return PlanningProblem(task, horizon or default, commander_profiles(), scenario.resources,
                           'robot', weights, behaviour)


def _steps(result):
    return [NOOP if op is None else op for op in result.steps]


def test_fixture_file_is_the_commanders_plan():
    assert read_profiles(DATA) == commander_profiles()


@pytest.mark.parametrize('encoding', ['factored', 'auto'])
@pytest.mark.parametrize('behaviour', list(LISTINGS))
def test_listing(usar, behaviour, encoding):
    problem = problem_for(usar, behaviour)
    result = solve(problem, encoding=encoding)
    assert result.status == 'OPTIMAL'
    assert result.listing() == LISTINGS[behaviour]
    plan = [None if op is None else problem.operators.index(op) for op in result.steps]
    assert plan_violations(problem, plan) == []


def test_compromise_takes_mk2_at_a_higher_cost(usar):
    result = solve(problem_for(usar, 'compromise'), encoding='factored')
    assert result.cost == 12
    assert result.terms['conflict'] == 0
    assert result.objective == pytest.approx(12 - 0.1)
    assert validate_plan(usar[1], _steps(result))  # mk2 is where the robot believes


def test_opportunism_waits_for_mk1_in_room1(usar):
    problem = problem_for(usar, 'opportunism')
    result = solve(problem, encoding='factored')
    assert result.objective == pytest.approx(6 - 0.1)
    task = usar[1]
    world = task.init & ~(1 << task.index[Fact('at', ('mk1', 'room2'))])
    world |= 1 << task.index[Fact('at', ('mk1', 'room1'))]
    assert validate_plan(task, _steps(result), state=world)  # the commander's delivery


def test_negotiation_returns_mk1_and_asks(usar):
    result = solve(problem_for(usar, 'negotiation'), encoding='factored')
    assert result.terms['deviation'] == pytest.approx(3)
    assert result.objective == pytest.approx(10 + 3 - 0.1)
    assert [r.sentence for r in result.requests] == [
        'Can you please not use mk1 from step 7 to 9?']
    assert result.requests[0].agent == 'commander'
    final = validate_plan(usar[1], _steps(result)).final_state
    assert final >> usar[1].index[Fact('at', ('mk1', 'room2'))] & 1  # (5a) restored
