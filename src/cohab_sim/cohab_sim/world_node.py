"""world_node: the true world of a scenario (``cohab_sim.world``) and the shared step clock.

World step t is the execution of every agent's t-th action, from the true state s_{t-1} to
s_t: the one clock of the closed loop. At activation the node publishes step 0 (the initial
state), which starts the agents off; after WorldStep t each agent submits its action for the
pending step t + 1, and the node applies them (an agent that submitted none does NOOP, a later
submission for a step replaces an earlier one, one for a past step is dropped with a warning):

- ``clock`` = wall: every ``step_period`` seconds (an agent has one period to answer);
- ``clock`` = lockstep (tests and evaluation, docs/closed_loop.md): as soon as every agent
  has submitted. The simulated humans submit after each WorldStep, the plan executive only
  from the planner's settled plan of step t, so the step waits until the planner has answered
  everything of step t: an episode does not depend on the machine's speed.
  ``lockstep_timeout`` (s; 0 = for ever) bounds the wait: a silent agent then does NOOP.

Step 1 waits (at most ``start_timeout`` s) for every agent's action and for ``observers``
subscribers of ``/human/observations``: agents and world discover each other at their own
pace. Deactivation pauses the clock, ``max_steps`` (0: no limit) stops it.

Topics and the action server:
- ``/world/actions`` (AgentAction, reliable, volatile, depth 100) in: an agent's action;
- ``action_server`` (ExecutePlanStep, default ``/robot/execute_step``): the plan executive's
  goals (``step_goals``), each ended once its step is applied, with the agent's outcome and
  view (the true fluents of its task), from which the executive publishes ``/robot/state``;
- ``/world/steps`` (WorldStep, latched) out: each step's outcomes, holders and conflicts;
- ``/human/observations`` (HumanAction, reliable, volatile, depth 100) out: each human's
  successful non-NOOP action, ``step`` = the world step it was executed in.

``scenario``, ``action_server``, ``seed`` (random faults) and ``faults`` (``parse_fault``
texts, e.g. ``take mk1 by intruder at 4``) are fixed while configured.
"""

from __future__ import annotations

import time

from cohab_core.errors import SimulationError
from cohab_core.execution import StepGoal
from cohab_core.world_step import StepRecord
from cohab_ros.convert.world import action_from_msg, observation_msgs, step_to_msg
from cohab_ros.lifecycle import run_node
from cohab_ros.node_setup import ScenarioLifecycleNode, scenario_logged
from cohab_ros.params import (
    CLOCKS,
    STEP_ACTION,
    UNCONFIGURED,
    action_name_problem,
    choice_descriptor,
    double_descriptor,
    integer_descriptor,
    one_of,
    scenario_problem,
    string_array,
)
from cohab_ros.qos import STATE_QOS, STEP_HISTORY, event_qos, state_qos
from rcl_interfaces.msg import ParameterDescriptor, ParameterType
from rclpy.parameter import Parameter

from cohab_msgs.msg import AgentAction, HumanAction, WorldStep

from .step_goals import StepGoals
from .submissions import Submissions
from .world import MAX_STEPS, Action, World, describe, parse_fault

ACTION_QOS = event_qos(100)
"""Every agent's action for a step, and some ahead: deep enough for many agents."""

OBSERVATION_QOS = event_qos(100)
"""The humans' actions: one per human and step at most, far below the depth (the belief node
subscribes keep_all)."""

STEP_QOS = STATE_QOS
"""The latest step, latched: the clock a late agent starts from (the agents' subscriptions)."""

LOCKSTEP_POLL = 0.05
"""Seconds between two checks of the lockstep clock's start conditions and timeout."""


