"""belief_node: the robot's belief about one human (section 2.1) as a lifecycle node.

Subscribes ``human/observations`` (HumanAction), keeps the HumanBelief of its agent and
publishes ``belief/state`` (BeliefState, latched) after activation, after observations
changed it and after a reset; an observation not applied is logged and changes nothing.
Serves ``~/reset`` (ResetBelief).

No observation is lost at any rate: the subscription is reliable keep_all
(``OBSERVATION_QOS``), and the executor only checks each message (agent, names, domain: a
malformed one is logged with its field and dropped) and queues it in a bounded intake
(``intake``); a worker thread applies everything queued at once, in arrival order, and
publishes one BeliefState for the batch (one per observation when they come one at a time).
The subscription callback also takes the messages already waiting in the reader, up to
DRAIN_LIMIT (rclpy's executor takes one per wait, a few hundred a second here). A full intake
makes the executor wait, which pushes back on the publisher through DDS; an observation the
intake still could not take is counted and logged as dropped.

Steps (README, "Observations on the clock"): ``HumanAction.step`` is the clock step the human
acted in, and the belief applies observations in step order (``belief`` module docstring:
gaps, reordering within REORDER_WINDOW, duplicates, conflicts, late ones, MAX_STEP_GAP).
Every observation not applied is logged with the topic (``tally``), and every SUMMARY_PERIOD
seconds in which some arrived one line counts them all.

Topic names are relative: in the root namespace they are ``/human/observations`` and
``/belief/state``. Several humans = several belief nodes, one per namespace, each with
``belief/state:=/belief/state`` (and ``human/observations:=/human/observations``)
remapped, feeding one recognition node; actions of other agents are ignored.
"""

from __future__ import annotations

import threading

from cohab_core.errors import BeliefModelError
from cohab_core.human import Observation
from cohab_ros.convert.observations import BeliefWriter, observation_from_msg
from cohab_ros.lifecycle import run_node
from cohab_ros.node_setup import ScenarioLifecycleNode, Throttle, clipped, scenario_logged
from cohab_ros.params import RECONFIGURE, scenario_problem
from cohab_ros.qos import OBSERVATION_QOS, STATE_QOS
from cohab_ros.rclpy_internals import take_waiting
from rclpy.parameter import Parameter

from cohab_msgs.msg import BeliefState, HumanAction
from cohab_msgs.srv import ResetBelief

from .belief import HumanBelief, ObservationResult, load_beliefs
from .intake import Intake
from .tally import COUNTED, ERROR, WARNING, report, summary

__all__ = ['OBSERVATION_QOS', 'BeliefNode', 'main']

STRANGER_LOG_PERIOD = 5.0
"""Seconds between two log lines about the same unknown agent on the observation topic."""

DRAIN_LIMIT = 1000
"""Messages one subscription callback takes from the reader after its own."""

SUMMARY_PERIOD = 10.0
"""Seconds between two log lines counting the observations received."""

