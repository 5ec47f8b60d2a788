"""viz_node as a process: /cohab/markers from what the probe, or the graph, publishes."""

from __future__ import annotations

import math
import os
from collections.abc import Iterator

import pytest
from cohab_bringup.harness import NodeGraph, Probe, free_domain, spawn
from cohab_ros.qos import STATE_QOS
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from visualization_msgs.msg import Marker, MarkerArray

from cohab_msgs.msg import (
    AgentAction,
    GroundAtom,
    PlanStep,
    PredictedPlans,
    ResourceHolder,
    RobotPlan,
    RobotState,
    WorldStep,
)

pytestmark = pytest.mark.ros

COMPROMISE = [
    'move robot room1 hall1', 'move robot hall1 hall2', 'move robot hall2 hall3',
    'move robot hall3 hall4', 'move_reverse robot hall4 room4', 'move_reverse robot room4 room3',
    'pick_up_medkit robot mk2 room3', 'move robot room3 room4', 'move robot room4 hall4',
    'move_reverse robot hall4 hall3', 'conduct_triage robot hall3', 'drop_off robot mk2 hall3']
HALL3 = (4.0, 0.0)  # the bundled usar layout
ROOM1 = (0.0, 2.0)
COMMANDER = (10.0, 2.0)  # commander.pddl's start
MOVES = ('move', 'move_reverse')  # the usar domain's actions that change a location
ECHO = bool(os.environ.get('COHAB_TEST_ECHO'))


def plan_msg(actions: list[str]) -> RobotPlan:
    return RobotPlan(steps=[PlanStep(index=i, action=a.split()[0], arguments=a.split()[1:],
                                     name='_'.join(a.split()).upper(), cost=1.0)
                            for i, a in enumerate(actions, start=1)],
                     status='OPTIMAL', horizon=len(actions), origin_step=0)


def atom(text: str) -> GroundAtom:
    words = text.strip('()').split()
    return GroundAtom(predicate=words[0], arguments=words[1:])


def by_ns(msg: MarkerArray) -> dict[str, list[Marker]]:
    out: dict[str, list[Marker]] = {}
    for m in msg.markers[1:]:
        out.setdefault(m.ns, []).append(m)
    return out


def has(box, *namespaces: str):
    """The newest MarkerArray if it has every namespace, else None."""
    msg = box.last
    return msg if msg is not None and set(namespaces) <= set(by_ns(msg)) else None


@pytest.fixture
def viz() -> Iterator[tuple[Probe, object, object]]:
    """viz_node active in a domain of its own, and the probe's inbox of /cohab/markers."""
    with free_domain() as domain, Probe(domain, 'viz_probe') as probe:
        markers = probe.inbox('/cohab/markers', MarkerArray)
        proc = spawn('viz_node', 'viz_node', '--ros-args', '-p', 'scenario:=usar',
                     domain=domain, echo=ECHO)
        try:
            client = probe.lifecycle('viz_node')
            client.wait(30.0, alive=lambda: proc.alive)
            client.configure(30.0)
            client.activate(30.0)
            yield probe, markers, proc
        finally:
            proc.stop()


