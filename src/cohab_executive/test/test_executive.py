"""The executive's rules without ROS: which goal for which step, the state after a result."""

from __future__ import annotations

import math

import pytest
from cohab_core.errors import ExecutiveError
from cohab_core.execution import Outcome, PlanView, StepGoal, StepResult
from cohab_core.names import load_agent_task
from cohab_core.plan import Step
from cohab_core.scenario import load_scenario
from cohab_core.task import Fact
from cohab_executive.executive import Execution, assignments, seconds
from cohab_executive.poses import move_pose
from cohab_ros.convert.robot import (
    plan_view_from_msg,
    robot_state_from_msg,
    robot_state_to_msg,
    step_goal_from_msg,
    step_goal_to_msg,
    step_result_from_msg,
    step_result_to_msg,
)

from cohab_msgs.action import ExecutePlanStep
from cohab_msgs.msg import GroundAtom, PlanStep, RobotPlan

MOVE = ('move', ('robot', 'room1', 'hall1'))


@pytest.fixture(scope='module')
def task():
    scenario = load_scenario('usar')
    return load_agent_task(scenario, scenario.robot)


def plan(origin: int, *actions: tuple[str, tuple[str, ...]], status: str = 'OPTIMAL',
         awaiting: int = 0) -> PlanView:
    return PlanView(status, origin, tuple(Step(i, a, args) for i, (a, args) in
                                          enumerate(actions, start=1)), awaiting)


def facts(*texts: str) -> set[Fact]:
    return {Fact.parse(t) for t in texts}


# -- which plan step ---------------------------------------------------------------------------
def test_the_plan_step_of_a_clock_step() -> None:
    msg = RobotPlan(status='OPTIMAL', origin_step=3, steps=[
        PlanStep(index=1, action='move', arguments=['robot', 'room1', 'hall1']),
        PlanStep(index=2, action='noop'),
        PlanStep(index=3, action='Conduct_Triage', arguments=['robot', 'hall1'])])
    view = plan_view_from_msg(msg)
    assert view.action_at(4) == MOVE
    assert view.action_at(5) == ('noop', ())
    assert view.action_at(6) == ('conduct_triage', ('robot', 'hall1'))
    assert view.action_at(3) == view.action_at(7) == ('noop', ())  # outside the plan
    msg.status = 'INFEASIBLE'
    assert plan_view_from_msg(msg).action_at(4) == ('noop', ())


def test_a_bad_plan_message_names_the_field() -> None:
    msg = RobotPlan(status='OPTIMAL', steps=[PlanStep(index=1, action='move (x')])
    with pytest.raises(Exception, match=r'RobotPlan.steps\[0\].action'):
        plan_view_from_msg(msg)


def test_wall_clock_follows_the_latest_plan(task) -> None:
    run = Execution(task, 'robot')
    assert run.wanted() is None  # the first action waits for the first plan
    run.take_plan(plan(0, MOVE))
    assert run.wanted() == StepGoal('robot', *MOVE, 1)
    run.finish(run.wanted(), StepResult(True))
    assert run.step == 1
    assert run.wanted() == StepGoal('robot', 'noop', (), 2)  # past the plan's end


def test_wall_clock_waits_for_a_replan_after_a_failure(task) -> None:
    run = Execution(task, 'robot')
    run.take_plan(plan(0, MOVE, ('move', ('robot', 'hall1', 'hall2'))))
    run.finish(run.wanted(), StepResult(False, 'goal rejected'), answered=False)
    assert run.step == 1 and run.status.outcome is Outcome.FAILED
    assert run.wanted() is None  # the plan of step 0 is stale; nobody answered: nothing sent
    run.take_plan(plan(1, ('move', ('robot', 'room1', 'hall1'))))
    assert run.wanted() == StepGoal('robot', *MOVE, 2)
    run.finish(run.wanted(), StepResult(False, 'unmet (at robot room1)'))  # answered
    assert run.wanted() == StepGoal('robot', 'noop', (), 3)  # waits out the step meanwhile
    run.take_plan(plan(2, ('conduct_triage', ('robot', 'room1'))))
    assert run.wanted() == StepGoal('robot', 'conduct_triage', ('robot', 'room1'), 3)


def test_lockstep_only_acts_on_the_settled_plan_of_the_current_step(task) -> None:
    run = Execution(task, 'robot', lockstep=True)
    run.take_plan(plan(0, MOVE, awaiting=1))
    assert run.wanted() is None  # a request is unanswered
    run.take_plan(plan(0, MOVE))
    goal = run.wanted()
    assert goal == StepGoal('robot', *MOVE, 1)
    run.finish(goal, StepResult(True))
    assert run.wanted() is None  # the plan of step 0 is not the settled plan of step 1
    run.take_plan(plan(1, ('noop', ())))
    assert run.wanted() == StepGoal('robot', 'noop', (), 2)


