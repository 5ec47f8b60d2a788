"""plan_executive in-process against in-process ExecutePlanStep servers (``harness``).

Covered: success, failure with reported facts, a timeout, the cancel on a re-plan (to the
same server and to another), a missing server, a rejected goal, deactivation, the lockstep
rule, the server's clock and the period step clock.
"""

from __future__ import annotations

import pytest
from cohab_core.execution import StepGoal, StepResult
from cohab_core.task import Fact
from cohab_executive.plan_executive_node import PlanExecutive
from cohab_ros.convert.robot import robot_state_from_msg
from cohab_ros.params import STEP_ACTION
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.parameter import Parameter

from cohab_msgs.msg import RobotState

from .harness import Loop, plan_msg

pytestmark = pytest.mark.ros

MOVE = StepGoal('robot', 'move', ('robot', 'room1', 'hall1'), 1)


def atoms(msg: RobotState) -> set[str]:
    return {'(' + ' '.join((a.predicate, *a.arguments)) + ')' for a in msg.state}


# -- results -------------------------------------------------------------------------------
def test_a_step_done_publishes_its_effects_and_what_was_perceived(loop: Loop) -> None:
    server = loop.server()
    loop.executive()
    start = loop.state(0)
    assert start.outcome == RobotState.NONE and '(at robot room1)' in atoms(start)
    loop.plans.publish(plan_msg(0, 'move robot room1 hall1', 'move robot hall1 hall2'))
    loop.until(lambda: server.goals, 'the first goal')
    assert server.goals[0][1] == MOVE
    server.end(0, StepResult(True, holds=(Fact.parse('(at mk1 hall1)'),)))
    msg = loop.until(lambda: loop.state(1), 'the state of step 1')
    assert msg.outcome == RobotState.SUCCEEDED and msg.last_action.action == 'move'
    assert {'(at robot hall1)', '(at mk1 hall1)'} <= atoms(msg)
    assert '(at robot room1)' not in atoms(msg)
    loop.until(lambda: len(server.goals) == 2, 'the goal of step 2')  # sent at once (wall)
    assert server.goals[1][1] == StepGoal('robot', 'move', ('robot', 'hall1', 'hall2'), 2)


def test_a_failed_action_reports_what_was_perceived_and_waits_for_a_replan(loop: Loop) -> None:
    server = loop.server()
    loop.executive()
    loop.plans.publish(plan_msg(0, 'pick_up_medkit robot mk1 room1', 'noop'))
    loop.until(lambda: server.goals, 'the first goal')
    server.end(0, StepResult(False, 'mk1 is not here', absent=(Fact.parse('(at mk1 room2)'),)))
    msg = loop.until(lambda: loop.state(1), 'the state of step 1')
    status = robot_state_from_msg(msg)
    assert msg.outcome == RobotState.FAILED and status.reason == 'mk1 is not here'
    assert '(at mk1 room2)' not in atoms(msg) and '(at robot room1)' in atoms(msg)
    loop.until(lambda: len(server.goals) == 2, 'the NOOP while the re-plan is awaited')
    assert server.goals[1][1] == StepGoal('robot', 'noop', (), 2)  # not the stale plan's
    loop.plans.publish(plan_msg(1, 'move robot room1 hall1'))
    loop.until(lambda: len(server.goals) == 3, 'the goal of the re-plan')
    assert server.goals[2][1] == StepGoal('robot', 'move', ('robot', 'room1', 'hall1'), 2)
    assert server.canceled == [StepGoal('robot', 'noop', (), 2)]


def test_a_server_that_owns_the_clock_sets_the_step(loop: Loop) -> None:
    server = loop.server()
    loop.executive(clock='lockstep')
    loop.plans.publish(plan_msg(0, 'noop'))
    loop.until(lambda: server.goals, 'the first goal')
    server.end(0, StepResult(False, 'late: the world is at step 3', clock_step=3))
    msg = loop.until(lambda: loop.state(3), 'the state of step 3')
    assert msg.outcome == RobotState.FAILED and msg.reason == 'late: the world is at step 3'


