"""recognition_node: goal recognition and predicted resource profiles (section 2.2-2.3).

Subscribes ``belief/state`` (BeliefState, latched) and keeps the latest belief of every
human of the scenario: several belief nodes (one per human, each in its own namespace,
publishing on the shared ``/belief/state``) feed this one node. For each new belief it
runs that human's RecognitionPipeline on it (posterior from its observations,
predictions from its believed state, profiles from its step) and publishes
``recognition/goals`` (GoalDistribution of that human), ``recognition/plans``
(PredictedPlans of that human: his predicted plans with their weights l(π), heaviest first,
at most ``max_plans_per_goal`` × |Ψ| of them, each capped at the profiles' length or
MAX_PLAN_STEPS actions) and ``recognition/profiles`` (ResourceProfiles: the latest profiles
of every human, each tagged with its source agent and the scenario's priority and
zero-conflict flag). All outputs are latched, so a restarted recognition node picks up the
latched beliefs and republishes.

The pipeline runs in a worker thread with one pending slot per human: beliefs that
arrive while it runs are coalesced, the newest wins (a run is never abandoned for a newer
belief: a stream faster than one run would then publish nothing). Each configuration has
a stop event that every search of its pipelines watches (``SearchLimits.stop``): cleanup,
shutdown and the end of the process (SIGINT, SIGTERM) set it, which ends the run at hand
within a check of its searches (A* at every node, Fast Downward killed within 50 ms,
worker processes killed) and publishes nothing of it.

The step clock: ``robot/state`` (RobotState, latched) carries the shared clock. A human whose
belief is more than one step behind it has been seen doing nothing (an observation may
arrive up to one step late, so the first step of silence is not counted): he is recognised
again at every clock step with ``idle`` = the steps of silence beyond that one
(``Recognizer.posterior``: waiting speaks against the goals he has not achieved), and his
profiles start at the clock (he waited, his predicted plans start now). Without a
RobotState (open loop) nobody idles.

The lockstep clock (``clock`` = lockstep, simulation, docs/closed_loop.md): recognition runs
once per clock step t, for every human at once, and publishes one ResourceProfiles (origin t):
when the RobotState of step t has arrived, and the ``/world/steps`` WorldStep of step t, and
the belief of every human the world saw act at step t has heard of that step
(``BeliefState.heard_step``). Nothing arrives late on that clock, so every step of silence
counts: ``idle`` = t minus the step of his last observation.

Only the *plausible* goals (``plausibility``: a posterior at least that fraction of the most
likely goal's, ``pipeline.plausible``) are predicted and enter the profiles; the posterior on
``recognition/goals`` is the whole one.
"""

from __future__ import annotations

import threading
import time

from builtin_interfaces.msg import Time
from cohab_belief.belief import HumanBelief, load_beliefs
from cohab_core.errors import BeliefModelError, ProfileError, RecognitionError
from cohab_core.human import BeliefSnapshot
from cohab_core.scenario import Scenario
from cohab_core.search import MAX_SEARCH_SECONDS, SearchInterruptedError
from cohab_ros.lifecycle import run_node
from cohab_ros.msg_convert import (
    belief_from_msg,
    goal_to_msg,
    predicted_plans_to_msg,
    profiles_to_msg,
)
from cohab_ros.node_setup import ScenarioLifecycleNode, scenario_logged
from cohab_ros.params import (
    CLOCKS,
    choice_descriptor,
    double_descriptor,
    one_of,
    scenario_problem,
)
from cohab_ros.qos import STATE_QOS, state_qos
from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
)
from rclpy.parameter import Parameter

from cohab_msgs.msg import (
    BeliefState,
    GoalDistribution,
    PredictedPlans,
    ResourceProfiles,
    RobotState,
    WorldStep,
)

from .costs import MAX_JOBS, PLANNERS
from .pipeline import (
    DEFAULT_SETTINGS,
    SETTINGS,
    UNSET,
    RecognitionOutput,
    RecognitionPipeline,
    RecognitionSettings,
    scenario_pipelines,
)
from .prediction import LIKELIHOODS
from .profiles import merge
from .recognizer import METHODS

MAX_PLAN_STEPS = 200
"""Most actions of a predicted plan on ``recognition/plans`` when there are no profiles."""
KEPT_STEPS = 64
"""World steps whose observed humans the lockstep clock remembers."""
CLOCK_KEY = ' clock'
"""The worker slot of the lockstep clock's jobs (no agent name has a blank)."""