def test_markers_follow_the_robot_and_its_plan(viz) -> None:
    probe, markers, proc = viz
    first = probe.spin_until(lambda: has(markers, 'locations', 'agents'), 20.0,
                             'the map after activation')
    assert first.markers[0].action == Marker.DELETEALL
    assert {m.header.frame_id for m in first.markers} == {'map'}
    assert len(by_ns(first)['locations']) == 13 and 'robot_plan' not in by_ns(first)
    state_pub = probe.node.create_publisher(RobotState, '/robot/state', STATE_QOS)
    plan_pub = probe.node.create_publisher(RobotPlan, '/robot/plan', STATE_QOS)
    step_pub = probe.node.create_publisher(WorldStep, '/world/steps', STATE_QOS)
    plan_pub.publish(plan_msg(COMPROMISE))
    state_pub.publish(RobotState(agent='robot', step=3, state=[atom('(at robot hall3)'),
                                                                atom('(at mk2 room3)')],
                                 last_action=AgentAction(agent='robot', action='move',
                                                         arguments=['robot', 'hall2', 'hall3'],
                                                         step=3),
                                 outcome=RobotState.SUCCEEDED))
    step_pub.publish(WorldStep(step=3, holders=[ResourceHolder(resource='mk1',
                                                               holder='commander'),
                                                ResourceHolder(resource='mk2', holder='')]))

    def robot_in_hall3() -> MarkerArray | None:
        msg = has(markers, 'robot_plan', 'robot_plan_steps', 'agents', 'resources')
        if msg is None:
            return None
        robot = by_ns(msg)['agents'][0]
        held = by_ns(msg)['resource_labels'][0].text == 'mk1 (commander)'
        near = math.dist((robot.pose.position.x, robot.pose.position.y), HALL3) < 0.5
        return msg if near and held else None

    msg = probe.spin_until(robot_in_hall3, 20.0, 'markers of the robot in hall3 with its plan')
    ns = by_ns(msg)
    assert {m.header.frame_id for m in msg.markers} == {'map'}
    assert {'locations', 'location_labels', 'connections', 'agents', 'agent_labels',
            'resources', 'resource_labels', 'robot_plan', 'robot_plan_steps'} <= set(ns)
    [path] = ns['robot_plan']
    assert path.type == Marker.LINE_STRIP and len(path.points) == 10
    assert math.dist((path.points[0].x, path.points[0].y), ROOM1) < 0.5
    steps = ns['robot_plan_steps']
    assert [m.id for m in steps] == list(range(1, 13))
    assert [m.text.split()[0] for m in steps] == [str(i) for i in range(1, 13)]
    assert [m.color.a for m in steps[:4]] == [pytest.approx(0.35)] * 3 + [1.0]  # 3 steps done
    assert all(m.type == Marker.TEXT_VIEW_FACING for m in steps)
    assert by_ns(msg)['agents'][0].type == Marker.CUBE

    # a malformed RobotState is dropped (logged); the markers stay
    count = len(markers)
    state_pub.publish(RobotState(agent='the robot', step=4))
    proc.wait_for_line(r'robot/state rejected', 10.0)
    probe.spin_for(0.3)
    assert len(markers) == count

    # frame_id: the next MarkerArray is in the new frame
    request = SetParameters.Request(parameters=[Parameter(name='frame_id', value=ParameterValue(
        type=ParameterType.PARAMETER_STRING, string_value='world'))])
    answer = probe.call(SetParameters, '/viz_node/set_parameters', request)
    assert answer.results[0].successful, answer.results[0].reason
    probe.spin_until(lambda: markers.last.markers[0].header.frame_id == 'world', 10.0,
                     'markers in frame world')


def moving_weights(plans: PredictedPlans) -> list[float]:
    """The weights of the plans that move the human (drawn as paths), heaviest first."""
    return sorted((p.weight for p in plans.plans if any(s.action in MOVES for s in p.steps)),
                  reverse=True)


def test_markers_of_the_open_loop_graph() -> None:
    """The graph's nodes and viz_node: goal posteriors, predicted plans, the robot's plan."""
    # No chance constraints: with the whole hypothesis goal set at step 0 compromise's would
    # leave the robot no plan yet (it waits), and this test wants one drawn.
    unconstrained = {'planner_node': {'usage_limit': 0.0, 'epsilon': 0.01}}
    with free_domain() as domain, Probe(domain, 'viz_graph_probe') as probe, \
            NodeGraph(domain, probe, unconstrained) as graph:
        markers = probe.inbox('/cohab/markers', MarkerArray)
        plans = probe.inbox('/recognition/plans', PredictedPlans)
        graph.start('viz')
        graph.start_all()

        def complete() -> MarkerArray | None:
            """Markers with goals, the robot's plan and the latest predicted plans drawn."""
            msg = has(markers, 'goals', 'goal_labels', 'robot_plan', 'predicted_plans')
            if msg is None or plans.last is None:
                return None
            alphas = sorted((m.color.a for m in by_ns(msg)['predicted_plans']), reverse=True)
            return msg if alphas == pytest.approx(moving_weights(plans.last)) else None

        msg = probe.spin_until(complete, 60.0, 'markers with goals, predicted plans and the '
                               'robot plan')
        latest = plans.last
    assert latest.agent == 'commander' and latest.plans
    weights = [p.weight for p in latest.plans]
    assert weights == sorted(weights, reverse=True) and sum(weights) <= 1.0 + 1e-9
    assert all(s.step == latest.origin_step + i
               for p in latest.plans for i, s in enumerate(p.steps, start=1))
    ns = by_ns(msg)
    predicted = ns['predicted_plans']
    assert len(predicted) == len(moving_weights(latest)) >= 1
    assert all(m.type == Marker.LINE_STRIP and len(m.points) >= 2 for m in predicted)
    assert all(math.dist((m.points[0].x, m.points[0].y), COMMANDER) < 0.5 for m in predicted)
    assert {m.header.frame_id for m in msg.markers} == {'map'}
    assert len(ns['goals']) == len(ns['goal_labels']) >= 2
    assert sum(m.color.a for m in ns['goals']) == pytest.approx(1.0)  # one posterior
    assert all(m.text.startswith('commander ') for m in ns['goal_labels'])
    path = ns['robot_plan'][0]
    assert math.dist((path.points[0].x, path.points[0].y), ROOM1) < 0.5  # robot.pddl's start
    commander = ns['agents'][1]
    assert math.dist((commander.pose.position.x, commander.pose.position.y), COMMANDER) < 0.5
