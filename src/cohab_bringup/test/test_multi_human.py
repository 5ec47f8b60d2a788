"""Several humans (section 2.3): ``./cohab graph usar2`` with one belief node per human.

Each test starts the runner as a process in a ROS domain of its own (``free_domain``:
domain_coordinator's scheme; localhost-only discovery) and always stops it, even when the
test fails: the runner shuts its nodes down, and they die with it if it is killed. The test
publishes HumanAction observations of both humans on the shared ``/human/observations`` and
reads the shared ``/belief/state``, ``/recognition/profiles`` and ``/robot/plan``.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from dataclasses import dataclass

import pytest
from cohab_belief.belief_node import OBSERVATION_QOS
from cohab_bringup.harness import Inbox, Probe, Proc, free_domain, spawn

from cohab_msgs.msg import BeliefState, GoalDistribution, HumanAction, ResourceProfiles, RobotPlan
from cohab_msgs.srv import ResetBelief

pytestmark = [pytest.mark.ros, pytest.mark.slow]

PRIORITY = {'commander': 1.0, 'medic': 0.5}
"""The humans of scenarios/usar2 and their priorities."""
OBSERVATIONS = [('commander', 'move', ('room8', 'room5')), ('medic', 'move', ('room7', 'hall5')),
                ('commander', 'move', ('room5', 'hall5'))]
"""Interleaved actions of both humans, as the robot would see them."""
UP = 60.0  # s for the graph to come up (three to four node processes, first solve)
DISCOVERY = 5.0


@dataclass
class Graph:
    """The runner process and the probe's inboxes on the graph's shared topics."""

    probe: Probe
    runner: Proc
    beliefs: Inbox
    goals: Inbox
    profiles: Inbox
    plans: Inbox

    def belief_nodes(self, expected: set[str]) -> set[str]:
        """Namespaces of the belief nodes in the graph, once ``expected`` are discovered.

        A multi-human graph puts each belief node in its human's namespace: one in ``/`` is a
        single-human graph's, not this one's.
        """
        def found() -> set[str]:
            return {ns for name, ns in self.probe.node.get_node_names_and_namespaces()
                    if name == 'belief_node' and ns != '/'}
        self.probe.spin_until(lambda: expected <= found(), DISCOVERY, f'belief nodes {expected}')
        self.probe.spin_for(0.3)  # any further one
        return found()

    def latest_beliefs(self) -> dict[str, BeliefState]:
        """The newest BeliefState of each agent."""
        return {m.agent: m for m in self.beliefs.messages}

    def observe(self, actions: list[tuple[str, str, tuple[str, ...]]], subscribers: int) -> None:
        """Publish the actions on /human/observations once ``subscribers`` belief nodes listen."""
        pub = self.probe.node.create_publisher(HumanAction, '/human/observations',
                                               OBSERVATION_QOS)
        self.probe.spin_until(lambda: pub.get_subscription_count() >= subscribers, DISCOVERY,
                              f'{subscribers} subscribers on /human/observations')
        steps: dict[str, int] = {}
        for agent, action, args in actions:
            steps[agent] = steps.get(agent, 0) + 1
            msg = HumanAction(agent=agent, action=action, arguments=[agent, *args],
                              step=steps[agent])
            msg.header.stamp = self.probe.node.get_clock().now().to_msg()
            pub.publish(msg)

    def wait_goals(self, counts: dict[str, int], timeout: float = 30.0) -> tuple[int, int]:
        """Wait for each agent's GoalDistribution after ``counts[agent]`` observations.

        Returns the newest goals stamp: the recognition node stamps the ResourceProfiles it
        publishes with a GoalDistribution alike (the two topics may arrive in any order).
        """
        def done() -> bool:
            seen = {m.agent for m in self.goals.messages
                    if counts.get(m.agent) == m.observation_count}
            return seen == set(counts)
        self.probe.spin_until(done, timeout, f'goal posteriors after {counts}')
        self.probe.spin_for(0.3)  # a repeated update, if one is on its way
        return max(stamp(m) for m in self.goals.messages)

    def profiles_at(self, when: tuple[int, int], timeout: float = 10.0) -> ResourceProfiles:
        """The ResourceProfiles published with the goals stamped ``when``."""
        return self.probe.spin_until(
            lambda: next((m for m in self.profiles.messages if stamp(m) == when), None),
            timeout, f'profiles stamped {when}')

    def plan_after(self, when: tuple[int, int], origin_step: int,
                   timeout: float = 30.0) -> RobotPlan:
        """The first RobotPlan from ``origin_step`` solved after ``when``.

        ``when`` is the stamp of the profiles the plan should answer; a plan for older
        profiles may still finish after it, hence the origin step.
        """
        return self.probe.spin_until(
            lambda: next((m for m in self.plans.messages
                          if stamp(m) >= when and m.origin_step == origin_step), None),
            timeout, f'a plan from step {origin_step} after {when}')


def stamp(msg: object) -> tuple[int, int]:
    """A message's header stamp as (sec, nanosec)."""
    return msg.header.stamp.sec, msg.header.stamp.nanosec


