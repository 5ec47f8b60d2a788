"""C, U and S of section 4.2 on hand-written profiles and plans of the usar_eval robot.

The robot's task: room1 to room2 (3 moves), pick mk1 up, back to room1 (3 moves), triage,
drop mk1 off: 9 actions of cost 1. Profiles, at steps t = 0, 1, ...:

- G^mk1(t) = 0.5 at t = 5..7, 1.0 at t = 9, else 0 (mk2: no profile, 0);
- G^f(t) for f = (at mk1 room2): 1 at t = 0..4, 0.25 from t = 5 on (no other fluent has a
  profile: 0).

With d NOOPs first, the pick-up runs at step 4 + d and the drop-off at 9 + d, so (10)
gives g_{mk1,t} = 1 for t = 4 + d .. 8 + d, and the pick-up's demand reads G^f(3 + d).
"""

from __future__ import annotations

import pytest
from cohab_core.pddl import load_task
from cohab_core.profile import ProfileKind, ResourceProfile, make_set
from cohab_core.scenario import load_scenario
from cohab_core.task import Fact, GroundTask
from cohab_eval.metrics import Expected, expected
from cohab_planner.problem import PlanningProblem

ROBOT_OPTIMAL = ('(move robot room1 hall1)', '(move robot hall1 hall2)',
                 '(move_reverse robot hall2 room2)', '(pick_up_medkit robot mk1 room2)',
                 '(move robot room2 hall2)', '(move_reverse robot hall2 hall1)',
                 '(move_reverse robot hall1 room1)', '(conduct_triage robot room1)',
                 '(drop_off robot mk1 room1)')
TO_MK2 = ('(move robot room1 hall1)', '(move robot hall1 hall2)', '(move robot hall2 hall3)',
          '(move robot hall3 hall4)', '(move_reverse robot hall4 room4)',
          '(move_reverse robot room4 room3)', '(pick_up_medkit robot mk2 room3)')
USAGE = (0, 0, 0, 0, 0, 0.5, 0.5, 0.5, 0, 1.0, 0)
AT_MK1_ROOM2 = (1, 1, 1, 1, 1, 0.25)
HORIZON = 16


@pytest.fixture(scope='module')
def problem() -> PlanningProblem:
    scenario = load_scenario('usar_eval')
    task = load_task(scenario.robot.domain, scenario.robot.problem)
    profiles = make_set(0, [
        ResourceProfile('mk1', ProfileKind.USAGE, USAGE, source_agent='human'),
        ResourceProfile('mk1', ProfileKind.FLUENT, AT_MK1_ROOM2, Fact('at', ('mk1', 'room2')),
                        source_agent='human'),
    ])
    return PlanningProblem(task, HORIZON, profiles, scenario.resources, 'robot')


def indices(task: GroundTask, *actions: str) -> list[int | None]:
    """Operator indices of PDDL actions; None for ``noop``."""
    index = {op: k for k, op in enumerate(task.operators)}
    out: list[int | None] = []
    for text in actions:
        if text == 'noop':
            out.append(None)
            continue
        schema, *args = text.strip('()').split()
        op = task.operator(schema, tuple(args))
        assert op is not None, text
        out.append(index[op])
    return out


def test_the_profiles_read_as_written(problem: PlanningProblem) -> None:
    assert problem.usage['mk1'][:12] == (0, 0, 0, 0, 0, 0.5, 0.5, 0.5, 0, 1.0, 0, 0)
    assert problem.usage['mk2'] == (0.0,) * (HORIZON + 1)
    f = problem.task.index[Fact('at', ('mk1', 'room2'))]
    assert problem.fluent[f][:7] == (1, 1, 1, 1, 1, 0.25, 0.25)


@pytest.mark.parametrize(('delay', 'want'), [
    # g_{mk1,t} = 1 at t = 4..8: G^mk1 = 0, .5, .5, .5, 0; the demand reads G^f(3) = 1.
    (0, Expected(9.0, 1.5 / 5, 1.0)),
    # t = 5..9: .5, .5, .5, 0, 1 (the drop-off step 10 is free); G^f(4) = 1, not G^f(5).
    (1, Expected(9.0, 2.5 / 5, 1.0)),
    # t = 6..10: .5, .5, 0, 1, 0; G^f(5) = 0.25.
    (2, Expected(9.0, 2.0 / 5, 0.25)),
    # t = 8..12: 0, 1, 0, 0, 0; G^f(7) = 0.25.
    (4, Expected(9.0, 1.0 / 5, 0.25)),
])
def test_c_u_s_of_the_optimal_plan_delayed(problem: PlanningProblem, delay: int,
                                           want: Expected) -> None:
    plan = indices(problem.task, *['noop'] * delay, *ROBOT_OPTIMAL)
    assert expected(problem, plan) == want


def test_a_resource_and_fluent_without_profile_read_zero(problem: PlanningProblem) -> None:
    # mk2 picked up at step 7 and held at 7 only (the plan ends): U = G^mk2(7) = 0;
    # the demand (at mk2 room3) has no profile: S = G^f(6) = 0, defined, not None.
    plan = indices(problem.task, *TO_MK2)
    assert expected(problem, plan) == Expected(7.0, 0.0, 0.0)


def test_trailing_noops_cost_nothing_and_change_nothing(problem: PlanningProblem) -> None:
    plan = indices(problem.task, *ROBOT_OPTIMAL, 'noop', 'noop', 'noop')
    assert expected(problem, plan) == Expected(9.0, 0.3, 1.0)


def test_a_plan_without_resources_has_no_u_and_no_s(problem: PlanningProblem) -> None:
    assert expected(problem, [None] * HORIZON) == Expected(0.0, None, None)
    moves = indices(problem.task, '(move robot room1 hall1)', '(move_reverse robot hall1 room1)')
    assert expected(problem, moves) == Expected(2.0, None, None)


# -- the authors' rules (``paper=True``): their resource_plan.print_plan -------------------

def test_paper_u_is_zero_without_a_held_resource(problem: PlanningProblem) -> None:
    assert expected(problem, [None] * HORIZON, paper=True) == Expected(0.0, 0.0, None)
    moves = indices(problem.task, '(move robot room1 hall1)', '(move_reverse robot hall1 room1)')
    assert expected(problem, moves, paper=True).U == 0.0


@pytest.mark.parametrize('delay', [0, 1, 2, 4])
def test_paper_u_and_c_are_the_held_mean_and_the_cost(problem: PlanningProblem,
                                                      delay: int) -> None:
    plan = indices(problem.task, *['noop'] * delay, *ROBOT_OPTIMAL)
    ours, theirs = expected(problem, plan), expected(problem, plan, paper=True)
    assert (theirs.C, theirs.U, theirs.S) == (ours.C, ours.U, ours.S)


def test_paper_s_counts_only_the_positive_demands(problem: PlanningProblem) -> None:
    # The pick-up of mk2 reads (at mk2 room3), which has no profile (0): their S averages
    # nothing (undefined), where ours is the mean 0.
    plan = indices(problem.task, *TO_MK2)
    assert expected(problem, plan).S == 0.0
    assert expected(problem, plan, paper=True).S is None