# -- failures without a result ---------------------------------------------------------------
def test_a_goal_without_a_result_times_out_and_is_canceled(loop: Loop) -> None:
    server = loop.server()
    loop.executive(timeouts=['move=0.5'])
    loop.plans.publish(plan_msg(0, 'move robot room1 hall1'))
    loop.until(lambda: server.goals, 'the goal')
    msg = loop.until(lambda: loop.state(1), 'the state of step 1')
    assert msg.outcome == RobotState.FAILED and msg.reason.startswith('timeout'), msg.reason
    assert '0.5 s' in msg.reason
    loop.until(lambda: server.canceled, 'the cancel of the timed-out goal')
    assert server.canceled == [MOVE]


def test_a_missing_server_fails_the_step(loop: Loop) -> None:
    loop.executive(servers=['move=/robot/nobody'], server_timeout=0.3)
    loop.plans.publish(plan_msg(0, 'move robot room1 hall1'))
    msg = loop.until(lambda: loop.state(1), 'the state of step 1')
    assert msg.outcome == RobotState.FAILED
    assert msg.reason == 'no action server /robot/nobody (waited 0.3 s)'


def test_a_rejected_goal_fails_the_step(loop: Loop) -> None:
    server = loop.server()
    server.accept = False
    loop.executive()
    loop.plans.publish(plan_msg(0, 'move robot room1 hall1'))
    msg = loop.until(lambda: loop.state(1), 'the state of step 1')
    assert msg.outcome == RobotState.FAILED
    assert msg.reason == f'goal rejected by {STEP_ACTION}'
    assert '(at robot room1)' in atoms(msg)  # unchanged


# -- cancels ---------------------------------------------------------------------------------
def test_a_replan_that_changes_the_step_cancels_the_goal_in_flight(loop: Loop) -> None:
    server = loop.server()
    loop.executive()
    loop.plans.publish(plan_msg(0, 'move robot room1 hall1'))
    loop.until(lambda: server.goals, 'the first goal')
    loop.plans.publish(plan_msg(0, 'move robot room1 hall1', 'noop'))  # same step 1
    loop.spin(0.3)
    assert not server.canceled and len(server.goals) == 1
    loop.plans.publish(plan_msg(0, 'noop', 'move robot room1 hall1'))
    loop.until(lambda: len(server.goals) == 2 and server.canceled, 'the re-plan\'s goal')
    assert server.canceled == [MOVE]  # the same server: the cancel, then the new goal
    assert server.goals[1][1] == StepGoal('robot', 'noop', (), 1)
    server.end(1, StepResult(True))
    msg = loop.until(lambda: loop.state(1), 'the state of step 1')
    assert msg.outcome == RobotState.SUCCEEDED and msg.last_action.action == 'noop'


def test_a_replan_to_another_server_waits_for_the_cancel(loop: Loop) -> None:
    mover, default = loop.server('/robot/move'), loop.server()
    loop.executive(servers=['move=/robot/move'])
    loop.plans.publish(plan_msg(0, 'move robot room1 hall1'))
    loop.until(lambda: mover.goals, 'the move')
    mover.cancel_ok = False  # the move is finishing: the cancel is refused
    loop.plans.publish(plan_msg(0, 'noop', 'noop'))
    loop.spin(0.5)
    assert not default.goals  # no second action for step 1 while the move runs
    mover.end(0, StepResult(True))
    msg = loop.until(lambda: loop.state(1), 'the state of step 1')
    assert msg.last_action.action == 'move' and msg.outcome == RobotState.SUCCEEDED
    loop.until(lambda: default.goals, 'the goal of step 2')
    assert default.goals[0][1] == StepGoal('robot', 'noop', (), 2)
    loop.plans.publish(plan_msg(1, 'move robot hall1 hall2'))  # accepted cancel this time
    loop.until(lambda: len(mover.goals) == 2, 'the move sent once the noop was canceled')
    assert default.canceled == [StepGoal('robot', 'noop', (), 2)]
    assert mover.goals[1][1] == StepGoal('robot', 'move', ('robot', 'hall1', 'hall2'), 2)