@pytest.fixture
def graph_args() -> list[str]:
    """Extra arguments of ``graph usar2`` (overridden by parametrised tests)."""
    return []


@pytest.fixture
def graph(graph_args: list[str], monkeypatch: pytest.MonkeyPatch) -> Iterator[Graph]:
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    with free_domain() as domain:
        monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
        with Probe(domain, 'multi_human_probe') as probe:
            boxes = [probe.inbox('/belief/state', BeliefState),
                     probe.inbox('/recognition/goals', GoalDistribution),
                     probe.inbox('/recognition/profiles', ResourceProfiles),
                     probe.inbox('/robot/plan', RobotPlan)]
            with spawn('graph', 'graph', 'usar2', *graph_args, domain=domain,
                       echo=bool(os.environ.get('COHAB_TEST_ECHO'))) as runner:
                try:
                    runner.wait_for_line(r'^graph active$', UP)
                except TimeoutError as err:
                    pytest.fail(str(err))
                yield Graph(probe, runner, *boxes)


def sources(profiles: ResourceProfiles) -> dict[str, set[float]]:
    """source_agent -> the priorities its profiles carry."""
    out: dict[str, set[float]] = {}
    for p in profiles.profiles:
        out.setdefault(p.source_agent, set()).add(p.priority)
    return out


def uses_a_medkit(profiles: ResourceProfiles, agent: str) -> bool:
    """Whether the agent's usage profile of some medkit is non-zero."""
    return any(p.kind == p.USAGE and p.source_agent == agent and max(p.probability) > 0.0
               for p in profiles.profiles)


def test_each_human_has_a_belief_node_and_profiles(graph: Graph) -> None:
    assert graph.belief_nodes({'/commander', '/medic'}) == {'/commander', '/medic'}
    t0 = graph.wait_goals({'commander': 0, 'medic': 0})
    profiles = graph.profiles_at(t0)
    assert sources(profiles) == {a: {p} for a, p in PRIORITY.items()}
    assert not any(p.zero_conflict for p in profiles.profiles)
    assert all(uses_a_medkit(profiles, agent) for agent in PRIORITY)
    plan = graph.plan_after(t0, 0)  # both humans' profiles answered: at step 0, under
    # compromise's chance constraints, no plan avoids their likely medkit uses: it waits
    assert plan.status in ('OPTIMAL', 'INFEASIBLE'), plan.reason
    if plan.status == 'INFEASIBLE':
        assert 'usage_limit' in plan.reason, plan.reason
    beliefs = graph.latest_beliefs()
    assert {a: b.step for a, b in beliefs.items()} == {'commander': 0, 'medic': 0}


def test_each_belief_node_takes_only_its_humans_observations(graph: Graph) -> None:
    graph.wait_goals({'commander': 0, 'medic': 0})
    graph.probe.spin_until(lambda: set(graph.latest_beliefs()) == set(PRIORITY), DISCOVERY,
                           'both beliefs at step 0')
    graph.observe(OBSERVATIONS, subscribers=2)
    t0 = graph.wait_goals({'commander': 2, 'medic': 1})
    graph.probe.spin_for(0.5)  # nothing more should come
    beliefs = graph.latest_beliefs()
    assert {a: b.step for a, b in beliefs.items()} == {'commander': 2, 'medic': 1}
    for agent, belief in beliefs.items():
        assert {o.agent for o in belief.observations} <= {agent}
    assert [o.arguments[2] for o in beliefs['commander'].observations] == ['room5', 'hall5']
    assert [o.arguments[2] for o in beliefs['medic'].observations] == ['hall5']
    # Each belief node published its states in step order (one per batch of observations),
    # ending with all of its human's: 0, then 1 and 2 (or 2 at once), and 0, 1.
    steps = {a: [m.step for m in graph.beliefs.messages if m.agent == a] for a in PRIORITY}
    assert steps['commander'] in ([0, 1, 2], [0, 2]) and steps['medic'] == [0, 1], steps
    profiles = graph.profiles_at(t0)
    assert profiles.origin_step == 2
    assert sources(profiles) == {a: {p} for a, p in PRIORITY.items()}
    plan = graph.plan_after(t0, 2)
    assert plan.status == 'OPTIMAL', plan.reason


@pytest.mark.parametrize('graph_args', [['--agents', 'medic']])
def test_agents_chooses_the_belief_nodes(graph: Graph) -> None:
    assert graph.belief_nodes({'/medic'}) == {'/medic'}
    graph.wait_goals({'medic': 0})
    graph.observe(OBSERVATIONS, subscribers=1)
    t0 = graph.wait_goals({'medic': 1})
    assert sources(graph.profiles_at(t0)) == {'medic': {0.5}}
    assert {a: b.step for a, b in graph.latest_beliefs().items()} == {'medic': 1}
    answer = graph.probe.call(ResetBelief, '/medic/belief_node/reset',
                              ResetBelief.Request(agent='medic'))
    assert answer.success, answer.message
    graph.probe.spin_until(lambda: graph.latest_beliefs()['medic'].step == 0, 10.0,
                           'medic belief reset')
