"""plan_executive: the robot executes ``/robot/plan``, one ExecutePlanStep goal per plan step.

It follows the latest ``/robot/plan`` (RobotPlan, latched) and sends the action of the next
clock step as an ExecutePlanStep goal (cohab_msgs/action) to the action server of that
action's schema (``servers``: ``schema=server`` entries; ``default_server`` for every other
schema, NOOP included), one goal at a time. Which plan step, when, and the state after it are
``executive.Execution``'s rules; one goal's course is a ``goal_runner.GoalRunner``.

- A re-plan that changes the action of the goal in flight cancels it. The new action goes
  at once to the same server (which takes the cancel, then the new goal, as a server that
  preempts does), to another server once the first has accepted the cancel (one that refuses
  it reports its result: the step is done).
- After every result it publishes ``/robot/state`` (RobotState, latched): the step, the state
  (the action's effects corrected by the facts the result reports) and the last action with
  its outcome. A missing server (``server_timeout``), a rejected goal, no result within the
  action's timeout (``timeouts``: ``schema=seconds``, else ``timeout``; the goal is canceled),
  an aborted goal or a failed action each end the step FAILED with a reason: the planner
  re-plans, and on the wall clock the plan's next action waits for that re-plan.
- Step 0 (its state: the robot's problem file) is published at the first activation.

The step clock (docs/closed_loop.md): ``step_clock`` = action (default), one step per goal
that ends, the next goal sent at once (``clock`` = wall) or from the settled plan of the new
step (``clock`` = lockstep, with the simulated world, which owns the clock: its results say
the step); ``step_clock`` = period, a step every ``step_period`` s: a goal still running at
the end of its step is canceled, the step FAILED. Deactivation cancels the goal in flight
(shutdown waits, briefly, for the server to confirm it). Parameters are fixed while configured.
"""

from __future__ import annotations

import time
from typing import Any

from cohab_core.errors import ExecutiveError
from cohab_core.execution import NOOP, StepGoal, StepResult
from cohab_core.names import load_agent_task
from cohab_ros.convert.robot import plan_view_from_msg, robot_state_to_msg
from cohab_ros.lifecycle import run_node
from cohab_ros.node_setup import ScenarioLifecycleNode, scenario_logged
from cohab_ros.params import (
    CLOCKS,
    STEP_ACTION,
    UNCONFIGURED,
    action_name_problem,
    choice_descriptor,
    double_descriptor,
    one_of,
    scenario_problem,
    string_array,
)
from cohab_ros.qos import STATE_QOS
from rcl_interfaces.msg import ParameterDescriptor, ParameterType
from rclpy.action import ActionClient
from rclpy.parameter import Parameter

from cohab_msgs.action import ExecutePlanStep
from cohab_msgs.msg import RobotPlan, RobotState

from .executive import Execution, assignments, seconds
from .goal_runner import GoalEnd, GoalRunner

STEP_CLOCKS = ('action', 'period')
SHUTDOWN_WAIT = 2.0
"""Seconds shutdown waits for the server to confirm the cancel of the goal in flight."""


def _server(text: str) -> str:
    """An action server's name (ValueError if it cannot be one)."""
    problem = action_name_problem(text)
    if problem:
        raise ValueError(problem)
    return text