# -- the node ---------------------------------------------------------------------------------
class WorldNode(ScenarioLifecycleNode):
    """Lifecycle node holding the true World and stepping it every ``step_period``."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__('world_node', **kwargs)
        declare = self.declare_parameter
        declare('step_period', 1.0, double_descriptor(
            'seconds between two world steps (the shared step clock)', 0.01, 3600.0))
        declare('seed', 0, ParameterDescriptor(
            type=ParameterType.PARAMETER_INTEGER,
            description='seed of the world RNG (random faults); ' + UNCONFIGURED))
        declare('max_steps', 0, integer_descriptor(
            'stop the clock after this many steps; 0 = no limit', 0, MAX_STEPS))
        declare('start_timeout', 10.0, double_descriptor(
            'step 1 waits until every agent submitted an action for it, at most this long (s); '
            '0 = start at once', 0.0, 3600.0))
        declare('observers', 1, integer_descriptor(
            'step 1 also waits (at most start_timeout) for this many subscribers of '
            '/human/observations: the belief nodes, and a recorder if one runs', 0, 100))
        declare('clock', 'wall', choice_descriptor(
            CLOCKS, 'wall: a step every step_period; lockstep: a step as soon as every agent '
            'submitted its action for it'))
        declare('lockstep_timeout', 60.0, double_descriptor(
            'lockstep: an agent silent this long (s) after a step does NOOP; 0 = wait for ever',
            0.0, 86400.0))
        declare('faults', Parameter.Type.STRING_ARRAY, ParameterDescriptor(
            description='scheduled faults, e.g. "take mk1 by intruder at 4" or "take mk2 '
                        'with probability 0.05"; ' + UNCONFIGURED))
        declare('action_server', STEP_ACTION, ParameterDescriptor(
            type=ParameterType.PARAMETER_STRING,
            description='the ExecutePlanStep server of the agents\' goals; ' + UNCONFIGURED))
        self.add_on_set_parameters_callback(self._check_params)
        self.add_post_set_parameters_callback(self._after_params)
        self._world: World | None = None
        self._actions = Submissions(())
        self._reached: set[str] = set()
        self._stopped = False
        self._start_by: float | None = None  # waiting for the agents until this time
        self._published_at = 0.0  # monotonic time the latest step was published
        self._timer = None
        self._step_pub = self._obs_pub = self._sub = None
        self._goals: StepGoals | None = None

    # -- parameters -------------------------------------------------------------------------
    def _bad_param(self, p: Parameter) -> str:
        if p.name in ('scenario', 'seed', 'faults', 'action_server') and self._world is not None:
            return 'cannot change while configured; clean up, then configure again'
        if p.name == 'scenario':
            return scenario_problem(p.value)
        if p.name == 'action_server':
            return action_name_problem(p.value)
        if p.name == 'clock':
            if self._timer is not None:
                return 'cannot change while active; deactivate first'
            return one_of(p.value, CLOCKS)
        if p.name == 'faults':
            for text in p.value or ():
                try:
                    parse_fault(text)
                except SimulationError as err:
                    return str(err)
        return ''

    def _after_params(self, params: list[Parameter]) -> None:
        if self._timer is not None and any(p.name == 'step_period' for p in params):
            self._start_clock()

    # -- lifecycle --------------------------------------------------------------------------
    def configure(self, name: str) -> str:
        """Load the scenario, build the world and its faults; create publishers."""
        faults = [parse_fault(t) for t in string_array(self, 'faults')]
        world = World(scenario_logged(self, name), faults=faults, seed=self._get('seed'))
        if world.robot is None:
            raise SimulationError('the scenario has no robot')
        self._world = world
        self._actions = Submissions(world.agents)
        self._reached = {a for a in world.agents if world.reached(a)}
        self._stopped = False
        self._step_pub = self.create_lifecycle_publisher(WorldStep, '/world/steps',
                                                         state_qos(STEP_HISTORY))
        self._obs_pub = self.create_lifecycle_publisher(HumanAction, '/human/observations',
                                                        OBSERVATION_QOS)
        self._sub = self.create_subscription(AgentAction, '/world/actions', self._on_action,
                                             ACTION_QOS)
        self._goals = StepGoals(self, self._get('action_server'),
                                submit=self._on_goal, withdraw=self._actions.withdraw,
                                clock=lambda: world.current_step, view=world.view)
        return (f'scenario {world.scenario.name!r}, agents {", ".join(world.agents)}, '
                f'{len(world.task.facts)} fluents, {len(faults)} fault(s)')

    def on_active(self) -> None:
        """Publish the current step (step 0 at first) and start the clock."""
        world = self._world
        if world.current_step == 0:
            timeout = self._get('start_timeout')
            self._start_by = time.monotonic() + timeout if timeout > 0 else None
            self._publish_step(StepRecord(0, (), world.holders()))
        self._start_clock()

    def on_inactive(self) -> None:
        """Pause the clock; submissions keep being stored."""
        self._stop_clock()

    def teardown(self) -> None:
        """Forget the world; destroy the clock and the entities made by configure."""
        super().teardown()
        self._stop_clock()
        if self._goals is not None:
            self._goals.destroy()
            self._goals = None
        self.destroy_entities(self._step_pub, self._obs_pub, self._sub)
        self._step_pub = self._obs_pub = self._sub = None
        self._world = None

    def _get(self, name: str) -> object:
        return self.get_parameter(name).value

    @property
    def _lockstep(self) -> bool:
        return self._get('clock') == 'lockstep'

    def _start_clock(self) -> None:
        self._stop_clock()
        if not self._stopped:
            period = LOCKSTEP_POLL if self._lockstep else self._get('step_period')
            self._timer = self.create_timer(period, self._on_tick)

    def _stop_clock(self) -> None:
        if self._timer is not None:
            self.destroy_timer(self._timer)
            self._timer = None

    # -- callbacks --------------------------------------------------------------------------
    def _on_action(self, msg: AgentAction) -> None:
        topic = '/world/actions'
        decoded = self.decode(action_from_msg, msg, f'{topic}: AgentAction step {msg.step}')
        if decoded is not None and self._world is not None:
            agent, action = decoded
            if self._submit(agent, int(msg.step), action, topic):
                self._goals.supersede(agent, int(msg.step), topic)

    def _on_goal(self, goal: StepGoal) -> str:
        """An ExecutePlanStep goal: the agent's action for the pending step ('' or why not)."""
        where = f'ExecutePlanStep {goal.agent} {goal.label}'
        return self._submit(goal.agent, goal.step, (goal.action, goal.args), where, True)

    def _submit(self, agent: str, step: int, action: Action, where: str,
                pending_only: bool = False) -> str:
        """Take a submission, apply the pending step if it can be (lockstep); '' or why not."""
        current = self._world.current_step
        reason = self._actions.add(agent, step, action, current, pending_only=pending_only)
        if reason:
            self.get_logger().warning(f'{where}: {reason}; dropped', throttle_duration_sec=2.0)
        elif self._lockstep and step == current + 1:
            self._on_tick()
        return reason

    def _on_tick(self) -> None:
        world = self._world
        if world is None or not self._active:
            return
        limit = self._get('max_steps')
        if limit and world.current_step >= limit:
            self._stopped = True
            self._stop_clock()
            self.get_logger().info(f'max_steps {limit} reached: the clock stops')
            return
        t = world.current_step + 1
        silent = self._actions.silent(t)
        if self._start_by is not None:
            unheard = self._obs_pub.get_subscription_count() < self._get('observers')
            missing = silent + ['/human/observations'] * unheard
            if missing and time.monotonic() < self._start_by:
                return  # step 1 waits for every agent and listener (start_timeout)
            if missing:
                self.get_logger().warning(f'start_timeout: no action for step 1 from, or no '
                                          f'subscriber of, {", ".join(missing)}; starting')
            self._start_by = None
        elif self._lockstep and silent:
            timeout = self._get('lockstep_timeout')
            if not timeout or time.monotonic() - self._published_at < timeout:
                return  # the lockstep clock waits for every agent's action
            self.get_logger().warning(f'lockstep_timeout: no action for step {t} from '
                                      f'{", ".join(silent)} after {timeout:g} s; NOOP')
        record = world.step(self._actions.take(t))
        for fault in record.faults:  # one call site per severity (rclpy's logger rule)
            if fault.applied:
                self.get_logger().warning(f'step {t}: fault {fault.fault}')
            else:
                self.get_logger().error(f'step {t}: fault {fault.fault} not applied: '
                                        f'{fault.reason}')
        self.get_logger().info(describe(record))
        for agent in world.agents:
            if agent not in self._reached and world.reached(agent):
                self._reached.add(agent)
                self.get_logger().info(f'step {t}: {agent} reached its goal')
        self._publish_step(record)
        self._goals.applied(t, {o.agent: (o.succeeded, o.reason) for o in record.outcomes})

    def _publish_step(self, record: StepRecord) -> None:
        world = self._world
        if world is None or not self._active:
            return
        self._published_at = time.monotonic()
        stamp = self.get_clock().now().to_msg()
        msg = step_to_msg(record, [agent for agent in world.agents if world.reached(agent)])
        msg.header.stamp = stamp
        self._step_pub.publish(msg)
        for obs in observation_msgs(record, world.humans):
            obs.header.stamp = stamp
            self._obs_pub.publish(obs)


def main(args: list[str] | None = None) -> None:
    """Run the world node."""
    run_node(WorldNode, args)
