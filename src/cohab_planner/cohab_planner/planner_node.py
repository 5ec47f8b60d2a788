"""planner_node: the robot's IP planner over the humans' resource profiles (sections 2.4-3).

A thin adapter on the re-planning core (``cohab_planner.replanning.Replanner``), which owns
every rule: the settings (a parameter given, else the scenario's ``parameters``, else the
behaviour's preset), solving from the robot's state at its step, lost and used fluents,
agreements, the stable choice among optimal plans, and the negotiation fall-back.

Topics: ``recognition/profiles`` (ResourceProfiles, latched) in, ``robot/state`` (RobotState,
latched) in, ``human/negotiation_response`` (NegotiationResponse) in; ``robot/plan``
(RobotPlan, latched; ``awaiting_answers`` counts the requests asked and not answered) and
``robot/negotiation`` (NegotiationRequest, one per resource and human asked) out.

When it re-plans (``clock``): on the ``wall`` clock, on every profile update, on every robot
state that leaves the plan in effect (``execution.replan_reason``) and once every request
asked has been answered; on the ``lockstep`` clock (simulation, docs/closed_loop.md), once per
clock step, when it has both the robot's state and the profiles of that step, and again once
every request asked has been answered. Without a robot state the plan starts from the
robot's problem file at the profiles' origin (open loop: a bag replay).

Serves ``robot/plan_request`` (PlanRequest): a solve on demand against the latest profiles,
answered but not published. Its callback is a coroutine on the node's own executor, in a
callback group of its own, that waits for a request thread to solve, so no other callback of
the node waits for the solve and no second node is needed.

Profiles that arrive while a solve runs are coalesced: one pending slot, the newest wins,
taken by a worker thread. Invalid messages are logged with their topic and field and dropped;
the last good plan stays latched. A parameter change re-solves the latest profiles.
"""

from __future__ import annotations

import math
import queue
import threading

from cohab_core.errors import BeliefModelError, PlanningError, ProfileError
from cohab_core.names import load_agent_task
from cohab_core.profile import ProfileSet
from cohab_core.scenario import Scenario
from cohab_ros.lifecycle import run_node
from cohab_ros.msg_convert import (
    negotiation_answer_from_msg,
    plan_to_msg,
    profiles_from_msg,
    request_to_msg,
    robot_state_from_msg,
)
from cohab_ros.node_setup import ScenarioLifecycleNode, scenario_logged
from cohab_ros.params import (
    CLOCKS,
    choice_descriptor,
    double_descriptor,
    integer_descriptor,
    one_of,
    scenario_problem,
)
from cohab_ros.qos import EVENT_QOS, STATE_QOS
from rcl_interfaces.msg import ParameterDescriptor, ParameterType
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.parameter import Parameter
from rclpy.task import Future

from cohab_msgs.msg import NegotiationRequest, NegotiationResponse, ResourceProfiles, RobotPlan
from cohab_msgs.msg import RobotState as RobotStateMsg
from cohab_msgs.srv import PlanRequest

from .problem import BEHAVIOURS, MAX_HORIZON, WEIGHTS
from .replanning import PlanSettings, Replan, Replanner, resolve_settings
from .solve import ENCODINGS, MAX_TIME_LIMIT, MIN_TIME_LIMIT

SOLVE_PARAMS = ('horizon', 'behaviour', *WEIGHTS, 'time_limit', 'workers', 'encoding',
                'negotiation_refused')
