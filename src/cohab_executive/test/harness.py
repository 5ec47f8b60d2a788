"""The plan executive's tests' harness: in-process ExecutePlanStep servers, a probe, one executor.

The executive, test servers (``Server``: each records its goals and cancels; the test ends
the goals) and a probe (the planner's ``/robot/plan``, the executive's ``/robot/state``) run
in the test's process on one executor, spun by the test, in a ROS domain of its own
(``domain_coordinator``), localhost-only.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import rclpy
from cohab_core.execution import StepGoal, StepResult
from cohab_executive.plan_executive_node import PlanExecutive
from cohab_ros.convert.robot import step_goal_from_msg, step_result_to_msg
from cohab_ros.held_goals import HeldGoals
from cohab_ros.params import STEP_ACTION
from cohab_ros.qos import state_qos
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.parameter import Parameter

from cohab_msgs.action import ExecutePlanStep
from cohab_msgs.msg import PlanStep, RobotPlan, RobotState

WAIT = 30.0
"""Seconds to wait for what must happen (discovery on a loaded machine is slow)."""

DRAIN = 20
"""Executor turns without waiting at the end of a test, for the tasks already scheduled (an
action server's execute coroutine never run warns "never awaited")."""


def plan_msg(origin: int, *actions: str, awaiting: int = 0) -> RobotPlan:
    steps = [PlanStep(index=i, action=text.split()[0], arguments=text.split()[1:])
             for i, text in enumerate(actions, start=1)]
    return RobotPlan(status='OPTIMAL', origin_step=origin, steps=steps,
                     horizon=len(steps), awaiting_answers=awaiting)


class Server:
    """An ExecutePlanStep server that records goals and cancels; the test ends the goals."""

    count = 0

    def __init__(self, context: Context, executor: SingleThreadedExecutor,
                 name: str = STEP_ACTION) -> None:
        Server.count += 1
        self.node = rclpy.create_node(f'test_server_{Server.count}', context=context)
        self.accept = True
        self.cancel_ok = True
        self.goals: list[tuple[float, StepGoal, Any]] = []
        self.canceled: list[StepGoal] = []
        self.held = HeldGoals(self.node, ExecutePlanStep, name, on_goal=self._on_goal,
                              on_cancel=self._on_cancel, accept=lambda _: self.accept)
        executor.add_node(self.node)

    def _on_goal(self, handle: Any) -> None:
        self.goals.append((time.monotonic(), step_goal_from_msg(handle.request), handle))

    def _on_cancel(self, handle: Any) -> Any:
        if not self.cancel_ok:
            return None
        self.canceled.append(step_goal_from_msg(handle.request))
        return step_result_to_msg(StepResult(False, 'canceled'))

    def end(self, index: int, result: StepResult) -> None:
        self.held.end(self.goals[index][2], 'succeed' if result.success else 'abort',
                      step_result_to_msg(result))

    def close(self) -> None:
        self.held.destroy()
        self.node.destroy_node()


class Loop:
    """The probe, the executives and servers of one test, spun together."""

    def __init__(self, context: Context, executor: SingleThreadedExecutor) -> None:
        self.context, self.executor = context, executor
        self.node = rclpy.create_node('probe', context=context)
        self.plans = self.node.create_publisher(RobotPlan, '/robot/plan', state_qos())
        self.states: list[RobotState] = []
        self.node.create_subscription(RobotState, '/robot/state', self.states.append,
                                      state_qos(100))
        executor.add_node(self.node)
        self.made: list[Any] = []

    def executive(self, **params: object) -> PlanExecutive:
        node = PlanExecutive(context=self.context, parameter_overrides=[
            Parameter(k, value=v) for k, v in {'scenario': 'usar', **params}.items()])
        self.made.append(node)
        self.executor.add_node(node)
        assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS
        assert node.trigger_activate() == TransitionCallbackReturn.SUCCESS
        self.until(lambda: self.state(0), 'the state of step 0')
        return node

    def server(self, name: str = STEP_ACTION) -> Server:
        server = Server(self.context, self.executor, name)
        self.made.append(server)
        return server

    def until(self, condition: Callable[[], object], what: str, timeout: float = WAIT) -> Any:
        deadline = time.monotonic() + timeout
        while not (value := condition()):
            if time.monotonic() > deadline:
                raise TimeoutError(f'{what}: not within {timeout:g} s')
            self.executor.spin_once(timeout_sec=0.02)
        return value

    def spin(self, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.02)

    def state(self, step: int) -> RobotState | None:
        return next((s for s in reversed(self.states) if s.step == step), None)

    def close(self) -> None:
        for _ in range(DRAIN):  # goals ended or canceled last: their execute tasks run now
            self.executor.spin_once(timeout_sec=0)
        for thing in reversed(self.made):
            if isinstance(thing, PlanExecutive):
                thing.trigger_shutdown()
                self.executor.remove_node(thing)
                thing.destroy_node()
            else:
                self.executor.remove_node(thing.node)
                thing.close()
        self.executor.remove_node(self.node)
        self.node.destroy_node()