class RecognitionNode(ScenarioLifecycleNode):
    """Lifecycle node turning BeliefStates into goal posteriors and resource profiles."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__('recognition_node', work=lambda _, item: self._work(item),
                         failure=lambda agent, _: f'recognition for {agent!r} failed', **kwargs)
        # each setting's default is UNSET[name]: the scenario's parameters.<name>, else the
        # pipeline's default (RecognitionSettings.of_scenario), as the in-process runs do
        self.declare_parameter('beta', UNSET['beta'], ParameterDescriptor(
            type=ParameterType.PARAMETER_DOUBLE,
            description='rationality beta > 0 of the cost-gap likelihood (section 2.2.2); '
                        f'0 = the scenario\'s, else {DEFAULT_SETTINGS.beta:g}',
            floating_point_range=[FloatingPointRange(from_value=0.0, to_value=1000.0)]))
        self.declare_parameter('method', UNSET['method'], choice_descriptor(
            METHODS, 'goal posterior: exact (optimal plans with and without the '
            'observations), fast (plan-graph cost estimates) or landmarks (fact landmarks, '
            f'Pereira et al. 2017); \'\' = the scenario\'s, else {DEFAULT_SETTINGS.method}'))
        self.declare_parameter('max_plans_per_goal', UNSET['max_plans_per_goal'],
                               ParameterDescriptor(
            type=ParameterType.PARAMETER_INTEGER,
            description='most predicted plans per goal that the profiles average over; 0 = '
                        f'the scenario\'s, else {DEFAULT_SETTINGS.max_plans_per_goal}',
            integer_range=[IntegerRange(from_value=0, to_value=1000, step=1)]))
        self.declare_parameter('likelihood', UNSET['likelihood'], choice_descriptor(
            LIKELIHOODS, 'weight of each predicted plan of a goal (spread, goal, length); '
            f'\'\' = the scenario\'s, else {DEFAULT_SETTINGS.likelihood}'))
        self.declare_parameter('planner', UNSET['planner'], choice_descriptor(
            PLANNERS, 'search backend of the exact method: auto (in-process, Fast Downward '
            f'past a node budget), internal, fd; \'\' = the scenario\'s, else '
            f'{DEFAULT_SETTINGS.planner}'))
        self.declare_parameter('jobs', UNSET['jobs'], ParameterDescriptor(
            type=ParameterType.PARAMETER_INTEGER,
            description='goals searched in parallel (worker processes); 0 = the scenario\'s, '
                        f'else {DEFAULT_SETTINGS.jobs}',
            integer_range=[IntegerRange(from_value=0, to_value=MAX_JOBS, step=1)]))
        self.declare_parameter('search_seconds', UNSET['search_seconds'], ParameterDescriptor(
            type=ParameterType.PARAMETER_DOUBLE,
            description='time limit of one search; past it the goal is unknown; 0 = the '
                        f'scenario\'s, else {DEFAULT_SETTINGS.search_seconds:g}',
            floating_point_range=[FloatingPointRange(from_value=0.0,
                                                     to_value=MAX_SEARCH_SECONDS)]))
        self.declare_parameter('plausibility', UNSET['plausibility'], double_descriptor(
            'goals with a posterior below this fraction of the most likely goal are not '
            'predicted (their plans leave the profiles); 0 = every goal; -1 = the '
            f'scenario\'s, else {DEFAULT_SETTINGS.plausibility:g}', -1.0, 1.0))
        self.declare_parameter('clock', 'wall', choice_descriptor(
            CLOCKS, 'wall: recognise on every belief and idle clock step; lockstep: once per '
            'clock step, every human, when the world step and the beliefs are in'))
        self.add_on_set_parameters_callback(self._check_params)
        self.add_post_set_parameters_callback(self._after_params)
        self._scenario: Scenario | None = None
        self._beliefs: dict[str, HumanBelief] = {}
        self._pipelines: dict[str, RecognitionPipeline] = {}
        self._outputs: dict[str, RecognitionOutput] = {}
        self._latest: dict[str, BeliefSnapshot] = {}  # agent -> its latest belief
        self._clock_step = 0  # the shared step clock, from robot/state
        self._observed: dict[int, frozenset[str]] = {}  # lockstep: world step -> humans seen
        self._recognised: int | None = None  # lockstep: the clock step last recognised
        self._rebuild = False  # the parameters changed: new pipelines before the next run
        self._stop = threading.Event()  # this configuration's searches end once it is set
        self._goals_pub = self._plans_pub = self._profiles_pub = None
        self._sub = self._clock_sub = self._world_sub = None

    # -- parameters ---------------------------------------------------------------------
    def _bad_param(self, p: Parameter) -> str:
        if p.name == 'scenario':
            return scenario_problem(p.value, configured=self._scenario is not None)
        if p.name in UNSET and p.value == UNSET[p.name]:
            return ''  # the scenario's, else the default
        if p.name == 'beta' and not p.value > 0.0:
            return f'{p.value!r} must be > 0 (0: the scenario\'s)'
        if p.name == 'method':
            return one_of(p.value, METHODS)
        if p.name == 'likelihood':
            return one_of(p.value, LIKELIHOODS)
        if p.name == 'planner':
            return one_of(p.value, PLANNERS)
        if p.name == 'search_seconds' and p.value < 0.01:
            return f'{p.value!r} must be >= 0.01 s (0: the scenario\'s)'
        if p.name == 'plausibility' and p.value < 0.0:
            return f'{p.value!r} must be in [0, 1] (-1: the scenario\'s)'
        if p.name == 'clock':
            return 'cannot change while configured' if self._scenario else one_of(p.value,
                                                                                  CLOCKS)
        return ''

    def _after_params(self, params: list[Parameter]) -> None:
        if self._scenario is not None and any(p.name in SETTINGS for p in params):
            self._rebuild = True  # the worker rebuilds the pipelines, reruns the latest beliefs
            self.worker.put_all(dict(self._latest))

    # -- lifecycle ----------------------------------------------------------------------
    def configure(self, name: str) -> str:
        """Load the scenario and each human's task; create publishers and subscription."""
        self._stop = threading.Event()
        scenario = scenario_logged(self, name)
        self._beliefs = load_beliefs(scenario)
        self._scenario = scenario
        self._pipelines = self._make_pipelines()
        humans = len(scenario.humans)
        self._goals_pub = self.create_lifecycle_publisher(
            GoalDistribution, 'recognition/goals', state_qos(humans))
        self._plans_pub = self.create_lifecycle_publisher(
            PredictedPlans, 'recognition/plans', state_qos(humans))
        self._profiles_pub = self.create_lifecycle_publisher(
            ResourceProfiles, 'recognition/profiles', STATE_QOS)
        self._sub = self.create_subscription(BeliefState, 'belief/state', self._on_belief,
                                             state_qos(max(10, humans)))
        self._clock_sub = self.create_subscription(RobotState, 'robot/state', self._on_clock,
                                                   STATE_QOS)
        if self._lockstep:
            self._world_sub = self.create_subscription(WorldStep, '/world/steps',
                                                       self._on_world_step, STATE_QOS)
        self.worker.start()
        return f'scenario {scenario.name!r}, humans {", ".join(h.agent for h in scenario.humans)}'

    def interrupt(self) -> None:
        """End the run at hand (its searches) and every later one of this configuration."""
        self._stop.set()

    def teardown(self) -> None:
        """Stop the worker (its run interrupted), destroy publishers and subscription, forget."""
        self.interrupt()
        super().teardown()
        self.destroy_entities(self._goals_pub, self._plans_pub, self._profiles_pub, self._sub,
                              self._clock_sub, self._world_sub)
        self._goals_pub = self._plans_pub = self._profiles_pub = None
        self._sub = self._clock_sub = self._world_sub = None
        self._clock_step = 0
        self._observed, self._recognised = {}, None
        self._scenario = None
        self._close_pipelines()
        self._pipelines, self._outputs, self._latest = {}, {}, {}

    def _close_pipelines(self) -> None:
        for pipeline in self._pipelines.values():
            pipeline.close()

    def _make_pipelines(self) -> dict[str, RecognitionPipeline]:
        return scenario_pipelines(self._scenario, self._settings(), self._beliefs, self._stop)

    def _settings(self) -> RecognitionSettings:
        """The parameters given, else the scenario's ``parameters``, else the defaults."""
        given = {name: value for name in SETTINGS
                 if (value := self.get_parameter(name).value) != UNSET[name]}
        return RecognitionSettings.of_scenario(self._scenario, **given)

    @property
    def _lockstep(self) -> bool:
        return self.get_parameter('clock').value == 'lockstep'

    # -- input ----------------------------------------------------------------------------
    def _on_belief(self, msg: BeliefState) -> None:
        topic = self._sub.topic_name if self._sub else 'belief/state'
        try:
            snapshot = belief_from_msg(msg)
        except BeliefModelError as err:
            self.get_logger().error(f'{topic}: rejected: {err}')
            return
        if snapshot.agent not in self._pipelines:
            self.get_logger().warning(
                f'{topic}: BeliefState.agent {snapshot.agent!r} is not a human of the '
                'scenario; ignored', throttle_duration_sec=5.0)
            return
        self._latest[snapshot.agent] = snapshot
        if self._lockstep:
            self._lockstep_ready()
        else:
            self.worker.put(snapshot, key=snapshot.agent)

    def _on_clock(self, msg: RobotState) -> None:
        clock = int(msg.step)
        if clock == self._clock_step and (clock or not self._lockstep):
            return
        self._clock_step = clock
        if self._lockstep:
            self._lockstep_ready()
            return
        for agent, snapshot in self._latest.items():
            if self._idle(snapshot) > 0:
                self.worker.put(snapshot, key=agent)

    def _on_world_step(self, msg: WorldStep) -> None:
        humans = {h.agent for h in self._scenario.humans}
        self._observed[int(msg.step)] = frozenset(
            o.action.agent.strip().lower() for o in msg.outcomes
            if o.succeeded and o.action.action.strip().lower() not in ('', 'noop')
            and o.action.agent.strip().lower() in humans)
        while len(self._observed) > KEPT_STEPS:
            self._observed.pop(min(self._observed))
        self._lockstep_ready()

    def _lockstep_ready(self) -> None:
        """Lockstep: recognise every human once the clock step's inputs are in (module doc)."""
        t = self._clock_step
        seen = self._observed.get(t)
        if self._recognised == t or seen is None:
            return
        if any(h.agent not in self._latest for h in self._scenario.humans):
            return
        if any(self._latest[agent].heard_step < t for agent in seen):
            return
        self._recognised = t
        self.worker.put((t, dict(self._latest)), key=CLOCK_KEY)

    def _idle(self, snapshot: BeliefSnapshot) -> int:
        """Steps of silence of a human beyond the first (module docstring)."""
        return max(0, self._clock_step - snapshot.step - 1)

    # -- worker -----------------------------------------------------------------------------
    def _work(self, item: BeliefSnapshot | tuple[int, dict[str, BeliefSnapshot]]) -> None:
        if self._rebuild:
            self._rebuild = False
            self._close_pipelines()
            self._pipelines = self._make_pipelines()
        if isinstance(item, BeliefSnapshot):
            stamp = self._recognize(item, self._idle(item))
            if stamp is not None:
                self._publish_profiles(stamp)
            return
        clock, snapshots = item
        stamps = [self._recognize(snapshots[h.agent], clock - snapshots[h.agent].step)
                  for h in self._scenario.humans]
        stamps = [s for s in stamps if s is not None]
        if stamps:
            self._publish_profiles(stamps[-1])

    def _recognize(self, snapshot: BeliefSnapshot, idle: int) -> Time | None:
        """Recognise one human and publish his goals and plans; their stamp (None: failed).

        The ResourceProfiles that follow carry the same stamp as the GoalDistribution.
        """
        start = time.monotonic()
        pipeline = self._pipelines[snapshot.agent]
        try:
            output = pipeline.run(snapshot.hypotheses, snapshot.observations, snapshot.state,
                                  snapshot.step, idle)
        except (RecognitionError, BeliefModelError, ProfileError) as err:
            self.get_logger().error(f'belief of {snapshot.agent!r} at step {snapshot.step}: '
                                    f'recognition failed, last profiles kept: {err}')
            return None
        except SearchInterruptedError:
            self.get_logger().info(f'belief of {snapshot.agent!r} at step {snapshot.step}: '
                                   'recognition interrupted (stopping)')
            return None
        self._outputs[snapshot.agent] = output
        if not self.worker.active:
            return None
        stamp = self.get_clock().now().to_msg()
        goals = GoalDistribution(
            agent=snapshot.agent, observation_count=int(output.observation_count),
            method=str(output.method), beta=float(output.beta),
            goals=[goal_to_msg(p.goal, p.posterior) for p in output.posterior])
        goals.header.stamp = stamp
        plans = predicted_plans_to_msg(
            snapshot.agent, output.profiles.origin_step,
            ((g.goal, g.posterior, p.weight, p.actions)
             for g in output.predictions for p in g.plans),
            max_plans=pipeline.settings.max_plans_per_goal * len(output.predictions),
            max_steps=min(output.profiles.length or MAX_PLAN_STEPS, MAX_PLAN_STEPS))
        plans.header.stamp = stamp
        self._goals_pub.publish(goals)
        self._plans_pub.publish(plans)
        self.get_logger().info(
            f'{snapshot.agent}: {output.observation_count} observations, idle {idle}, '
            f'{len(plans.plans)} predicted plans, {time.monotonic() - start:.3f} s')
        return stamp

    def _publish_profiles(self, stamp: Time) -> None:
        """The latest profiles of every human, as one ResourceProfiles stamped ``stamp``."""
        latest = [self._outputs[h.agent].profiles for h in self._scenario.humans
                  if h.agent in self._outputs]
        profiles = profiles_to_msg(merge(latest))
        profiles.header.stamp = stamp
        self._profiles_pub.publish(profiles)


def main(args: list[str] | None = None) -> None:
    """Run the recognition node."""
    run_node(RecognitionNode, args)