WEIGHT_TEXTS = {
    'k1': 'weight of action cost', 'k2': 'weight of conflicts',
    'k3': 'reward of demanded resource fluents', 'k4': 'weight of negotiation deviation G - H',
    'epsilon': 'least G^f(t) a demanded fluent needs (11), <= 1',
    'demand_cost': "cost of each demand h_{f,t} = 1 (the authors' evaluation code: 0.01)",
    'usage_limit': 'the robot never holds λ where G^λ(t) >= this (a chance constraint on '
                   'conflicts), <= 1; 0 = none'}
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
        self._profiles: ProfileSet | None = None  # latest valid profiles
        self._robot_step: int | None = None  # the step of the latest robot state
        self._solved_step: int | None = None  # lockstep: the clock step last planned at
        self._lock = threading.Lock()  # the three fields above (executor and worker thread)
        self._plan_pub = self._nego_pub = None
        self._subs: list = []
        self._service = None
        self._requests: queue.Queue | None = None
        self._request_thread: threading.Thread | None = None

    # -- parameters ---------------------------------------------------------------------
    def _bad_param(self, p: Parameter) -> str:
        value = p.value
        if p.name == 'scenario':
            return scenario_problem(value, configured=self._scenario is not None)
        if p.name == 'behaviour':
            return one_of(value, ('', *BEHAVIOURS))
        if p.name == 'encoding':
            return one_of(value, ENCODINGS)
        if p.name == 'clock':
            return one_of(value, CLOCKS)
        if p.name in WEIGHTS:
            if math.isnan(value) or (value < 0 and value != -1.0):
                return f'{value!r} must be >= 0, or -1 for the preset value'
            if p.name in ('epsilon', 'usage_limit') and value > 1:
                return f'{value!r} must be in [0, 1], or -1 for the preset value'
        return ''

    def _after_params(self, params: list[Parameter]) -> None:
        if self._core is None or not any(p.name in SOLVE_PARAMS for p in params):
            return
        try:
            self._configure_core(self._core)
        except PlanningError as err:
            self.get_logger().error(f'parameters: {err}; the previous settings stay')
            return
        if self._profiles is not None:
            self.worker.put(self._profiles)  # re-solve the latest profiles with the new values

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
        core.encoding = self.get_parameter('encoding').value
        core.time_limit = self.get_parameter('time_limit').value
        core.workers = self.get_parameter('workers').value
        core.negotiation_refused = self.get_parameter('negotiation_refused').value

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
        self._nego_pub = self.create_lifecycle_publisher(NegotiationRequest,
                                                         'robot/negotiation', EVENT_QOS)
        self._subs = [
            self.create_subscription(ResourceProfiles, 'recognition/profiles',
                                     self._on_profiles, STATE_QOS),
            self.create_subscription(RobotStateMsg, 'robot/state', self._on_robot_state,
                                     STATE_QOS),
            self.create_subscription(NegotiationResponse, 'human/negotiation_response',
                                     self._on_answer, EVENT_QOS)]
        self._requests = queue.Queue(maxsize=MAX_REQUESTS)
        self._request_thread = threading.Thread(target=self._serve_requests,
                                                name='planner_plan_request', daemon=True)
        self._request_thread.start()
        # A group of its own: a coroutine waiting for its solve holds its callback group, and
        # in the default one it would hold back every other callback of the node meanwhile.
        self._service = self.create_service(PlanRequest, 'robot/plan_request', self._on_request,
                                            callback_group=MutuallyExclusiveCallbackGroup())
        self.worker.start()
        settings = core.settings
        return (f'scenario {scenario.name!r}, robot {core.robot!r}, '
                f'{len(core.task.operators)} ground actions, {settings.behaviour} '
                f'T={settings.horizon}')

    def teardown(self) -> None:
        """Stop the worker and the request thread, destroy what configure made."""
        super().teardown()
        self._stop_requests()
        self.destroy_entities(self._plan_pub, self._nego_pub, self._service, *self._subs)
        self._plan_pub = self._nego_pub = self._service = None
        self._subs = []
        self._scenario = self._core = self._profiles = None
        self._robot_step = self._solved_step = None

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
        if self._request_thread is not None:
            self._requests.put(None)
            self._request_thread.join(timeout=self.get_parameter('time_limit').value + 30.0)
            self._request_thread = None

    # -- input ----------------------------------------------------------------------------
    def _on_profiles(self, msg: ResourceProfiles) -> None:
        topic = self._subs[0].topic_name
        try:
            profiles = profiles_from_msg(msg)
            declared = set(self._scenario.resources.objects)
            for i, p in enumerate(profiles.profiles):
                if p.resource not in declared:
                    raise ProfileError(f'ResourceProfiles.profiles[{i}].resource: {p.resource!r}'
                                       f' is not a resource of the scenario '
                                       f'({", ".join(sorted(declared))})')
        except ProfileError as err:
            self.get_logger().error(f'{topic}: rejected, last plan kept: {err}')
            return
        with self._lock:
            self._profiles = profiles
        if not self._lockstep:
            self.worker.put(profiles)  # newest wins
        else:
            self._lockstep_ready()

    def _on_robot_state(self, msg: RobotStateMsg) -> None:
        topic = self._subs[1].topic_name
        core = self._core
        try:
            status = robot_state_from_msg(msg)
            if status.agent != core.robot:
                raise BeliefModelError(f'RobotState.agent: {status.agent!r} is not the robot '
                                       f'{core.robot!r}')
            reason = core.observe(status)
        except BeliefModelError as err:
            self.get_logger().error(f'{topic}: rejected: {err}')
            return
        with self._lock:
            self._robot_step = status.step
            profiles = self._profiles
        if self._lockstep:
            self._lockstep_ready()
        elif reason and profiles is not None:
            self.get_logger().info(f'{topic}: re-plan at step {status.step}: {reason}')
            self.worker.put(profiles)

    def _lockstep_ready(self) -> None:
        """Lockstep: plan once the robot's state and the profiles are at the same new step."""
        with self._lock:
            profiles, step = self._profiles, self._robot_step
            if (profiles is None or step is None or profiles.origin_step != step
                    or self._solved_step == step):
                return
            self._solved_step = step
        self.worker.put(profiles)

    def _on_answer(self, msg: NegotiationResponse) -> None:
        topic = self._subs[2].topic_name
        try:
            request, accepted, reason = negotiation_answer_from_msg(msg)
        except BeliefModelError as err:
            self.get_logger().error(f'{topic}: rejected: {err}')
            return
        steps = ', '.join(f'{i.first}-{i.last}' for i in request.intervals)
        self._core.answer(request, accepted)
        if accepted:
            self.get_logger().info(f'negotiation: {request.agent} accepted to leave '
                                   f'{request.resource} free at steps {steps}')
        else:
            self.get_logger().info(f'negotiation: {request.agent} refused {request.resource} '
                                   f'at steps {steps}{": " + reason if reason else ""}; '
                                   'falling back to compromise')
        with self._lock:
            profiles = self._profiles
        if profiles is not None and self._core.awaiting == 0:
            self.worker.put(profiles)  # every request answered: re-plan with the answers

    # -- plan requests ------------------------------------------------------------------------
    async def _on_request(self, request: PlanRequest.Request,
                          response: PlanRequest.Response) -> PlanRequest.Response:
        done = Future(executor=self.executor)
        done.add_done_callback(lambda _: None)  # set_result then wakes the executor
        try:
            self._requests.put_nowait((request, response, done))
        except queue.Full:
            response.success, response.message = False, 'busy: too many plan requests waiting'
            return response
        return await done

    def _serve_requests(self) -> None:
        while (job := self._requests.get()) is not None:
            request, response, done = job
            try:
                self._answer_request(request, response)
            except Exception as err:  # noqa: BLE001 - every request gets an answer
                response.success, response.message = False, f'{type(err).__name__}: {err}'
            try:
                done.set_result(response)
            except Exception:  # noqa: BLE001 - the executor is gone: nobody waits any more
                return

    def _answer_request(self, request: PlanRequest.Request,
                        response: PlanRequest.Response) -> None:
        core = self._core
        with self._lock:
            profiles = self._profiles or ProfileSet(0, ())
        try:
            problem = core.problem(profiles, self._settings(request.horizon, request.behaviour))
            result = core.solve(problem)
        except (PlanningError, ProfileError) as err:
            response.success, response.message = False, str(err)
            response.plan = RobotPlan(status='MODEL_INVALID', reason=str(err),
                                      origin_step=profiles.origin_step)
            return
        response.success = result.solved
        response.message = (f'{result.status} T={result.horizon} {result.behaviour} cost '
                            f'{result.cost:g}' if result.solved else result.reason)
        response.plan = plan_to_msg(result)
        response.plan.header.stamp = self.get_clock().now().to_msg()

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
                self._plan_pub.publish(RobotPlan(status='MODEL_INVALID', reason=str(err),
                                                 origin_step=origin))
            return
        if self.worker.active:
            self._publish(replan)

    def _publish(self, replan: Replan) -> None:
        result, origin = replan.result, replan.origin
        stamp = self.get_clock().now().to_msg()
        msg = plan_to_msg(result, origin)
        msg.awaiting_answers = replan.awaiting
        msg.header.stamp = stamp
        self._plan_pub.publish(msg)
        for request in replan.asked:
            nego = request_to_msg(request)
            nego.header.stamp = stamp
            self._nego_pub.publish(nego)
        text = (f'plan at step {origin}: {result.status} T={result.horizon} {result.behaviour} '
                f'cost {result.cost:g} objective {result.objective:.3f} in {result.seconds:.3f} s'
                + (' (plan in effect kept)' if replan.kept else '')
                + (f' ({result.reason})' if result.reason else '')
                + (f'; negotiated plan not acted on: {replan.fallback}' if replan.fallback
                   else ''))
        if result.solved:  # one severity per call site (rclpy refuses a change)
            self.get_logger().info(text)
        else:
            self.get_logger().warning(text)


def main(args: list[str] | None = None) -> None:
    """Run the planner node on a single-threaded executor (``cohab_ros.lifecycle.run_node``).

    Not rclpy's MultiThreadedExecutor: in Jazzy its spin loop re-yields a handed-off task
    until a pool thread starts it, busy-looping with the GIL held (ros2/rclpy#1547). Profile
    updates are solved by the worker thread, plan requests by the request thread, one solve
    at a time (``Replanner``); the executor thread only takes input and answers.
    """
    run_node(PlannerNode, args)
