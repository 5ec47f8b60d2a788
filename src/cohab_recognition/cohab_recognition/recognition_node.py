"""recognition_node: goal recognition and predicted resource profiles (section 2.2-2.3).

Subscribes ``belief/state`` (BeliefState, latched) and keeps the latest belief of every
human of the scenario (one belief node per human feeds this one node). For each new belief
it runs that human's RecognitionPipeline (posterior from its observations, predictions from
its believed state, profiles from its step) and publishes, all latched: ``recognition/goals``
(GoalDistribution of that human: the whole posterior), ``recognition/plans`` (PredictedPlans
of that human, ``RecognitionOutput.published_plans``: only the plausible goals',
``plausibility``) and ``recognition/profiles`` (ResourceProfiles: the latest profiles of
every human, tagged with its source agent and the scenario's priority and zero-conflict
flag). A restarted node picks up the latched beliefs. The step clock (``clock``: wall, or
lockstep in simulation, where every human is recognised once per step) is ``clock``'s.

The pipeline runs in a worker thread with one pending slot per human: beliefs that arrive
while it runs are coalesced, the newest wins (a run is never abandoned for a newer one).
Each configuration has a stop event that every search of its pipelines watches
(``SearchLimits.stop``): cleanup, shutdown and SIGINT / SIGTERM set it, which ends the run
at hand within a check of its searches and publishes nothing of it.
"""

from __future__ import annotations

import threading
import time

from builtin_interfaces.msg import Time
from cohab_belief.belief import HumanBelief, load_beliefs
from cohab_core.errors import BeliefModelError, MessageError, ProfileError, RecognitionError
from cohab_core.human import BeliefSnapshot
from cohab_core.scenario import Scenario
from cohab_core.search import MAX_SEARCH_SECONDS, SearchInterruptedError
from cohab_ros.convert.goals import goal_distribution_to_msg
from cohab_ros.convert.observations import belief_from_msg
from cohab_ros.convert.predicted import predicted_plans_to_msg
from cohab_ros.convert.profiles import profiles_to_msg
from cohab_ros.convert.robot import robot_state_from_msg
from cohab_ros.convert.world import step_from_msg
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
from cohab_ros.qos import STATE_QOS, state_qos
from rclpy.parameter import Parameter

from cohab_msgs.msg import (
    BeliefState,
    GoalDistribution,
    PredictedPlans,
    ResourceProfiles,
    RobotState,
    WorldStep,
)

from .clock import RecognitionClock
from .costs import MAX_JOBS, PLANNERS
from .pipeline import (
    DEFAULT_SETTINGS,
    SETTING_TEXTS,
    SETTINGS,
    UNSET,
    RecognitionOutput,
    RecognitionPipeline,
    RecognitionSettings,
    close_all,
    scenario_pipelines,
)
from .prediction import LIKELIHOODS
from .profiles import merge
from .recognizer import METHODS

CHOICES = {'method': METHODS, 'likelihood': LIKELIHOODS, 'planner': PLANNERS, 'clock': CLOCKS}
CLOCK_KEY = ' clock'
"""The worker slot of the lockstep clock's jobs (no agent name has a blank)."""