class PlanExecutive(ScenarioLifecycleNode):
    """Lifecycle node executing the robot's plan through ExecutePlanStep action servers."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('plan_executive', agent="the robot's agent name; '' = the "
                         "scenario's robot", **kwargs)
        declare = self.declare_parameter
        declare('clock', 'wall', choice_descriptor(
            CLOCKS, 'wall: act on the latest plan; lockstep: only on the settled plan of the '
            'current step; ' + UNCONFIGURED))
        declare('step_clock', 'action', choice_descriptor(
            STEP_CLOCKS, 'action: one step per goal that ends; period: one step every '
            'step_period s; ' + UNCONFIGURED))
        declare('step_period', 1.0, double_descriptor(
            'seconds per step of the period step clock; ' + UNCONFIGURED, 0.01, 86400.0))
        declare('default_server', STEP_ACTION, ParameterDescriptor(
            type=ParameterType.PARAMETER_STRING,
            description='action server of every schema not in servers; ' + UNCONFIGURED))
        for name, example in (('servers', 'move=/robot/navigate'), ('timeouts', 'move=300')):
            declare(name, Parameter.Type.STRING_ARRAY, ParameterDescriptor(
                description=f"'schema=value' entries, e.g. '{example}'; {UNCONFIGURED}"))
        declare('timeout', 60.0, double_descriptor(
            'seconds a goal may run before it is canceled and the step FAILED; '
            + UNCONFIGURED, 0.01, 86400.0))
        declare('server_timeout', 10.0, double_descriptor(
            'seconds to wait for a missing action server before the step FAILED; '
            + UNCONFIGURED, 0.0, 3600.0))
        self.add_on_set_parameters_callback(self._check_params)
        self._core: Execution | None = None
        self._servers: dict[str, str] = {}
        self._timeouts: dict[str, float] = {}
        self._action_clients: dict[str, ActionClient] = {}
        self._flight: GoalRunner | None = None
        self._done: tuple[StepGoal, StepResult, bool] | None = None  # period: ended early
        self._cancels: list[Any] = []  # cancel requests of abandoned goals
        self._published = False
        self._ticker = None
        self._state_pub = self._plan_sub = None

    def _bad_param(self, p: Parameter) -> str:
        if self._core is not None:
            return 'cannot change while configured; clean up, then configure again'
        if p.name == 'clock':
            return one_of(p.value, CLOCKS)
        if p.name == 'step_clock':
            return one_of(p.value, STEP_CLOCKS)
        if p.name == 'scenario':
            return scenario_problem(p.value)
        if p.name == 'default_server':
            return action_name_problem(p.value)
        return ''

    def _get(self, name: str) -> Any:
        return self.get_parameter(name).value

    @property
    def _period(self) -> bool:
        return self._get('step_clock') == 'period'

    # -- lifecycle --------------------------------------------------------------------------
    def configure(self, name: str) -> str:
        """Load the robot's task; the action clients, the plan subscription, the publisher."""
        lockstep = self._get('clock') == 'lockstep'
        if lockstep and self._period:
            raise ExecutiveError('clock lockstep needs step_clock action (the world\'s clock)')
        default = self._get('default_server')
        servers = assignments(string_array(self, 'servers'), 'servers', _server)
        self._timeouts = assignments(string_array(self, 'timeouts'), 'timeouts', seconds)
        scenario = scenario_logged(self, name)
        robot, agent = scenario.robot, self.agent_param()
        if robot is None or agent not in ('', robot.agent):
            raise ExecutiveError('the scenario has no robot' if robot is None else
                                 f'agent {agent!r} is not the scenario\'s robot {robot.agent!r}')
        self._core = Execution(load_agent_task(scenario, robot), robot.agent, lockstep=lockstep)
        self._servers = {'': default, **servers}
        self._action_clients = {s: ActionClient(self, ExecutePlanStep, s)
                                for s in set(self._servers.values())}
        self._published, self._done = False, None
        self._state_pub = self.create_lifecycle_publisher(RobotState, '/robot/state',
                                                          STATE_QOS)
        self._plan_sub = self.create_subscription(RobotPlan, '/robot/plan', self._on_plan,
                                                  STATE_QOS)
        mapped = ''.join(f', {k}={v}' for k, v in servers.items())
        return (f'executing the plans of {robot.agent!r} via {default}{mapped}; clock '
                f'{self._get("clock")}, step clock {self._get("step_clock")}')

    def on_active(self) -> None:
        """Publish step 0 the first time; start the step clock; send the next goal."""
        if not self._published:
            self._publish()
        if self._period:
            self._ticker = self.create_timer(self._get('step_period'), self._on_tick)
        self._drive()

    def on_inactive(self) -> None:
        """Stop the step clock; cancel the goal in flight."""
        if self._ticker is not None:
            self.destroy_timer(self._ticker)
            self._ticker = None
        self._done = None
        self._abandon(self._flight, 'deactivated')

    def teardown(self) -> None:
        """Cancel the goal in flight; destroy the clients and entities of configure."""
        super().teardown()
        self.on_inactive()
        for client in self._action_clients.values():
            client.destroy()
        self._action_clients = {}
        self.destroy_entities(self._state_pub, self._plan_sub)
        self._state_pub = self._plan_sub = None
        self._core = None

    def finish(self) -> None:
        """Shutdown: deactivate (the goal in flight canceled), wait for the server to confirm."""
        super().finish()
        deadline = time.monotonic() + SHUTDOWN_WAIT
        for future in self._cancels:
            left = deadline - time.monotonic()
            if future.done() or left <= 0 or self.executor is None or not self.context.ok():
                continue
            self.executor.spin_until_future_complete(future, timeout_sec=left)

    # -- the plan and the goals -------------------------------------------------------------
    def _on_plan(self, msg: RobotPlan) -> None:
        plan = self.decode(plan_view_from_msg, msg, '/robot/plan')
        if plan is None or self._core is None:
            return
        self._core.take_plan(plan)
        self.get_logger().debug(f'/robot/plan: {plan.status} from step {plan.origin_step}')
        self._drive()

    def _drive(self) -> None:
        """Send the wanted goal, or cancel the goal in flight if the wanted action changed."""
        if not self._active or self._core is None or self._done is not None:
            return
        want = self._core.wanted()
        flight = self._flight
        if flight is not None:
            if want is None or want.same_action(flight.goal) or flight.canceling:
                return
            if self._server_of(want) != flight.server:  # the new goal once it is canceled
                self.get_logger().info(f'step {want.step}: re-plan: {want.label}; canceling '
                                       f'{flight.goal.label}')
                flight.cancel()
            else:  # the same server: the new goal first (it preempts), then the cancel
                self._start(want)
                self._abandon(flight, f're-plan: {want.label}')
        elif want is not None:
            self._start(want)

    def _server_of(self, goal: StepGoal) -> str:
        return self._servers.get(goal.action, self._servers[''])

    def _start(self, goal: StepGoal) -> None:
        server = self._server_of(goal)
        timeout = self._timeouts.get(goal.action, self._get('timeout'))
        self._flight = GoalRunner(self, self._action_clients[server], server, goal,
                                  timeout=timeout, server_timeout=self._get('server_timeout'),
                                  on_end=self._on_end, on_feedback=self._on_feedback)
        self.get_logger().debug(f'step {goal.step}: {goal.label} -> {server}')
        self._flight.start()

    def _on_feedback(self, goal: StepGoal, feedback: Any) -> None:
        self.get_logger().debug(f'step {goal.step}: {goal.label}: {feedback.phase} '
                                f'({feedback.progress:g})')

    def _on_end(self, runner: GoalRunner, end: GoalEnd) -> None:
        if runner is not self._flight:
            return
        self._flight = None
        if end.kind == 'canceled':
            self._drive()  # the step's action did not happen: the wanted one now
        elif self._period:
            self._done = (runner.goal, end.result, end.kind == 'done')  # ends at the tick
        else:
            self._complete(runner.goal, end.result, end.kind == 'done')

    def _on_tick(self) -> None:
        """Period clock: the step ends; a goal still running is canceled, the step FAILED."""
        core = self._core
        if core is None or not self._active:
            return
        done, self._done = self._done, None
        if done is None and self._flight is not None:
            goal = self._flight.goal
            self._abandon(self._flight, 'the step period ended')
            done = goal, StepResult(False, f'not done within the step period '
                                           f'({self._get("step_period"):g} s)'), False
        if done is None:  # no goal this step (no plan, or waiting for a re-plan): NOOP
            done = StepGoal(core.agent, NOOP, (), core.step + 1), StepResult(True), True
        self._complete(*done)

    def _complete(self, goal: StepGoal, result: StepResult, answered: bool) -> None:
        status, notes = self._core.finish(goal, result, answered)
        for note in notes:
            self.get_logger().warning(f'step {status.step}: {note}')
        if result.success:  # one logging call per severity (rclpy's rule for a call site)
            self.get_logger().info(f'step {status.step}: {goal.label} done')
        else:
            self.get_logger().warning(f'step {status.step}: {goal.label} FAILED: '
                                      f'{status.reason}')
        self._publish()
        self._drive()

    def _abandon(self, flight: GoalRunner | None, why: str) -> None:
        """Stop following ``flight`` (the goal in flight if it is); cancel it on its server."""
        if flight is None:
            return
        if flight is self._flight:
            self._flight = None
        future = flight.abandon()
        if future is not None:
            self._cancels = [f for f in self._cancels if not f.done()] + [future]
        self.get_logger().info(f'step {flight.goal.step}: {flight.goal.label} canceled ({why})')

    def _publish(self) -> None:
        msg = robot_state_to_msg(self._core.status)
        msg.header.stamp = self.get_clock().now().to_msg()
        self._state_pub.publish(msg)
        self._published = True


def main(args: list[str] | None = None) -> None:
    """Run the plan executive."""
    run_node(PlanExecutive, args)
