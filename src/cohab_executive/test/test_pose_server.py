"""pose_server in-process, driven by plan_executive: a move becomes a PoseStamped on the map.

The executive maps ``move`` to the pose server and everything else to a test server; the
probe reads the poses on ``/goal_pose`` and the executive's ``/robot/state``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import pytest
from cohab_core.execution import StepGoal, StepResult
from cohab_executive.pose_server_node import PoseServer
from geometry_msgs.msg import PoseStamped
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.parameter import Parameter

from cohab_msgs.msg import RobotState

from .harness import Loop, plan_msg

pytestmark = pytest.mark.ros


@pytest.fixture
def poses(ros) -> Iterator[tuple[Loop, PoseServer, list[PoseStamped]]]:
    loop = Loop(*ros)
    server = PoseServer(context=loop.context, parameter_overrides=[
        Parameter('scenario', value='usar'), Parameter('travel_time', value=0.2)])
    received: list[PoseStamped] = []
    loop.node.create_subscription(PoseStamped, '/goal_pose', received.append, 10)
    loop.executor.add_node(server)
    try:
        assert server.trigger_configure() == TransitionCallbackReturn.SUCCESS
        assert server.trigger_activate() == TransitionCallbackReturn.SUCCESS
        yield loop, server, received
    finally:
        loop.close()
        server.trigger_shutdown()
        loop.executor.remove_node(server)
        server.destroy_node()


def test_a_move_is_sent_as_the_pose_of_its_destination(poses) -> None:
    loop, _, received = poses
    other = loop.server()
    loop.executive(servers=['move=/robot/move_to_pose', 'move_reverse=/robot/move_to_pose'])
    loop.plans.publish(plan_msg(0, 'move robot room1 hall1', 'move robot hall1 hall2', 'noop'))
    first = loop.until(lambda: loop.state(1), 'the state of step 1')
    assert first.outcome == RobotState.SUCCEEDED and first.last_action.action == 'move'
    pose = received[0]
    assert pose.header.frame_id == 'map'
    assert (pose.pose.position.x, pose.pose.position.y) == (0.0, 0.0)  # hall1
    yaw = 2 * math.atan2(pose.pose.orientation.z, pose.pose.orientation.w)
    assert yaw == pytest.approx(-math.pi / 2)  # from room1 (0, 2) down to hall1
    loop.until(lambda: loop.state(2), 'the state of step 2')
    assert (received[1].pose.position.x, received[1].pose.position.y) == (2.0, 0.0)  # hall2
    loop.until(lambda: other.goals, 'the noop at the other server')
    assert other.goals[0][1] == StepGoal('robot', 'noop', (), 3)
    other.end(0, StepResult(True))
    loop.until(lambda: loop.state(3), 'the state of step 3')


def test_a_move_off_the_map_fails_with_the_reason(poses) -> None:
    loop, _, received = poses
    loop.executive(default_server='/robot/move_to_pose')
    loop.plans.publish(plan_msg(0, 'conduct_triage robot room1'))
    msg = loop.until(lambda: loop.state(1), 'the state of step 1')
    assert msg.outcome == RobotState.FAILED and 'is not a move' in msg.reason
    assert not received
