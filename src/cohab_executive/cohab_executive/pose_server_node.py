"""pose_server: an example robot action server, the moves of a plan as map poses.

It serves ExecutePlanStep (``action_server``, default ``/robot/move_to_pose``): a goal
``move robot A B`` becomes a ``geometry_msgs/PoseStamped`` goal at B's position in the
scenario's ``layout`` (frame ``frame``, facing from A to B; ``poses.move_pose``), published
on ``pose_topic`` (default ``/goal_pose``, the topic Nav2's bt_navigator takes a goal pose
from), and the step succeeds ``travel_time`` seconds later. A goal it cannot place (no
position for B, not one of the ``moves`` schemas) ends failed with the reason at once; a
cancel stops the wait.

On a robot with Nav2, ``_on_goal`` is where to send that pose as a NavigateToPose goal and
end the step on its result instead of the timer (docs/robot_integration.md shows the code).
Map the plan executive's move schemas to this server (``servers``:
``move=/robot/move_to_pose``); other schemas go to the robot's other servers.
"""

from __future__ import annotations

from typing import Any

from cohab_core.errors import CohabError, clipped
from cohab_core.execution import StepResult
from cohab_ros.convert.robot import (
    feedback_to_msg,
    pose_to_msg,
    step_goal_from_msg,
    step_result_to_msg,
)
from cohab_ros.held_goals import HeldGoals
from cohab_ros.lifecycle import run_node
from cohab_ros.node_setup import ScenarioLifecycleNode, scenario_logged
from cohab_ros.params import (
    UNCONFIGURED,
    action_name_problem,
    double_descriptor,
    scenario_problem,
)
from cohab_ros.qos import EVENT_QOS
from geometry_msgs.msg import PoseStamped
from rcl_interfaces.msg import ParameterDescriptor, ParameterType
from rclpy.action.server import ServerGoalHandle
from rclpy.parameter import Parameter

from cohab_msgs.action import ExecutePlanStep

from .poses import MOVES, move_pose


class PoseServer(ScenarioLifecycleNode):
    """Lifecycle node turning move goals into PoseStamped goals on the scenario's map."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('pose_server', **kwargs)
        for name, value, text in (
                ('action_server', '/robot/move_to_pose', 'the ExecutePlanStep server it runs'),
                ('pose_topic', '/goal_pose', 'where each goal pose is published'),
                ('frame', 'map', "the frame of the layout's positions")):
            self.declare_parameter(name, value, ParameterDescriptor(
                type=ParameterType.PARAMETER_STRING, description=f'{text}; {UNCONFIGURED}'))
        self.declare_parameter('moves', list(MOVES), ParameterDescriptor(
            type=ParameterType.PARAMETER_STRING_ARRAY,
            description=f'the move schemas it serves; {UNCONFIGURED}'))
        self.declare_parameter('travel_time', 1.0, double_descriptor(
            'seconds from the pose published to the step done (a stand-in for Nav2)', 0.0,
            3600.0))
        self.add_on_set_parameters_callback(self._check_params)
        self._layout: dict[str, tuple[float, float]] | None = None
        self._moves: tuple[str, ...] = ()
        self._goals: HeldGoals | None = None
        self._travels: dict[bytes, Any] = {}  # goal id -> the timer ending it
        self._pose_pub = None

    def _bad_param(self, p: Parameter) -> str:
        if p.name in ('scenario', 'action_server', 'pose_topic', 'frame', 'moves') \
                and self._layout is not None:
            return 'cannot change while configured; clean up, then configure again'
        if p.name in ('action_server', 'pose_topic'):
            return action_name_problem(p.value)
        return scenario_problem(p.value) if p.name == 'scenario' else ''

    def configure(self, name: str) -> str:
        """Read the scenario's layout; the pose publisher and the action server."""
        self._layout = dict(scenario_logged(self, name).layout)
        self._moves = tuple(m.strip().lower() for m in self.get_parameter('moves').value)
        get = self.get_parameter
        self._pose_pub = self.create_lifecycle_publisher(PoseStamped, get('pose_topic').value,
                                                         EVENT_QOS)
        self._goals = HeldGoals(self, ExecutePlanStep, get('action_server').value,
                                on_goal=self._on_goal, on_cancel=self._on_cancel)
        return (f'{len(self._layout)} layout positions, goals on '
                f'{get("action_server").value}, poses on {get("pose_topic").value}')

    def on_inactive(self) -> None:
        """Goals in progress end failed: the robot stopped."""
        for key in list(self._travels):
            self._done(key, StepResult(False, 'the pose server was deactivated'))

    def teardown(self) -> None:
        """End the goals in progress; destroy the server and the publisher."""
        super().teardown()
        if self._goals is not None:
            self.on_inactive()
            self._goals.destroy()
        self.destroy_entities(self._pose_pub)
        self._goals = self._pose_pub = self._layout = None

    # -- goals ------------------------------------------------------------------------------
    def _on_goal(self, handle: ServerGoalHandle) -> None:
        try:
            goal = step_goal_from_msg(handle.request)
            if not self._active:
                raise CohabError('the pose server is not active')
            pose = move_pose(self._layout, goal, self._moves)
        except CohabError as err:
            self._goals.end(handle, 'abort', step_result_to_msg(
                StepResult(False, clipped(str(err)))))
            return
        msg = pose_to_msg(pose.x, pose.y, pose.quaternion(), self.get_parameter('frame').value)
        msg.header.stamp = self.get_clock().now().to_msg()
        self._pose_pub.publish(msg)  # with Nav2: send NavigateToPose(pose=msg) here instead
        handle.publish_feedback(feedback_to_msg(
            f'moving to {goal.args[-1]} ({pose.x:g}, {pose.y:g})'))
        key = bytes(handle.goal_id.uuid)
        self._travels[key] = (handle, self.create_timer(
            max(self.get_parameter('travel_time').value, 1e-3),
            lambda: self._done(key, StepResult(True))))

    def _on_cancel(self, handle: ServerGoalHandle) -> ExecutePlanStep.Result | None:
        key = bytes(handle.goal_id.uuid)
        if key not in self._travels:
            return None
        self.destroy_timer(self._travels.pop(key)[1])
        return step_result_to_msg(StepResult(False, 'canceled'))

    def _done(self, key: bytes, result: StepResult) -> None:
        entry = self._travels.pop(key, None)
        if entry is not None:
            handle, timer = entry
            self.destroy_timer(timer)
            self._goals.end(handle, 'succeed' if result.success else 'abort',
                            step_result_to_msg(result))


def main(args: list[str] | None = None) -> None:
    """Run the example pose server."""
    run_node(PoseServer, args)
