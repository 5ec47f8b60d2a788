"""planner_node: the robot's IP planner over the humans' resource profiles (sections 2.4-3).

A thin adapter on the re-planning core (``replanning.Replanner``), which owns every rule:
the settings (a parameter given, else the scenario's ``parameters``, else the behaviour's
preset), solving from the robot's state, lost and used fluents, agreements, the stable
choice among optimal plans, the negotiation fall-back; ``triggers`` says when it re-plans
(``clock``: wall, or lockstep in simulation, docs/closed_loop.md).

Topics: ``recognition/profiles`` (ResourceProfiles, latched) in, ``robot/state`` (RobotState,
latched) in, ``human/negotiation_response`` (NegotiationResponse, latched with a history, as
``robot/negotiation``: ``cohab_ros.qos.NEGOTIATION_QOS``) in; ``robot/plan``
(RobotPlan, latched; ``awaiting_answers`` counts the requests asked and not answered) and
``robot/negotiation`` (NegotiationRequest, one per resource and human asked) out.

Without a robot state the plan starts from the robot's problem file at the profiles' origin
(open loop: a bag replay). Serves ``robot/plan_request`` (PlanRequest): a solve on demand
against the latest profiles, answered but not published (``cohab_ros.service_thread``).
Profiles that arrive while a solve runs are coalesced: one pending slot, the newest wins,
taken by a worker thread. Invalid messages are logged with their topic and field and
dropped; the last good plan stays latched. A parameter change re-solves the latest profiles.
"""

from __future__ import annotations

from cohab_core.errors import BeliefModelError, MessageError, PlanningError, ProfileError
from cohab_core.names import load_agent_task
from cohab_core.profile import ProfileSet
from cohab_core.scenario import Scenario
from cohab_ros.convert.negotiation import answer_from_msg, request_to_msg
from cohab_ros.convert.profiles import profiles_from_msg
from cohab_ros.convert.robot import (
    invalid_plan_msg,
    invalid_plan_response,
    plan_response,
    plan_to_msg,
    robot_state_from_msg,
)
from cohab_ros.lifecycle import run_node
from cohab_ros.node_setup import ScenarioLifecycleNode, scenario_logged
from cohab_ros.params import (
    CLOCKS,
    choice_descriptor,
    double_descriptor,
    integer_descriptor,
    one_of,
    scenario_problem,
)
from cohab_ros.qos import NEGOTIATION_QOS, STATE_QOS
from cohab_ros.service_thread import ServiceThread
from rcl_interfaces.msg import ParameterDescriptor, ParameterType
from rclpy.parameter import Parameter

from cohab_msgs.msg import NegotiationRequest, NegotiationResponse, ResourceProfiles, RobotPlan
from cohab_msgs.msg import RobotState as RobotStateMsg
from cohab_msgs.srv import PlanRequest

from .negotiation import answer_text
from .problem import BEHAVIOURS, MAX_HORIZON, WEIGHT_TEXTS, WEIGHTS, weight_problem
from .replanning import PlanSettings, Replan, Replanner, resolve_settings
from .solve import ENCODINGS, MAX_TIME_LIMIT, MIN_TIME_LIMIT
from .triggers import Triggers

SOLVE_PARAMS = ('horizon', 'behaviour', *WEIGHTS, 'time_limit', 'workers', 'encoding',
                'negotiation_refused')
CHOICES = {'behaviour': ('', *BEHAVIOURS), 'encoding': ENCODINGS, 'clock': CLOCKS}
MAX_REQUESTS = 8
"""Plan requests waiting for the request thread at most; more are answered 'busy'."""


