"""Bad messages never kill a node nor lose accepted data (in-process, real topics).

Nodes and a probe node share one rclpy context in a free ROS domain (localhost only); the
probe publishes on the real topics with the nodes' QoS and collects their outputs.
"""

import math
import threading
import time
from collections.abc import Callable, Iterator

import pytest
from cohab_belief.belief import load_beliefs
from cohab_belief.belief_node import OBSERVATION_QOS, BeliefNode
from cohab_bringup.harness import Probe, free_domain
from cohab_core.human import Observation
from cohab_core.profile import ProfileKind, ProfileSet, ResourceProfile
from cohab_core.scenario import load_scenario, resolve
from cohab_core.task import Fact
from cohab_ros.convert.observations import belief_to_msg
from cohab_ros.convert.profiles import profiles_to_msg
from cohab_ros.qos import STATE_QOS
from rclpy.executors import SingleThreadedExecutor
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.parameter import Parameter

from cohab_msgs.msg import BeliefState, GoalDistribution, HumanAction, ResourceProfiles, RobotPlan

pytestmark = pytest.mark.ros

USAR = str(resolve('usar').parent)
SUCCESS = TransitionCallbackReturn.SUCCESS


@pytest.fixture
def graph() -> Iterator:
    """(context, executor, probe node, start(cls, **params) -> active node)."""
    with free_domain() as free, Probe(free) as own:
        ctx, executor, probe = own.context, own.executor, own.node
        nodes = []

        def start(cls: type, **params: object):
            node = cls(context=ctx, parameter_overrides=[
                Parameter(k, value=v) for k, v in {'scenario': USAR, **params}.items()])
            nodes.append(node)
            executor.add_node(node)
            assert node.trigger_configure() == SUCCESS
            assert node.trigger_activate() == SUCCESS
            return node

        try:
            yield ctx, executor, probe, start
        finally:
            executor.shutdown()  # before the nodes go, as Probe.close does for its own
            for node in nodes:
                node.destroy_node()