def test_deactivation_cancels_the_goal_in_flight(loop: Loop) -> None:
    server = loop.server()
    node = loop.executive()
    loop.plans.publish(plan_msg(0, 'move robot room1 hall1'))
    loop.until(lambda: server.goals, 'the goal')
    assert node.trigger_deactivate() == TransitionCallbackReturn.SUCCESS
    loop.until(lambda: server.canceled, 'the cancel')
    assert server.canceled == [MOVE] and loop.state(1) is None
    assert node.trigger_activate() == TransitionCallbackReturn.SUCCESS
    loop.until(lambda: len(server.goals) == 2, 'the goal sent again')
    assert server.goals[1][1] == MOVE


# -- when goals are sent -------------------------------------------------------------------------
def test_lockstep_acts_only_on_the_settled_plan_of_the_step(loop: Loop) -> None:
    server = loop.server()
    loop.executive(clock='lockstep')
    loop.plans.publish(plan_msg(0, 'move robot room1 hall1', awaiting=1))
    loop.spin(0.5)
    assert not server.goals  # a negotiation request is unanswered
    loop.plans.publish(plan_msg(0, 'move robot room1 hall1'))
    loop.until(lambda: server.goals, 'the goal of the settled plan')
    server.end(0, StepResult(True))
    loop.until(lambda: loop.state(1), 'the state of step 1')
    loop.spin(0.5)
    assert len(server.goals) == 1  # the plan of step 0 does not settle step 1
    loop.plans.publish(plan_msg(1, 'move robot hall1 hall2'))
    loop.until(lambda: len(server.goals) == 2, 'the goal of step 2')


def test_the_period_clock_ends_each_step_on_time(loop: Loop) -> None:
    server = loop.server()
    loop.executive(step_clock='period', step_period=0.6)
    loop.plans.publish(plan_msg(0, 'move robot room1 hall1', 'move robot hall1 hall2'))
    loop.until(lambda: server.goals, 'the first goal')
    server.end(0, StepResult(True))
    loop.spin(0.1)
    assert loop.state(1) is None or loop.state(1).outcome == RobotState.SUCCEEDED
    first = loop.until(lambda: loop.state(1), 'the end of step 1')
    assert first.outcome == RobotState.SUCCEEDED
    second = loop.until(lambda: loop.state(2), 'the end of step 2')  # goal 2 never ended
    assert second.outcome == RobotState.FAILED and 'step period' in second.reason
    assert server.goals[1][1].step == 2
    loop.until(lambda: server.canceled, 'the cancel of the unfinished goal')
    third = loop.until(lambda: loop.state(3), 'the end of step 3')  # waits for a re-plan
    assert third.last_action.action == 'noop' and third.outcome == RobotState.SUCCEEDED


def test_bad_settings_fail_configure(ros) -> None:
    context, _ = ros
    for params in ({'clock': 'lockstep', 'step_clock': 'period'}, {'servers': ['move']},
                   {'timeouts': ['move=-1']}, {'agent': 'commander'}):
        node = PlanExecutive(context=context, parameter_overrides=[
            Parameter(k, value=v) for k, v in params.items()])
        try:
            assert node.trigger_configure() == TransitionCallbackReturn.FAILURE, params
        finally:
            node.destroy_node()
    node = PlanExecutive(context=context)
    try:
        [result] = node.set_parameters([Parameter('default_server', value='bad name')])
        assert not result.successful and 'bad name' in result.reason
    finally:
        node.destroy_node()