class PlannerNode(ScenarioLifecycleNode):
    """Lifecycle node re-solving the robot's plan as profiles and robot states arrive."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__(
            'planner_node', work=lambda _, profiles: self._replan(profiles),
            failure=lambda _, p: f'planning at step {p.origin_step} failed, last plan kept',
            stop_timeout=lambda: self.get_parameter('time_limit').value + 30.0, **kwargs)
        self.declare_parameter('horizon', 0, integer_descriptor(
            "plan length T in steps; 0 = the scenario's parameters.horizon, else the behaviour "
            "preset's (12, or 20 for opportunism)", 0, MAX_HORIZON))
        self.declare_parameter('behaviour', '', choice_descriptor(
            ('', *BEHAVIOURS), "objective preset of section 3; '' = the scenario's "
            'parameters.behaviour, else compromise; custom = the k1..k4, epsilon given '
            '(negotiating iff k4 > 0)'))
        for name, text in WEIGHT_TEXTS.items():
            self.declare_parameter(name, -1.0, double_descriptor(
                f"{text}; -1 = the behaviour preset's value", -1.0, 1e6))
        self.declare_parameter('time_limit', 10.0, double_descriptor(
            'solver time limit per solve, s', MIN_TIME_LIMIT, MAX_TIME_LIMIT))
        self.declare_parameter('workers', 2, integer_descriptor('CP-SAT search workers', 1, 64))
        self.declare_parameter('encoding', 'auto', choice_descriptor(
            ENCODINGS, 'IP encoding; auto lets the solver module choose'))
        self.declare_parameter('negotiation_refused', False, ParameterDescriptor(
            type=ParameterType.PARAMETER_BOOL,
            description='the humans refused to negotiate: negotiation falls back to '
                        'compromise (section 3.3)'))
        self.declare_parameter('clock', 'wall', choice_descriptor(
            CLOCKS, 'wall: re-plan on every input; lockstep: once per clock step, when the '
            "robot's state and the profiles of that step are both in (simulation)"))
        self.add_on_set_parameters_callback(self._check_params)
        self.add_post_set_parameters_callback(self._after_params)
        self._scenario: Scenario | None = None
        self._core: Replanner | None = None
        self._triggers = Triggers(lambda: self._lockstep)
        self._plan_pub = self._nego_pub = None
        self._subs: list = []
        self._service: ServiceThread | None = None

    # -- parameters ---------------------------------------------------------------------
    def _bad_param(self, p: Parameter) -> str:
        if p.name == 'scenario':
            return scenario_problem(p.value, configured=self._scenario is not None)
        if p.name in CHOICES:
            return one_of(p.value, CHOICES[p.name])
        return weight_problem(p.name, p.value) if p.name in WEIGHTS else ''

    def _after_params(self, params: list[Parameter]) -> None:
        if self._core is None or not any(p.name in SOLVE_PARAMS for p in params):
            return
        try:
            self._configure_core(self._core)
        except PlanningError as err:
            self.get_logger().error(f'parameters: {err}; the previous settings stay')
            return
        self._solve(self._triggers.latest)  # re-solve the latest profiles with the new values

    def _settings(self, horizon: int = 0, behaviour: str = '') -> PlanSettings:
        """The solve settings: a request's values, else the parameters, else the scenario's."""
        weights = {k: float(v) if (v := self.get_parameter(k).value) >= 0 else None
                   for k in WEIGHTS}
        return resolve_settings(
            self._scenario.parameters, where=str(self._scenario.path),
            behaviour=behaviour or self.get_parameter('behaviour').value or None,  # '': not given
            horizon=horizon or self.get_parameter('horizon').value or None, **weights)

    def _configure_core(self, core: Replanner) -> None:
        core.settings = self._settings()
        core.encoding, core.time_limit, core.workers, core.negotiation_refused = (
            self.get_parameter(n).value
            for n in ('encoding', 'time_limit', 'workers', 'negotiation_refused'))

    @property
    def _lockstep(self) -> bool:
        return self.get_parameter('clock').value == 'lockstep'

    # -- lifecycle ----------------------------------------------------------------------
    def configure(self, name: str) -> str:
        """Load the scenario and the robot's task; create publishers, subscriptions, service."""
        scenario = scenario_logged(self, name)
        if scenario.robot is None:
            raise BeliefModelError('no robot agent', str(scenario.path))
        self._scenario = scenario
        core = Replanner(load_agent_task(scenario, scenario.robot), scenario.resources,
                         scenario.robot.agent, self._settings())
        self._configure_core(core)
        self._core = core
        self._plan_pub = self.create_lifecycle_publisher(RobotPlan, 'robot/plan', STATE_QOS)
        self._nego_pub = self.create_lifecycle_publisher(
            NegotiationRequest, 'robot/negotiation', NEGOTIATION_QOS)
        self._subs = [
            self.create_subscription(ResourceProfiles, 'recognition/profiles',
                                     self._on_profiles, STATE_QOS),
            self.create_subscription(RobotStateMsg, 'robot/state', self._on_robot_state,
                                     STATE_QOS),
            self.create_subscription(NegotiationResponse, 'human/negotiation_response',
                                     self._on_answer, NEGOTIATION_QOS)]
        self._service = ServiceThread(self, PlanRequest, 'robot/plan_request',
                                      answer=self._answer_request, capacity=MAX_REQUESTS,
                                      thread_name='planner_plan_request', what='plan requests')
        self.worker.start()
        settings = core.settings
        return (f'scenario {scenario.name!r}, robot {core.robot!r}, '
                f'{len(core.task.operators)} ground actions, {settings.behaviour} '
                f'T={settings.horizon}')

    def teardown(self) -> None:
        """Stop the worker and the request thread, destroy what configure made."""
        super().teardown()
        self._stop_requests()
        self.destroy_entities(self._plan_pub, self._nego_pub, *self._subs)
        self._plan_pub = self._nego_pub = self._service = None
        self._subs = []
        self._scenario = self._core = None
        self._triggers.clear()

    @property
    def planner(self):  # noqa: ANN201 - cohab_planner.solve.Planner
        """The solver state of the re-planning core (None while unconfigured)."""
        return None if self._core is None else self._core.planner

    def interrupt(self) -> None:
        """Stop the solves running (worker, plan request) and every later one: the node goes."""
        if self._core is not None:
            self._core.planner.stop()

    def destroy_node(self) -> None:
        """Stop the request thread before the node goes."""
        self._stop_requests()
        super().destroy_node()

    def _stop_requests(self) -> None:
        if self._service is not None:  # ServiceThread.stop: once, later calls do nothing
            self._service.stop(timeout=self.get_parameter('time_limit').value + 30.0)

    # -- input ----------------------------------------------------------------------------
    def _on_profiles(self, msg: ResourceProfiles) -> None:
        try:
            profiles = profiles_from_msg(msg, self._scenario.resources.objects)
        except MessageError as err:
            self.get_logger().error(f'{self._subs[0].topic_name}: rejected, last plan kept: {err}')
            return
        self._solve(self._triggers.on_profiles(profiles))

    def _on_robot_state(self, msg: RobotStateMsg) -> None:
        topic = self._subs[1].topic_name
        try:
            status = robot_state_from_msg(msg, robot=self._core.robot)
            reason = self._core.observe(status)
        except BeliefModelError as err:
            self.get_logger().error(f'{topic}: rejected: {err}')
            return
        profiles = self._triggers.on_robot_state(status.step, reason)
        if profiles is not None and reason and not self._triggers.lockstep:
            self.get_logger().info(f'{topic}: re-plan at step {status.step}: {reason}')
        self._solve(profiles)

    def _on_answer(self, msg: NegotiationResponse) -> None:
        try:
            request, answer = answer_from_msg(msg)
        except MessageError as err:
            self.get_logger().error(f'{self._subs[2].topic_name}: rejected: {err}')
            return
        if not self._core.answer(request, answer.accepted):  # a repeat, or not asked here
            self.get_logger().info(f'negotiation: {answer_text(request, answer)}: '
                                    'not awaited, ignored')
            return
        self.get_logger().info(f'negotiation: {answer_text(request, answer)}')
        self._solve(self._triggers.on_answers(self._core.awaiting))

    def _solve(self, profiles: ProfileSet | None) -> None:
        if profiles is not None:
            self.worker.put(profiles)  # one pending slot: the newest wins

    # -- plan requests ------------------------------------------------------------------------
    def _answer_request(self, request: PlanRequest.Request) -> PlanRequest.Response:
        core, profiles = self._core, self._triggers.latest or ProfileSet(0, ())
        try:
            result = core.solve(core.problem(profiles, self._settings(request.horizon,
                                                                      request.behaviour)))
        except (PlanningError, ProfileError) as err:
            return invalid_plan_response(str(err), profiles.origin_step)
        response = plan_response(result)
        response.plan.header.stamp = self.get_clock().now().to_msg()
        return response

    # -- worker -----------------------------------------------------------------------------
    def _replan(self, profiles: ProfileSet) -> None:
        try:
            replan = self._core.replan(profiles)
        except PlanningError as err:
            step = self._core.step
            origin = profiles.origin_step if step is None else step
            self.get_logger().error(f'recognition/profiles at step {origin}: not plannable, '
                                    f'last plan kept: {err}')
            if self._lockstep and self.worker.active:  # the clock waits for a plan: say why
                self._plan_pub.publish(invalid_plan_msg(str(err), origin))
            return
        if self.worker.active:
            self._publish(replan)

    def _publish(self, replan: Replan) -> None:
        result, origin = replan.result, replan.origin
        stamp = self.get_clock().now().to_msg()
        msg = plan_to_msg(result, origin, replan.awaiting)
        msg.header.stamp = stamp
        self._plan_pub.publish(msg)
        for request in replan.asked:
            nego = request_to_msg(request)
            nego.header.stamp = stamp
            self._nego_pub.publish(nego)
        if result.solved:  # one severity per call site (rclpy refuses a change)
            self.get_logger().info(replan.summary)
        else:
            self.get_logger().warning(replan.summary)


def main(args: list[str] | None = None) -> None:
    """Run the planner node on a single-threaded executor (``cohab_ros.lifecycle.run_node``).

    Not rclpy's MultiThreadedExecutor: in Jazzy its spin loop re-yields a handed-off task,
    busy-looping with the GIL held (ros2/rclpy#1547). The worker thread solves profile
    updates, the request thread plan requests, one at a time; the executor only takes input.
    """
    run_node(PlannerNode, args)