def spin_until(executor: SingleThreadedExecutor, done: Callable[[], bool],
               timeout: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout
    while not done() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    return done()


def test_belief_node_survives_bad_actions(graph, capfd) -> None:
    _, executor, probe, start = graph
    states: list[BeliefState] = []
    probe.create_subscription(BeliefState, '/belief/state', states.append, STATE_QOS)
    pub = probe.create_publisher(HumanAction, '/human/observations', OBSERVATION_QOS)
    node = start(BeliefNode)
    assert spin_until(executor, lambda: states and pub.get_subscription_count() > 0)
    assert states[-1].step == 0 and states[-1].agent == 'commander'

    def send(action: str, *args: str, agent: str = 'commander', step: int = 0) -> None:
        pub.publish(HumanAction(agent=agent, action=action, arguments=list(args), step=step))

    send('fly', 'commander')
    send('move', 'commander', 'room8', 'atlantis')
    send('move', 'commander')
    send('move', 'medic', 'room8', 'room5', agent='medic')  # nobody of the scenario: logged
    send('move', 'commander', 'room8', 'room5', agent='')  # no agent: logged
    send('x' * 100_000, 'commander')  # a 100 KB action: rejected, its log line clipped
    send('move', 'commander', 'room8', 'room5', step=1)
    assert spin_until(executor, lambda: states[-1].step == 1)
    send('move', 'commander', 'room8', 'room5', step=1)  # re-sent: duplicate, ignored
    send('move', 'commander', 'room1', 'hall1', step=2)  # not applicable: logged, not applied
    assert spin_until(executor, lambda: states[-1].heard_step == 2)  # it was heard, not applied
    final = states[-1]
    assert final.step == 1 and len(final.observations) == 1
    assert [(s.step, s.heard_step) for s in states] == [(0, 0), (1, 1), (1, 2)]
    err = capfd.readouterr().err
    assert '(move commander room1 hall1) not applied: not applicable' in err
    assert "/human/observations: action 'fly'" in err
    assert "/human/observations: arguments ['commander', 'room8', 'atlantis']" in err
    assert 'unknown object' in err and 'takes 3 argument(s)' in err
    assert "agent 'medic' is not a human of the scenario (commander)" in err
    assert "agent '' is not a human of the scenario" in err
    assert '(100002 characters)' in err  # the repr of the huge action, clipped
    assert max(len(line) for line in err.splitlines()) < 2000
    assert node._belief.step == 1


def test_recognition_node_publishes_goals_and_profiles(graph) -> None:
    from cohab_recognition.recognition_node import RecognitionNode

    _, executor, probe, start = graph
    goals: list[GoalDistribution] = []
    profiles: list[ResourceProfiles] = []
    probe.create_subscription(GoalDistribution, '/recognition/goals', goals.append, STATE_QOS)
    probe.create_subscription(ResourceProfiles, '/recognition/profiles', profiles.append,
                              STATE_QOS)
    pub = probe.create_publisher(BeliefState, '/belief/state', STATE_QOS)
    start(RecognitionNode)
    bad = BeliefState(agent='commander', step=3)  # no hypotheses, step != observations
    bad_pub = probe.create_publisher(BeliefState, '/belief/state', STATE_QOS)
    assert spin_until(executor, lambda: bad_pub.get_subscription_count() > 0)
    bad_pub.publish(bad)  # rejected; the good belief after it is recognised
    belief = load_beliefs(load_scenario(USAR))['commander']
    pub.publish(belief_to_msg(belief.snapshot()))
    assert spin_until(executor, lambda: goals and profiles, timeout=30.0)
    assert len(goals) == 1  # the bad belief produced nothing
    assert goals[-1].agent == 'commander' and goals[-1].observation_count == 0
    assert math.isclose(sum(g.probability for g in goals[-1].goals), 1.0, rel_tol=1e-6)
    assert profiles[-1].origin_step == 0 and profiles[-1].profiles
    assert {p.source_agent for p in profiles[-1].profiles} == {'commander'}


def test_planner_node_keeps_last_plan_on_bad_profiles(graph, capfd) -> None:
    from cohab_planner.planner_node import PlannerNode

    _, executor, probe, start = graph
    plans: list[RobotPlan] = []
    probe.create_subscription(RobotPlan, '/robot/plan', plans.append, STATE_QOS)
    pub = probe.create_publisher(ResourceProfiles, '/recognition/profiles', STATE_QOS)
    start(PlannerNode, horizon=12)
    good = profiles_to_msg(ProfileSet(0, (  # medkits where they start, never used
        ResourceProfile('mk1', ProfileKind.USAGE, (0.0,) * 13, None, 'commander'),
        ResourceProfile('mk1', ProfileKind.FLUENT, (1.0,) * 13, Fact('at', ('mk1', 'room2')),
                        'commander'),
        ResourceProfile('mk2', ProfileKind.FLUENT, (1.0,) * 13, Fact('at', ('mk2', 'room3')),
                        'commander'))))
    pub.publish(good)
    assert spin_until(executor, lambda: plans, timeout=30.0)
    assert plans[-1].status in ('OPTIMAL', 'FEASIBLE'), plans[-1].reason
    assert len(plans[-1].steps) == 12 and plans[-1].steps[0].name
    bad = profiles_to_msg(ProfileSet(1, (
        ResourceProfile('mk1', ProfileKind.USAGE, (0.0,) * 13, None, 'commander'),)))
    bad.profiles[0].probability[4] = math.nan
    wrong = profiles_to_msg(ProfileSet(2, (
        ResourceProfile('mk9', ProfileKind.USAGE, (0.0,) * 13, None, 'commander'),)))
    err = ''
    for msg, line in ((bad, 'nan'), (wrong, "'mk9' is not a resource")):
        pub.publish(msg)  # each rejection is logged before the next is sent (depth 1)

        def logged(line: str = line) -> bool:
            nonlocal err
            err += capfd.readouterr().err
            return line in err
        assert spin_until(executor, logged, timeout=30.0), line
    good.origin_step = 3
    pub.publish(good)  # and the channel still works: one more plan, for this one
    assert spin_until(executor, lambda: len(plans) == 2, timeout=30.0)
    assert [p.origin_step for p in plans] == [0, 3]
    err += capfd.readouterr().err
    assert '/recognition/profiles: rejected, last plan kept: ResourceProfiles.profiles[0]' \
           '.probability[4]: nan' in err
    assert "'mk9' is not a resource of the scenario" in err


def test_planner_node_names_topic_and_field_of_bad_states_and_answers(graph, capfd) -> None:
    from cohab_planner.planner_node import PlannerNode

    from cohab_msgs.msg import NegotiationResponse, RobotState, StepInterval

    _, executor, probe, start = graph
    state_pub = probe.create_publisher(RobotState, '/robot/state', STATE_QOS)
    answer_pub = probe.create_publisher(NegotiationResponse, '/human/negotiation_response',
                                        STATE_QOS)
    start(PlannerNode)
    assert spin_until(executor, lambda: answer_pub.get_subscription_count() and
                      state_pub.get_subscription_count())
    state_pub.publish(RobotState(agent='commander', step=1))
    answer_pub.publish(NegotiationResponse(agent='commander', resource='mk1', accepted=True,
                                           intervals=[StepInterval(first=5, last=4)]))
    err = ''

    def logged() -> bool:
        nonlocal err
        err += capfd.readouterr().err
        return all(line in err for line in (
            "/robot/state: rejected: RobotState.agent: 'commander' is not the robot 'robot'",
            '/human/negotiation_response: rejected: NegotiationResponse.intervals[0]: last 4 '
            '< first 5'))
    assert spin_until(executor, logged, timeout=30.0), err


def test_planner_node_negotiation_survives_late_readers_and_repeats(graph, capfd) -> None:
    """A request written before the human's reader matched still reaches him.

    (The lockstep episode waited for ever on such a lost request.) A repeated answer counts once.
    """
    from cohab_planner.planner_node import PlannerNode
    from cohab_ros.qos import NEGOTIATION_QOS

    from cohab_msgs.msg import NegotiationRequest, NegotiationResponse

    _, executor, probe, start = graph
    plans: list[RobotPlan] = []
    probe.create_subscription(RobotPlan, '/robot/plan', plans.append, STATE_QOS)
    pub = probe.create_publisher(ResourceProfiles, '/recognition/profiles', STATE_QOS)
    start(PlannerNode, behaviour='negotiation', horizon=12)
    steps = range(14)  # the commander holds mk1 at 7..12 (section 3.3)
    pub.publish(profiles_to_msg(ProfileSet(0, (
        ResourceProfile('mk1', ProfileKind.USAGE, [float(7 <= t <= 12) for t in steps], None,
                        'commander'),
        ResourceProfile('mk1', ProfileKind.FLUENT, [float(t <= 6) for t in steps],
                        Fact('at', ('mk1', 'room2')), 'commander'),
        ResourceProfile('mk2', ProfileKind.FLUENT, [1.0] * 14, Fact('at', ('mk2', 'room3')),
                        'commander')))))
    assert spin_until(executor, lambda: plans, timeout=30.0)
    assert plans[0].awaiting_answers == 1
    requests: list[NegotiationRequest] = []  # the human's reader, matched after the request
    probe.create_subscription(NegotiationRequest, '/robot/negotiation', requests.append,
                              NEGOTIATION_QOS)
    assert spin_until(executor, lambda: requests, timeout=30.0)
    request = requests[0]
    assert (request.agent, request.resource) == ('commander', 'mk1')
    answers = probe.create_publisher(NegotiationResponse, '/human/negotiation_response',
                                     NEGOTIATION_QOS)
    answer = NegotiationResponse(agent=request.agent, resource=request.resource,
                                 intervals=request.intervals, accepted=True, reason='ok')
    answers.publish(answer)
    assert spin_until(executor, lambda: len(plans) == 2, timeout=30.0)
    assert plans[1].awaiting_answers == 0 and plans[1].status in ('OPTIMAL', 'FEASIBLE')
    answers.publish(answer)  # a repeat (the human answered a repeated request)
    err = ''

    def ignored() -> bool:
        nonlocal err
        err += ''.join(capfd.readouterr())
        return 'not awaited, ignored' in err
    assert spin_until(executor, ignored, timeout=30.0), err
    executor.spin_once(timeout_sec=0.2)
    assert len(plans) == 2  # the repeat made no plan


def call(executor: SingleThreadedExecutor, client: object, request: object) -> object:
    assert spin_until(executor, client.service_is_ready)
    future = client.call_async(request)
    assert spin_until(executor, future.done, timeout=30.0)
    return future.result()


def test_services(graph) -> None:
    from cohab_planner.planner_node import PlannerNode

    from cohab_msgs.srv import PlanRequest, ResetBelief

    _, executor, probe, start = graph
    belief = start(BeliefNode)
    start(PlannerNode)
    seed = Observation('commander', 'move', ('commander', 'room8', 'room5'))
    assert belief._belief.observe(seed).accepted
    reset = probe.create_client(ResetBelief, '/belief_node/reset')
    answer = call(executor, reset, ResetBelief.Request(agent='someone_else'))
    assert not answer.success and 'commander' in answer.message
    answer = call(executor, reset, ResetBelief.Request())
    assert answer.success and belief._belief.step == 0
    plan = probe.create_client(PlanRequest, '/robot/plan_request')
    answer = call(executor, plan, PlanRequest.Request(horizon=5, behaviour='greed'))
    assert not answer.success and 'greed' in answer.message
    answer = call(executor, plan, PlanRequest.Request(horizon=5))
    # No profiles yet: no medkit is known to be anywhere, so the robot cannot do triage.
    assert not answer.success and answer.plan.horizon == 5
    assert answer.plan.status == 'INFEASIBLE' and answer.message == answer.plan.reason


def test_plan_request_does_not_block_the_node(graph, monkeypatch) -> None:
    # While /robot/plan_request is being solved the node still answers its lifecycle
    # services: the request is served by a thread of its own, not the node's executor.
    from cohab_planner.planner_node import PlannerNode
    from lifecycle_msgs.srv import GetState

    from cohab_msgs.srv import PlanRequest

    _, executor, probe, start = graph
    node = start(PlannerNode)
    solving, release = threading.Event(), threading.Event()
    solve = node.planner.solve

    def held_solve(problem, **options):
        solving.set()
        release.wait(timeout=10.0)
        return solve(problem, **options)

    monkeypatch.setattr(node.planner, 'solve', held_solve)
    plan = probe.create_client(PlanRequest, '/robot/plan_request')
    state = probe.create_client(GetState, '/planner_node/get_state')
    assert spin_until(executor, plan.service_is_ready)
    pending = plan.call_async(PlanRequest.Request(horizon=5))
    assert spin_until(executor, solving.is_set)
    assert call(executor, state, GetState.Request()).current_state.label == 'active'
    assert not pending.done()  # still solving
    release.set()
    assert spin_until(executor, pending.done, timeout=30.0)
    answer = pending.result()
    assert answer.plan.horizon == 5 and answer.plan.status == 'INFEASIBLE'