# -- the state after a result --------------------------------------------------------------
def test_success_applies_the_effects_and_the_perceived_facts(task) -> None:
    run = Execution(task, 'robot')
    assert facts('(at robot room1)') <= set(run.status.state)
    status, notes = run.finish(StepGoal('robot', *MOVE, 1), StepResult(
        True, holds=(Fact.parse('(at mk1 hall1)'),), absent=(Fact.parse('(at mk2 room3)'),)))
    state = set(status.state)
    assert Fact.parse('(at robot hall1)') in state and Fact.parse('(at robot room1)') not in state
    assert Fact.parse('(at mk1 hall1)') in state and Fact.parse('(at mk2 room3)') not in state
    assert (status.step, status.outcome, status.action, status.args) == (
        1, Outcome.SUCCEEDED, *MOVE)
    assert notes == []


def test_failure_keeps_the_state_but_takes_what_was_perceived(task) -> None:
    run = Execution(task, 'robot')
    before = set(run.status.state)
    goal = StepGoal('robot', 'pick_up_medkit', ('robot', 'mk1', 'room1'), 1)
    status, _ = run.finish(goal, StepResult(False, 'mk1 was not there',
                                            absent=(Fact.parse('(at mk1 room2)'),)))
    assert status.outcome is Outcome.FAILED and status.reason == 'mk1 was not there'
    assert set(status.state) == before - facts('(at mk1 room2)')


def test_a_complete_view_and_the_servers_clock(task) -> None:
    run = Execution(task, 'robot')
    view = (Fact.parse('(at robot hall3)'), Fact.parse('(at mk1 room1)'),
            Fact.parse('(at robot nowhere)'))
    status, notes = run.finish(StepGoal('robot', *MOVE, 1),
                               StepResult(True, clock_step=5, holds=view, complete=True))
    assert set(status.state) == facts('(at robot hall3)', '(at mk1 room1)')
    assert status.step == run.step == 5
    assert len(notes) == 1 and '(at robot nowhere)' in notes[0]
    assert run.wanted() is None  # no plan yet


def test_the_robot_state_message_round_trip(task) -> None:
    run = Execution(task, 'robot')
    status, _ = run.finish(StepGoal('robot', *MOVE, 1), StepResult(False, 'blocked'))
    msg = robot_state_to_msg(status)
    assert msg.last_action.step == 1 and msg.outcome == 2
    assert robot_state_from_msg(msg) == status
    first = robot_state_to_msg(Execution(task, 'robot').status)
    assert first.outcome == 0 and not first.last_action.action


def test_goal_and_result_messages_round_trip() -> None:
    goal = StepGoal('robot', *MOVE, 4)
    assert step_goal_from_msg(step_goal_to_msg(goal)) == goal
    result = StepResult(False, 'unmet (at mk1 room2)', 3, (Fact.parse('(at robot room2)'),),
                        (Fact.parse('(at mk1 room2)'),), True)
    assert step_result_from_msg(step_result_to_msg(result)) == result
    assert step_result_from_msg(ExecutePlanStep.Result(success=True)).clock_step is None
    bad = ExecutePlanStep.Result(holds=[GroundAtom(predicate='at (')])
    with pytest.raises(Exception, match=r'ExecutePlanStep.Result.holds\[0\].predicate'):
        step_result_from_msg(bad)
    with pytest.raises(Exception, match='ExecutePlanStep.Goal.action: empty'):
        step_goal_from_msg(ExecutePlanStep.Goal(agent='robot', action=' '))


# -- settings ------------------------------------------------------------------------------
def test_schema_assignments() -> None:
    assert assignments(['Move = /robot/nav', 'noop=/robot/wait'], 'servers', str) == {
        'move': '/robot/nav', 'noop': '/robot/wait'}
    assert assignments(['move=300'], 'timeouts', seconds) == {'move': 300.0}
    for entries, match in ((['move'], r'servers\[0\]'), (['a=1', 'a=2'], 'twice'),
                           (['(move)=x'], 'schema=value')):
        with pytest.raises(ExecutiveError, match=match):
            assignments(entries, 'servers', str)
    for text in ('0', '-1', 'nan', 'inf', 'soon'):
        with pytest.raises(ExecutiveError, match=r'timeouts\[0\]'):
            assignments([f'move={text}'], 'timeouts', seconds)


# -- the example server's poses ------------------------------------------------------------
def test_a_move_ends_at_the_destinations_layout_position() -> None:
    layout = load_scenario('usar').layout
    pose = move_pose(layout, StepGoal('robot', *MOVE, 1))  # room1 (0, 2) -> hall1 (0, 0)
    assert (pose.x, pose.y) == (0.0, 0.0)
    assert pose.yaw == pytest.approx(-math.pi / 2)
    x, y, z, w = pose.quaternion()
    assert (x, y) == (0.0, 0.0) and z ** 2 + w ** 2 == pytest.approx(1.0)
    assert 2 * math.atan2(z, w) == pytest.approx(-math.pi / 2)
    with pytest.raises(ExecutiveError, match="'nowhere' has no position"):
        move_pose(layout, StepGoal('robot', 'move', ('robot', 'room1', 'nowhere'), 1))
    with pytest.raises(ExecutiveError, match='not a move'):
        move_pose(layout, StepGoal('robot', 'noop', (), 1))
