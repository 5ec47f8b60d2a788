"""planner_node: the robot's IP planner over the humans' resource profiles (sections 2.4-3).

Subscribes ``recognition/profiles`` (ResourceProfiles, latched); on every update it
re-solves, hinted by the previous solution, and publishes ``robot/plan`` (RobotPlan,
latched) and, when negotiating, one ``robot/negotiation`` (NegotiationRequest) per
resource asked for. Serves ``robot/plan_request`` (PlanRequest): a solve on demand
against the latest profiles, answered but not published.

Profiles that arrive while a solve runs are coalesced: one pending slot, the newest wins,
taken by a worker thread. Invalid profiles (NaN, wrong lengths, undeclared resources) are
logged and dropped; the last good plan stays latched. A parameter change re-solves the
latest profiles.
"""

from __future__ import annotations

import math
import threading
from dataclasses import replace

import rclpy
from cohab_belief.errors import BeliefModelError
from cohab_belief.msg_convert import profiles_from_msg
from cohab_belief.pddl import load_task
from cohab_belief.profile import ProfileError, ProfileSet
from cohab_belief.scenario import Scenario, load_scenario, resolve
from cohab_belief.task import GroundTask
from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
    SetParametersResult,
)
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from cohab_msgs.msg import NegotiationRequest as NegotiationMsg
from cohab_msgs.msg import ObjectiveTerm, PlanStep, ResourceProfiles, RobotPlan, StepInterval
from cohab_msgs.srv import PlanRequest

from .errors import PlanningError
from .negotiation import without_negotiation
from .problem import PlanningProblem, Weights, preset
from .result import NegotiationRequest, PlanResult
from .solve import solve

STATE_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)
EVENT_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)
BEHAVIOURS = ('compromise', 'opportunism', 'negotiation', 'custom')
ENCODINGS = ('auto', 'factored', 'stategraph')
WEIGHTS = ('k1', 'k2', 'k3', 'k4', 'epsilon')
SOLVE_PARAMS = ('horizon', 'behaviour', *WEIGHTS, 'time_limit', 'workers', 'encoding',
                'negotiation_refused')


# -- conversions ----------------------------------------------------------------------------
def plan_to_msg(result: PlanResult, origin_step: int | None = None) -> RobotPlan:
    """PlanResult -> RobotPlan (header left for the publisher to stamp).

    ``origin_step`` defaults to the result's origin (the profiles' origin it was made at).
    """
    origin_step = result.origin if origin_step is None else origin_step
    steps = [PlanStep(index=t, action='noop', arguments=[], name='NOOP', cost=0.0)
             if op is None else
             PlanStep(index=t, action=op.schema, arguments=list(op.args), name=op.listing_name,
                      cost=float(op.cost))
             for t, op in enumerate(result.steps, start=1)]
    return RobotPlan(
        steps=steps, total_cost=result.cost, objective=float(result.objective),
        terms=[ObjectiveTerm(name=k, value=float(v)) for k, v in result.terms.items()],
        status=result.status, reason=result.reason, solve_time=float(result.seconds),
        horizon=int(result.horizon), behaviour=result.behaviour, origin_step=int(origin_step),
        encoding=result.encoding)


def request_to_msg(request: NegotiationRequest, origin_step: int) -> NegotiationMsg:
    """A negotiation request on plan steps 1..T -> message on absolute steps."""
    return NegotiationMsg(
        resource=request.resource, agent=request.agent,
        intervals=[StepInterval(first=origin_step + i.first, last=origin_step + i.last)
                   for i in request.intervals],
        sentence=request.sentence)


def _choice(name: str, choices: tuple[str, ...], default: str, text: str) -> tuple:
    return name, default, ParameterDescriptor(
        type=ParameterType.PARAMETER_STRING, description=text,
        additional_constraints='one of: ' + ', '.join(choices))


