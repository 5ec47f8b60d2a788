"""Re-planning from the robot's reported state (execution.py) on the paper's compromise plan."""

from cohab_core.execution import Outcome, RobotStatus
from cohab_core.profile import ProfileKind
from cohab_core.task import Fact
from cohab_planner.execution import (
    PlanInEffect,
    forget_fluents,
    keep_agreements,
    lost_fluents,
    perceived,
    replan_reason,
)
from cohab_planner.problem import PlanningProblem
from cohab_planner.random_tasks import usar_problem
from cohab_planner.solve import solve

AT_MK2 = Fact('at', ('mk2', 'room3'))


def compromise():
    problem = usar_problem(12, behaviour='compromise')
    result = solve(problem)
    assert result.solved
    return problem, result, PlanInEffect(result, problem.task.init)


def status(problem, state, step, op=None, outcome=Outcome.SUCCEEDED, reason=''):
    return RobotStatus('robot', step, tuple(problem.task.facts_of(state)),
                       op.schema if op else '', op.args if op else (), outcome, reason)


def test_a_robot_on_its_plan_needs_no_replan() -> None:
    problem, result, plan = compromise()
    task = problem.task
    for step in range(len(result.steps) + 1):
        state = plan.expected(step)
        op = result.steps[step - 1] if step else None
        assert replan_reason(plan, task, status(problem, state, step, op), state) == ''


def test_a_failed_pick_up_is_a_replan_and_loses_the_medkit() -> None:
    problem, result, plan = compromise()
    task = problem.task
    k = next(t for t, op in enumerate(result.steps) if op and op.schema == 'pick_up_medkit')
    before = plan.expected(k)  # the robot in room3, before the pick-up
    taken = before & ~(1 << task.index[AT_MK2])  # someone took mk2
    failed = status(problem, taken, k + 1, result.steps[k], Outcome.FAILED, 'unmet (at mk2 room3)')
    reason = replan_reason(plan, task, failed, taken)
    assert 'failed at step' in reason and 'unmet (at mk2 room3)' in reason
    lost = lost_fluents(task, problem.resources, failed, taken)
    assert lost == {AT_MK2}
    assert perceived(lost, task, taken) == {AT_MK2}
    assert perceived(lost, task, before) == set()  # seen again: no longer lost
    forgotten = forget_fluents(problem.profiles, lost)
    for p in forgotten.profiles:
        if p.kind is ProfileKind.FLUENT and p.fluent == AT_MK2:
            assert set(p.values) == {0.0}
    # The re-plan from the robot's real state and step does not use mk2 any more.
    replanned = solve(PlanningProblem(task.with_init(taken), 12, forgotten.rebased(k + 1),
                                      problem.resources, problem.robot, problem.weights,
                                      problem.behaviour))
    assert replanned.solved and replanned.origin == k + 1
    assert all(op is None or 'mk2' not in op.args for op in replanned.steps)


def test_an_unexpected_state_is_a_replan() -> None:
    problem, result, plan = compromise()
    state = plan.expected(2)
    moved = plan.expected(3)
    reason = replan_reason(plan, problem.task, status(problem, moved, 2), moved)
    assert reason.startswith('state at step 2 differs from the plan')
    assert replan_reason(None, problem.task, status(problem, state, 2), state) == \
        'no plan in effect'


def test_an_agreement_zeroes_the_humans_usage_in_the_agreed_steps() -> None:
    problem, _, _ = compromise()
    profiles = problem.profiles
    usage = next(p for p in profiles.profiles
                 if p.kind is ProfileKind.USAGE and p.resource == 'mk1' and max(p.values) > 0)
    agent = usage.source_agent
    kept = keep_agreements(profiles, {(agent, 'mk1'): {7, 8, 9}})
    after = next(p for p in kept.profiles if p.key == usage.key)
    assert all(after.values[t] == 0.0 for t in (7, 8, 9))
    assert all(after.values[t] == usage.values[t] for t in range(len(usage.values))
               if t not in (7, 8, 9))
    assert keep_agreements(profiles, {}) is profiles
