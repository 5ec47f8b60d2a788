"""belief_node: the robot's belief about one human (section 2.1) as a lifecycle node.

Subscribes ``human/observations`` (HumanAction), keeps the HumanBelief of its agent and
publishes ``belief/state`` (BeliefState, latched) after activation, after every accepted
observation and after a reset; a rejected observation is logged and changes nothing.
Serves ``~/reset`` (ResetBelief).

Topic names are relative: in the root namespace they are ``/human/observations`` and
``/belief/state``. Several humans = several belief nodes, one per namespace, each with
``belief/state:=/belief/state`` (and ``human/observations:=/human/observations``)
remapped, feeding one recognition node; actions of other agents are ignored.
"""

from __future__ import annotations

from cohab_core.errors import BeliefModelError
from cohab_core.scenario import load_scenario
from cohab_ros.lifecycle import run_node
from cohab_ros.msg_convert import belief_to_msg, observation_from_msg
from cohab_ros.node_setup import ScenarioLifecycleNode, Throttle, clipped
from cohab_ros.params import RECONFIGURE, scenario_problem
from cohab_ros.qos import STATE_QOS, event_qos
from rclpy.parameter import Parameter

from cohab_msgs.msg import BeliefState, HumanAction
from cohab_msgs.srv import ResetBelief

from .belief import HumanBelief, load_beliefs

STRANGER_LOG_PERIOD = 5.0
"""Seconds between two log lines about the same unknown agent on the observation topic."""

OBSERVATION_QOS = event_qos(100)
"""Events, deep enough that a replay at 10x the recorded rate loses nothing."""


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
        self._pub = None
        self._sub = None
        self._srv = None

    # -- parameters ---------------------------------------------------------------------
    def _bad_param(self, p: Parameter) -> str:
        if p.name not in ('scenario', 'agent'):
            return ''
        if self._active:
            return 'cannot change while active; deactivate and clean up, then configure again'
        return scenario_problem(p.value) if p.name == 'scenario' else ''

    # -- lifecycle ----------------------------------------------------------------------
    def configure(self, name: str) -> str:
        """Load the scenario and the belief of the agent; create publisher and service."""
        agent = self.agent_param()
        scenario = load_scenario(name)
        beliefs = load_beliefs(scenario)
        if not agent:
            agent = scenario.humans[0].agent
        scenario.human(agent)
        self._belief = beliefs[agent]
        self._humans = frozenset(h.agent for h in scenario.humans)
        self._pub = self.create_lifecycle_publisher(BeliefState, 'belief/state', STATE_QOS)
        self._sub = self.create_subscription(HumanAction, 'human/observations',
                                             self._on_observation, OBSERVATION_QOS)
        self._srv = self.create_service(ResetBelief, '~/reset', self._on_reset)
        return (f'scenario {scenario.name!r}, agent {agent!r}, '
                f'{len(self._belief.hypotheses)} goal hypotheses')

    def on_active(self) -> None:
        """Publish the current belief."""
        self._publish()

    def teardown(self) -> None:
        """Forget the belief and destroy the entities made by configure."""
        super().teardown()
        self.destroy_entities(self._pub, self._sub, self._srv)
        self._pub = self._sub = self._srv = None
        self._belief = None
        self._humans = frozenset()

    # -- callbacks ----------------------------------------------------------------------
    def _on_observation(self, msg: HumanAction) -> None:
        topic = self._sub.topic_name if self._sub else 'human/observations'
        belief = self._belief
        if belief is None:
            return
        if not self._active:
            self.get_logger().warning(f'{topic}: inactive, observation '
                                      f'{clipped(msg.action)!r} step {msg.step} dropped',
                                      throttle_duration_sec=5.0)
            return
        agent = msg.agent.strip().lower()
        if agent != belief.agent:
            if agent in self._humans:  # another human's belief node takes it
                self.get_logger().debug(f'{topic}: ignored action of agent {agent!r}')
            elif self._strangers.due(agent):
                self.get_logger().warning(
                    f'{topic}: HumanAction step {msg.step} dropped: agent '
                    f'{clipped(msg.agent)!r} is not a human of the scenario '
                    f'({", ".join(sorted(self._humans))}); logged once per agent per '
                    f'{STRANGER_LOG_PERIOD:g} s')
            return
        try:
            obs = observation_from_msg(msg)
            belief.check(obs)
        except BeliefModelError as err:
            field = 'action' if msg.action.strip().lower() not in \
                belief.problem.domain.actions else 'arguments'
            value = msg.action if field == 'action' else list(msg.arguments)
            self.get_logger().error(f'{topic}: {field} {clipped(repr(value))} of HumanAction step '
                                    f'{msg.step} rejected: {clipped(str(err))}')
            return
        result = belief.observe(obs)
        if result.duplicate:
            self.get_logger().debug(f'{topic}: {obs.label} {result.reason}')
            return
        if not result.accepted:
            self.get_logger().warning(f'{topic}: {obs.label} not applied: {result.reason}')
            return
        self.get_logger().info(f'{topic}: accepted {obs.label} as step {belief.step}')
        self._publish()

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
            dropped = belief.step
            belief.reset()
            self._publish()
            response.success = True
            response.message = f'belief about {belief.agent!r} reset ({dropped} observations ' \
                               'forgotten)'
            self.get_logger().info(response.message)
        return response

    def _publish(self) -> None:
        if self._belief is None or self._pub is None or not self._active:
            return
        msg = belief_to_msg(self._belief.snapshot())
        msg.header.stamp = self.get_clock().now().to_msg()
        self._pub.publish(msg)


def main(args: list[str] | None = None) -> None:
    """Run the belief node."""
    run_node(BeliefNode, args)