class RecognitionNode(ScenarioLifecycleNode):
    """Lifecycle node turning BeliefStates into goal posteriors and resource profiles."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__('recognition_node', work=lambda _, item: self._work(item),
                         failure=lambda agent, _: f'recognition for {agent!r} failed', **kwargs)
        text = {n: f"{SETTING_TEXTS[n]}; {UNSET[n]!r} = the scenario's parameters.{n}, else "
                   f'{getattr(DEFAULT_SETTINGS, n)!r}' for n in SETTINGS}  # as in-process runs
        for name, descriptor in (
                ('beta', double_descriptor(text['beta'], 0.0, 1000.0)),
                ('method', choice_descriptor(METHODS, text['method'])),
                ('max_plans_per_goal', integer_descriptor(text['max_plans_per_goal'], 0, 1000)),
                ('likelihood', choice_descriptor(LIKELIHOODS, text['likelihood'])),
                ('planner', choice_descriptor(PLANNERS, text['planner'])),
                ('jobs', integer_descriptor(text['jobs'], 0, MAX_JOBS)),
                ('search_seconds', double_descriptor(text['search_seconds'], 0.0,
                                                     MAX_SEARCH_SECONDS)),
                ('plausibility', double_descriptor(text['plausibility'], -1.0, 1.0))):
            self.declare_parameter(name, UNSET[name], descriptor)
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
        self._steps = RecognitionClock()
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
        if p.name == 'search_seconds' and p.value < 0.01:
            return f'{p.value!r} must be >= 0.01 s (0: the scenario\'s)'
        if p.name == 'plausibility' and p.value < 0.0:
            return f'{p.value!r} must be in [0, 1] (-1: the scenario\'s)'
        if p.name == 'clock' and self._scenario:
            return 'cannot change while configured'
        return one_of(p.value, CHOICES[p.name]) if p.name in CHOICES else ''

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
        humans, publisher = len(scenario.humans), self.create_lifecycle_publisher
        self._goals_pub = publisher(GoalDistribution, 'recognition/goals', state_qos(humans))
        self._plans_pub = publisher(PredictedPlans, 'recognition/plans', state_qos(humans))
        self._profiles_pub = publisher(ResourceProfiles, 'recognition/profiles', STATE_QOS)
        self._sub = self.create_subscription(BeliefState, 'belief/state', self._on_belief,
                                             state_qos(max(10, humans)))
        self._clock_sub = self.create_subscription(RobotState, 'robot/state', self._on_clock,
                                                   STATE_QOS)
        if self._lockstep:
            self._world_sub = self.create_subscription(WorldStep, '/world/steps',
                                                       self._on_world_step, STATE_QOS)
        self._steps = RecognitionClock((h.agent for h in scenario.humans), self._lockstep)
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
        self._steps = RecognitionClock()
        self._scenario = None
        close_all(self._pipelines)
        self._pipelines, self._outputs, self._latest = {}, {}, {}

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
        try:
            status = robot_state_from_msg(msg)
        except MessageError as err:
            self.get_logger().error(f'{self._clock_sub.topic_name}: rejected: {err}')
            return
        if not self._steps.tick(status.step):
            return
        if self._lockstep:
            self._lockstep_ready()
        else:  # the silent humans again, one more step idle
            self.worker.put_all(self._steps.idle_humans(self._latest))

    def _on_world_step(self, msg: WorldStep) -> None:
        try:
            record, _ = step_from_msg(msg)
        except MessageError as err:
            self.get_logger().error(f'{self._world_sub.topic_name}: rejected: {err}')
            return
        self._steps.world_step(record)
        self._lockstep_ready()

    def _lockstep_ready(self) -> None:
        """Lockstep: recognise every human once the clock step's inputs are in (``clock``)."""
        t = self._steps.round(self._latest)
        if t is not None:
            self.worker.put((t, dict(self._latest)), key=CLOCK_KEY)

    # -- worker -----------------------------------------------------------------------------
    def _work(self, item: BeliefSnapshot | tuple[int, dict[str, BeliefSnapshot]]) -> None:
        if self._rebuild:
            self._rebuild = False
            close_all(self._pipelines)
            self._pipelines = self._make_pipelines()
        jobs = ([(item, self._steps.idle(item))] if isinstance(item, BeliefSnapshot)
                else self._steps.round_jobs(*item))
        stamps = [s for s in (self._recognize(b, idle) for b, idle in jobs) if s is not None]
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
        goals = goal_distribution_to_msg(
            snapshot.agent, ((p.goal, p.posterior) for p in output.posterior),
            observations=output.observation_count, method=str(output.method), beta=output.beta)
        goals.header.stamp = stamp
        plans = predicted_plans_to_msg(snapshot.agent, output.profiles.origin_step,
                                       output.published_plans(pipeline.settings.max_plans_per_goal))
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
