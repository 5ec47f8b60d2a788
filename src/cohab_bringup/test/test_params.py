"""Parameter validation of the three nodes, in-process: a bad value is refused with a reason.

Each node runs in this process on an rclpy context of its own, in a free ROS domain with
localhost-only discovery (set before rclpy.init).
"""

import os
from collections.abc import Iterator
from pathlib import Path

import pytest
import rclpy
from cohab_belief.belief_node import BeliefNode
from cohab_bringup.harness import free_domain
from cohab_core.scenario import resolve
from cohab_ros.node_setup import own_context
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.parameter import Parameter

pytestmark = pytest.mark.ros

USAR = str(resolve('usar').parent)


@pytest.fixture(scope='module')
def context() -> Iterator[rclpy.Context]:
    with free_domain() as free:
        os.environ['ROS_DOMAIN_ID'] = str(free)
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        with own_context() as ctx:
            yield ctx


@pytest.fixture
def make(context: rclpy.Context) -> Iterator:
    nodes = []

    def factory(cls: type, **overrides: object):
        node = cls(context=context, parameter_overrides=[
            Parameter(k, value=v) for k, v in {'scenario': USAR, **overrides}.items()])
        nodes.append(node)
        return node

    yield factory
    for node in nodes:
        node.destroy_node()


def refused(node: object, name: str, value: object) -> str:
    """Set one parameter, expect a refusal; return its reason. The old value must stay."""
    old = node.get_parameter(name).value
    [result] = node.set_parameters([Parameter(name, value=value)])
    assert not result.successful, f'{name} = {value!r} was accepted'
    assert result.reason
    assert node.get_parameter(name).value == old
    return result.reason


def accepted(node: object, name: str, value: object) -> None:
    [result] = node.set_parameters([Parameter(name, value=value)])
    assert result.successful, result.reason
    assert node.get_parameter(name).value == value


def test_belief_node(make) -> None:
    node = make(BeliefNode)
    assert 'no scenario file or bundled scenario' in refused(node, 'scenario', '/no/such/place')
    assert refused(node, 'scenario', 3)  # wrong type
    accepted(node, 'agent', 'commander')
    assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS
    assert node.trigger_activate() == TransitionCallbackReturn.SUCCESS
    assert 'while active' in refused(node, 'agent', 'someone')


def test_belief_node_bad_scenario_fails_configure(make) -> None:
    node = make(BeliefNode, scenario='/no/such/scenario')
    assert node.trigger_configure() == TransitionCallbackReturn.FAILURE
    node = make(BeliefNode, agent='nobody')
    assert node.trigger_configure() == TransitionCallbackReturn.FAILURE


def test_recognition_node(make) -> None:
    from cohab_recognition.recognition_node import RecognitionNode

    node = make(RecognitionNode)
    assert refused(node, 'beta', -2.0)
    assert refused(node, 'beta', 'high')
    assert 'exact' in refused(node, 'method', 'slow')
    assert refused(node, 'likelihood', 'vibes')
    assert refused(node, 'max_plans_per_goal', -1)
    assert "scenario's" in refused(node, 'search_seconds', 0.001)
    assert "scenario's" in refused(node, 'plausibility', -0.5)
    accepted(node, 'beta', 2.5)
    accepted(node, 'beta', 0.0)  # not given: the scenario's, else 1.0
    accepted(node, 'method', 'fast')
    accepted(node, 'method', 'landmarks')
    assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS
    assert 'configured' in refused(node, 'scenario', USAR)
    accepted(node, 'beta', 1.0)  # re-runs the latest beliefs, if any


def test_planner_node(make) -> None:
    from cohab_planner.planner_node import PlannerNode

    node = make(PlannerNode)
    assert refused(node, 'horizon', 500)
    assert refused(node, 'horizon', -1)
    assert refused(node, 'horizon', 'long')
    assert 'compromise' in refused(node, 'behaviour', 'greed')
    assert refused(node, 'encoding', 'magic')
    assert '>= 0' in refused(node, 'k2', -0.5)
    assert refused(node, 'k1', float('nan'))
    assert '[0, 1]' in refused(node, 'epsilon', 2.0)
    assert refused(node, 'workers', 0)
    assert refused(node, 'time_limit', 0.0)
    assert refused(node, 'negotiation_refused', 'yes')
    accepted(node, 'horizon', 16)
    accepted(node, 'behaviour', 'negotiation')
    accepted(node, 'k4', 2.0)
    accepted(node, 'k4', -1.0)
    accepted(node, 'negotiation_refused', True)
    assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS


def test_planner_node_takes_the_plan_clis_time_limit_range(make, capsys) -> None:
    """One range, [MIN_TIME_LIMIT, MAX_TIME_LIMIT] of ``solve``, for the node and ``plan``."""
    from cohab_planner.cli import main
    from cohab_planner.planner_node import PlannerNode
    from cohab_planner.solve import MAX_TIME_LIMIT, MIN_TIME_LIMIT

    node = make(PlannerNode)
    [limits] = node.describe_parameter('time_limit').floating_point_range
    assert (limits.from_value, limits.to_value) == (MIN_TIME_LIMIT, MAX_TIME_LIMIT)
    accepted(node, 'time_limit', 3600.0)  # the node refused more than 600 s
    assert refused(node, 'time_limit', MAX_TIME_LIMIT * 2)
    for outside in (MIN_TIME_LIMIT / 2, MAX_TIME_LIMIT * 2):  # plan took (0, 86400]
        assert main([USAR, '--time-limit', str(outside)]) == 2
        assert (f'must be in [{MIN_TIME_LIMIT:g}, {MAX_TIME_LIMIT:g}] seconds'
                in capsys.readouterr().err)


def test_planner_node_bad_scenario_fails_configure(make, tmp_path: Path) -> None:
    from cohab_planner.planner_node import PlannerNode

    bad = tmp_path / 'scenario.yaml'
    bad.write_text('name: broken\nhumans: []\n')
    node = make(PlannerNode, scenario=str(bad))
    assert node.trigger_configure() == TransitionCallbackReturn.FAILURE


def test_recognition_settings_not_given_are_the_scenarios(make, tmp_path) -> None:
    """A setting left at its "not given" default takes the scenario's parameters.<name>."""
    import shutil

    from cohab_recognition.recognition_node import RecognitionNode

    folder = shutil.copytree(USAR, tmp_path / 'usar')
    scenario = folder / 'scenario.yaml'
    text = scenario.read_text()
    assert '  method: exact\n' in text
    scenario.write_text(text.replace('  method: exact\n', '  method: landmarks\n'))
    node = make(RecognitionNode, scenario=str(scenario))
    assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS
    assert node._settings().method == 'landmarks'
    accepted(node, 'method', 'fast')  # given: it wins
    assert node._settings().method == 'fast'