class BeliefNode(ScenarioLifecycleNode):
    """Lifecycle node holding one HumanBelief and publishing it as BeliefState."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__('belief_node', when=RECONFIGURE,
                         agent="human this belief is about; '' = the scenario's first human",
                         **kwargs)
        self.add_on_set_parameters_callback(self._check_params)
        self._belief: HumanBelief | None = None
        self._humans: frozenset[str] = frozenset()
        self._strangers = Throttle(STRANGER_LOG_PERIOD)
        self._lock = threading.Lock()  # the belief and its publication, worker vs executor
        self._counts: dict[str, int] = dict.fromkeys(COUNTED, 0)
        self._summarised: dict[str, int] = dict(self._counts)
        self._intake: Intake[Observation] | None = None
        self._writer = BeliefWriter()  # reuses the observations' messages while unchanged
        self._pub = None
        self._sub = None
        self._srv = None
        self._timer = None

    # -- parameters ---------------------------------------------------------------------
    def _bad_param(self, p: Parameter) -> str:
        if p.name not in ('scenario', 'agent'):
            return ''
        if self._active:
            return 'cannot change while active; deactivate and clean up, then configure again'
        return scenario_problem(p.value) if p.name == 'scenario' else ''

    # -- lifecycle ----------------------------------------------------------------------
    def configure(self, name: str) -> str:
        """Load the scenario and the belief of the agent; create the entities and the intake."""
        agent = self.agent_param()
        scenario = scenario_logged(self, name)
        beliefs = load_beliefs(scenario)
        if not agent:
            agent = scenario.humans[0].agent
        scenario.human(agent)
        self._belief = beliefs[agent]
        self._humans = frozenset(h.agent for h in scenario.humans)
        self._counts = dict.fromkeys(COUNTED, 0)
        self._summarised = dict(self._counts)
        self._intake = Intake('belief_intake', self._apply, self._flush,
                              self.get_logger().error)
        self._intake.start()
        self._pub = self.create_lifecycle_publisher(BeliefState, 'belief/state', STATE_QOS)
        self._sub = self.create_subscription(HumanAction, 'human/observations',
                                             self._on_observation, OBSERVATION_QOS)
        self._srv = self.create_service(ResetBelief, '~/reset', self._on_reset)
        self._timer = self.create_timer(SUMMARY_PERIOD, self._summary)
        return (f'scenario {scenario.name!r}, agent {agent!r}, '
                f'{len(self._belief.hypotheses)} goal hypotheses')

    def on_active(self) -> None:
        """Publish the current belief."""
        with self._lock:
            self._publish()

    def teardown(self) -> None:
        """Stop the intake, forget the belief, destroy the entities made by configure."""
        super().teardown()
        self._stop_intake()
        if self._timer is not None:
            self.destroy_timer(self._timer)
        self.destroy_entities(self._pub, self._sub, self._srv)
        self._pub = self._sub = self._srv = self._timer = None
        self._writer = BeliefWriter()
        self._belief = None
        self._humans = frozenset()

    def destroy_node(self) -> None:
        """Stop the intake's worker before the node goes."""
        self._stop_intake()
        super().destroy_node()

    def _stop_intake(self) -> None:
        if self._intake is not None:
            left = self._intake.stop()
            if left:
                self.get_logger().warning(f'{left} observations not yet applied dropped')
            self._intake = None

    # -- callbacks ----------------------------------------------------------------------
    @property
    def _topic(self) -> str:
        return self._sub.topic_name if self._sub else 'human/observations'

    def _on_observation(self, msg: HumanAction) -> None:
        """Take a message and those waiting behind it in the reader (executor thread)."""
        self._take(msg)
        sub = self._sub
        for _ in range(DRAIN_LIMIT if sub is not None else 0):
            msg = take_waiting(sub)
            if msg is None:
                return
            self._take(msg)

    def _take(self, msg: HumanAction) -> None:
        """Check a message and queue its observation for the worker."""
        topic = self._topic
        belief, intake = self._belief, self._intake
        if belief is None or intake is None:
            return
        if not self._active:
            self.get_logger().warning(f'{topic}: inactive, observation '
                                      f'{clipped(msg.action)!r} step {msg.step} dropped',
                                      throttle_duration_sec=5.0)
            return
        self._counts['received'] += 1
        agent = msg.agent.strip().lower()
        if agent != belief.agent:
            if agent in self._humans:  # another human's belief node takes it
                self._counts['other human'] += 1
                self.get_logger().debug(f'{topic}: ignored action of agent {agent!r}')
                return
            self._counts['stranger'] += 1
            if self._strangers.due(agent):
                self.get_logger().warning(
                    f'{topic}: HumanAction step {msg.step} dropped: agent '
                    f'{clipped(msg.agent)!r} is not a human of the scenario '
                    f'({", ".join(sorted(self._humans))}); logged once per agent per '
                    f'{STRANGER_LOG_PERIOD:g} s, counted in the summary')
            return
        try:
            obs = observation_from_msg(msg)
            belief.check(obs)
        except BeliefModelError as err:
            self._counts['malformed'] += 1
            field = 'action' if msg.action.strip().lower() not in \
                belief.problem.domain.actions else 'arguments'
            value = msg.action if field == 'action' else list(msg.arguments)
            self.get_logger().error(f'{topic}: {field} {clipped(repr(value))} of HumanAction step '
                                    f'{msg.step} rejected: {clipped(str(err))}')
            return
        if not intake.put(obs, waiting=lambda: self.context.ok()):
            self._counts['dropped'] += 1
            self.get_logger().error(
                f'{topic}: intake full ({intake.capacity} observations), {obs.label} step '
                f'{obs.step} dropped; {intake.dropped} dropped so far',
                throttle_duration_sec=1.0)

    def _apply(self, batch: list[Observation]) -> bool:
        """Apply a batch of observations (worker thread); whether the belief changed."""
        with self._lock:
            belief = self._belief
            if belief is None:
                return False
            accepted: list[Observation] = []
            heard = belief.heard_step
            changed = False
            for obs in batch:
                result = belief.observe(obs)
                self._report(obs, result)
                if result.accepted:
                    accepted.append(Observation(obs.agent, obs.action, obs.args, result.step))
                changed = changed or result.accepted or bool(result.applied or result.withdrawn)
            log = self.get_logger()
            if len(accepted) == 1:
                log.info(f'{self._topic}: accepted {accepted[0].label} as step {accepted[0].step}')
            elif accepted:
                log.info(f'{self._topic}: accepted {len(accepted)} observations, steps '
                         f'{accepted[0].step}..{accepted[-1].step}; belief at step {belief.step}')
            return changed or belief.heard_step != heard

    def _flush(self) -> None:
        """Publish the belief after batches changed it (worker thread)."""
        with self._lock:
            self._publish()

    def _report(self, obs: Observation, result: ObservationResult) -> None:
        """Count and log what the belief did with one observation (and to the others)."""
        self._counts[result.outcome] += 1
        self._counts['expired'] += len(result.dropped)
        log = self.get_logger()
        for severity, text in report(obs, result):  # one call site per severity (rclpy)
            if severity == ERROR:
                log.error(f'{self._topic}: {text}')
            elif severity == WARNING:
                log.warning(f'{self._topic}: {text}')
            else:
                log.info(f'{self._topic}: {text}')

    def _summary(self) -> None:
        """Log the counts if observations arrived since the last summary (timer)."""
        counts, belief = dict(self._counts), self._belief
        if belief is not None and counts != self._summarised:
            self._summarised = counts
            self.get_logger().info(f'{self._topic}: {summary(counts, belief)}')

    def _on_reset(self, request: ResetBelief.Request,
                  response: ResetBelief.Response) -> ResetBelief.Response:
        belief = self._belief
        agent = request.agent.strip().lower()
        if belief is None:
            response.success, response.message = False, 'not configured'
        elif agent and agent != belief.agent:
            response.success = False
            response.message = f'this node holds the belief about {belief.agent!r}, not {agent!r}'
        else:
            queued = self._intake.clear() if self._intake else 0
            with self._lock:
                forgotten = len(belief.observations) + len(belief.pending) + queued
                belief.reset()
                self._publish()
            response.success = True
            response.message = f'belief about {belief.agent!r} reset ({forgotten} observations ' \
                               'forgotten)'
            self.get_logger().info(response.message)
        return response

    def _publish(self) -> None:
        """Publish the belief (the caller holds ``_lock``)."""
        belief = self._belief
        if belief is None or self._pub is None or not self._active:
            return
        msg = self._writer.to_msg(belief.snapshot())
        msg.header.stamp = self.get_clock().now().to_msg()
        self._pub.publish(msg)


def main(args: list[str] | None = None) -> None:
    """Run the belief node."""
    run_node(BeliefNode, args)