class PlannerNode(LifecycleNode):
    """Lifecycle node re-solving the robot's plan on every profile update."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__('planner_node', **kwargs)
        self.declare_parameter('scenario', 'usar', ParameterDescriptor(
            type=ParameterType.PARAMETER_STRING,
            description='scenario: path to scenario.yaml or its folder, or a bundled name; '
                        'set while unconfigured (takes effect on the next configure)'))
        self.declare_parameter('horizon', 0, ParameterDescriptor(
            type=ParameterType.PARAMETER_INTEGER,
            description="plan length T in steps; 0 = the behaviour preset's (12, or 20 for "
                        'opportunism)',
            integer_range=[IntegerRange(from_value=0, to_value=200, step=1)]))
        self.declare_parameter(*_choice(
            'behaviour', BEHAVIOURS, 'compromise',
            'objective preset of section 3; custom = the k1..k4, epsilon given (negotiating '
            'iff k4 > 0)'))
        for name, text in (('k1', 'weight of action cost'), ('k2', 'weight of conflicts'),
                           ('k3', 'reward of demanded resource fluents'),
                           ('k4', 'weight of negotiation deviation G - H'),
                           ('epsilon', 'least G^f(t) a demanded fluent needs (11), <= 1')):
            self.declare_parameter(name, -1.0, ParameterDescriptor(
                type=ParameterType.PARAMETER_DOUBLE,
                description=f"{text}; -1 = the behaviour preset's value",
                floating_point_range=[FloatingPointRange(from_value=-1.0, to_value=1e6)]))
        self.declare_parameter('time_limit', 10.0, ParameterDescriptor(
            type=ParameterType.PARAMETER_DOUBLE, description='solver time limit per solve, s',
            floating_point_range=[FloatingPointRange(from_value=0.01, to_value=600.0)]))
        self.declare_parameter('workers', 2, ParameterDescriptor(
            type=ParameterType.PARAMETER_INTEGER, description='CP-SAT search workers',
            integer_range=[IntegerRange(from_value=1, to_value=64, step=1)]))
        self.declare_parameter(*_choice('encoding', ENCODINGS, 'auto',
                                        'IP encoding; auto lets the solver module choose'))
        self.declare_parameter('negotiation_refused', False, ParameterDescriptor(
            type=ParameterType.PARAMETER_BOOL,
            description='the humans refused to negotiate: negotiation falls back to '
                        'compromise (section 3.3)'))
        self.add_on_set_parameters_callback(self._check_params)
        self.add_post_set_parameters_callback(self._after_params)
        self._scenario: Scenario | None = None
        self._task: GroundTask | None = None
        self._profiles: ProfileSet | None = None  # latest valid profiles
        self._pending: ProfileSet | None = None  # the one pending slot
        self._last: PlanResult | None = None  # previous solution: the hint
        self._cond = threading.Condition()
        self._solve_lock = threading.Lock()
        self._stop = False
        self._active = False
        self._worker: threading.Thread | None = None
        self._plan_pub = self._nego_pub = self._sub = self._srv = None
        self._service_group = MutuallyExclusiveCallbackGroup()

    # -- parameters ---------------------------------------------------------------------
    def _check_params(self, params: list[Parameter]) -> SetParametersResult:
        for p in params:
            reason = self._bad_param(p)
            if reason:
                return SetParametersResult(successful=False, reason=f'{p.name}: {reason}')
        return SetParametersResult(successful=True)

    def _bad_param(self, p: Parameter) -> str:
        value = p.value
        if p.name == 'scenario':
            if self._scenario is not None:
                return 'cannot change while configured; clean up first'
            try:
                resolve(value)
            except BeliefModelError as err:
                return str(err)
        elif p.name == 'behaviour' and value not in BEHAVIOURS:
            return f'{value!r} is not one of {", ".join(BEHAVIOURS)}'
        elif p.name == 'encoding' and value not in ENCODINGS:
            return f'{value!r} is not one of {", ".join(ENCODINGS)}'
        elif p.name in WEIGHTS:
            if math.isnan(value) or (value < 0 and value != -1.0):
                return f'{value!r} must be >= 0, or -1 for the preset value'
            if p.name == 'epsilon' and value > 1:
                return f'{value!r} must be in [0, 1], or -1 for the preset value'
        return ''

    def _after_params(self, params: list[Parameter]) -> None:
        if any(p.name in SOLVE_PARAMS for p in params):
            with self._cond:  # re-solve the latest profiles with the new values
                if self._pending is None and self._profiles is not None:
                    self._pending = self._profiles
                self._cond.notify()

    def _problem(self, profiles: ProfileSet, horizon: int = 0,
                 behaviour: str = '') -> PlanningProblem:
        """The planning problem from the parameters (horizon, behaviour: a request's)."""
        weights, horizon, behaviour = self._setup(horizon, behaviour)
        problem = PlanningProblem(self._task, horizon, profiles, self._scenario.resources,
                                  self._scenario.robot.agent, weights, behaviour)
        if behaviour == 'negotiation' and self.get_parameter('negotiation_refused').value:
            self.get_logger().info('negotiation refused: falling back to compromise',
                                   throttle_duration_sec=30.0)
            problem = without_negotiation(problem)
        return problem

    def _setup(self, horizon: int = 0, behaviour: str = '') -> tuple[Weights, int, str]:
        """Weights, horizon and behaviour name from the parameters (and a request)."""
        behaviour = behaviour or self.get_parameter('behaviour').value
        if behaviour not in BEHAVIOURS:
            raise PlanningError(f'unknown behaviour {behaviour!r} (known: '
                                f'{", ".join(BEHAVIOURS)})')
        if behaviour == 'custom':
            weights, default_horizon = Weights(), 12
        else:
            weights, default_horizon = preset(behaviour)
        overrides = {k: float(self.get_parameter(k).value) for k in WEIGHTS
                     if self.get_parameter(k).value >= 0}
        weights = replace(weights, **overrides)
        if behaviour == 'custom':
            weights = replace(weights, negotiate=weights.k4 > 0)
        horizon = horizon or self.get_parameter('horizon').value or default_horizon
        return weights, int(horizon), behaviour

    # -- lifecycle ----------------------------------------------------------------------
    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Load the scenario and the robot's task; create publishers, subscription, service."""
        name = self.get_parameter('scenario').value
        try:
            scenario = load_scenario(name)
            if scenario.robot is None:
                raise BeliefModelError('no robot agent', str(scenario.path))
            self._task = load_task(scenario.robot.domain, scenario.robot.problem)
            self._setup()
        except (BeliefModelError, PlanningError) as err:
            self.get_logger().error(f'configure: scenario {name!r}: {err}')
            return TransitionCallbackReturn.FAILURE
        self._scenario = scenario
        self._plan_pub = self.create_lifecycle_publisher(RobotPlan, 'robot/plan', STATE_QOS)
        self._nego_pub = self.create_lifecycle_publisher(NegotiationMsg, 'robot/negotiation',
                                                         EVENT_QOS)
        self._sub = self.create_subscription(ResourceProfiles, 'recognition/profiles',
                                             self._on_profiles, STATE_QOS)
        self._srv = self.create_service(PlanRequest, 'robot/plan_request', self._on_request,
                                        callback_group=self._service_group)
        self._stop = False
        self._worker = threading.Thread(target=self._work, name='planner', daemon=True)
        self._worker.start()
        self.get_logger().info(f'configured: scenario {scenario.name!r}, robot '
                               f'{scenario.robot.agent!r}, {len(self._task.operators)} '
                               'ground actions')
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Start publishing; profiles received while inactive are solved now."""
        result = super().on_activate(state)
        with self._cond:
            self._active = True
            self._cond.notify()
        return result

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop publishing; profiles keep being stored."""
        with self._cond:
            self._active = False
        return super().on_deactivate(state)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop the worker and destroy what configure made."""
        self._teardown()
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop everything."""
        self._teardown()
        return TransitionCallbackReturn.SUCCESS

    def destroy_node(self) -> None:
        """Stop the worker thread before the node goes."""
        self._stop_worker()
        super().destroy_node()

    def _stop_worker(self) -> None:
        with self._cond:
            self._stop, self._active = True, False
            self._cond.notify()
        if self._worker is not None:
            self._worker.join(timeout=self.get_parameter('time_limit').value + 30.0)
            self._worker = None

    def _teardown(self) -> None:
        self._stop_worker()
        for pub in (self._plan_pub, self._nego_pub):
            if pub is not None:
                self.destroy_lifecycle_publisher(pub)
        if self._sub is not None:
            self.destroy_subscription(self._sub)
        if self._srv is not None:
            self.destroy_service(self._srv)
        self._plan_pub = self._nego_pub = self._sub = self._srv = None
        self._scenario = self._task = self._profiles = self._pending = self._last = None

    # -- input ----------------------------------------------------------------------------
    def _on_profiles(self, msg: ResourceProfiles) -> None:
        topic = self._sub.topic_name if self._sub else 'recognition/profiles'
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
        with self._cond:
            self._profiles = profiles
            self._pending = profiles  # newest wins
            self._cond.notify()

    def _on_request(self, request: PlanRequest.Request,
                    response: PlanRequest.Response) -> PlanRequest.Response:
        profiles = self._profiles or ProfileSet(0, ())
        try:
            result = self._solve(self._problem(profiles, request.horizon, request.behaviour))
        except (PlanningError, ProfileError) as err:
            response.success, response.message = False, str(err)
            response.plan = RobotPlan(status='MODEL_INVALID', reason=str(err),
                                      origin_step=profiles.origin_step)
            return response
        response.success = result.solved
        response.message = (f'{result.status} T={result.horizon} {result.behaviour} cost '
                            f'{result.cost:g}' if result.solved else result.reason)
        response.plan = plan_to_msg(result, profiles.origin_step)
        response.plan.header.stamp = self.get_clock().now().to_msg()
        return response

    # -- worker -----------------------------------------------------------------------------
    def _work(self) -> None:
        while True:
            with self._cond:
                self._cond.wait_for(lambda: self._stop or (self._active and
                                                           self._pending is not None))
                if self._stop:
                    return
                profiles, self._pending = self._pending, None
            try:
                self._replan(profiles)
            except Exception as err:  # noqa: BLE001 - the worker must survive any input
                self.get_logger().error(f'planning at step {profiles.origin_step} failed, '
                                        f'last plan kept: {type(err).__name__}: {err}')

    def _solve(self, problem: PlanningProblem) -> PlanResult:
        with self._solve_lock:
            result = solve(problem, encoding=self.get_parameter('encoding').value,
                           time_limit=self.get_parameter('time_limit').value,
                           workers=self.get_parameter('workers').value, hint=self._hint())
            if result.solved:
                self._last = result
        return result

    def _hint(self) -> PlanResult | None:
        """The previous solution; solve() shifts it to the new origin."""
        return self._last

    def _replan(self, profiles: ProfileSet) -> None:
        try:
            problem = self._problem(profiles)
            result = self._solve(problem)
        except PlanningError as err:
            self.get_logger().error(f'recognition/profiles at step {profiles.origin_step}: '
                                    f'not plannable, last plan kept: {err}')
            return
        if not self._active:
            return
        msg = plan_to_msg(result, profiles.origin_step)
        msg.header.stamp = self.get_clock().now().to_msg()
        self._plan_pub.publish(msg)
        if problem.weights.negotiate:
            for request in result.requests:
                nego = request_to_msg(request, profiles.origin_step)
                nego.header.stamp = msg.header.stamp
                self._nego_pub.publish(nego)
        log = self.get_logger().info if result.solved else self.get_logger().warning
        log(f'plan at step {profiles.origin_step}: {result.status} T={result.horizon} '
            f'{result.behaviour} cost {result.cost:g} objective {result.objective:.3f} in '
            f'{result.seconds:.3f} s' + (f' ({result.reason})' if result.reason else ''))


def main(args: list[str] | None = None) -> None:
    """Run the planner node on a multi-threaded executor (the plan service solves)."""
    rclpy.init(args=args)
    node = PlannerNode()
    executor = MultiThreadedExecutor(num_threads=2)
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
