"""One belief node per human (humans.py) and the runner's node list and overrides (no ROS)."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from cohab_bringup.graph import (
    VIZ,
    default_params_file,
    node_specs,
    overrides_yaml,
    parse_args,
    with_viz,
)
from cohab_bringup.humans import BeliefNodeSpec, belief_nodes, parse_agents, scenario_humans
from cohab_core.scenario import resolve

SCENARIOS = resolve('usar').parent.parent
HUMANS = ['commander', 'medic']


def test_every_human_gets_a_namespace_of_its_own() -> None:
    specs = belief_nodes(HUMANS)
    assert [(s.name, s.agent) for s in specs] == [('commander/belief_node', 'commander'),
                                                   ('medic/belief_node', 'medic')]
    assert specs[1].ros_args() == ['-r', '__ns:=/medic', '-r', 'belief/state:=/belief/state',
                                   '-r', 'human/observations:=/human/observations']
    assert specs[1].parameters == {'agent': 'medic'}


def test_one_human_keeps_the_root_belief_node() -> None:
    (spec,) = belief_nodes(['commander'])
    assert spec == BeliefNodeSpec('', '')
    assert spec.name == 'belief_node' and spec.ros_args() == [] and spec.parameters == {}
    (chosen,) = belief_nodes(['commander'], ['commander'])  # --agents always namespaces
    assert chosen.name == 'commander/belief_node'


def test_agents_choose_and_namespace_prefixes() -> None:
    (spec,) = belief_nodes(HUMANS, ['medic'], namespace='team/')
    assert spec.namespace == '/team/medic'
    assert dict(spec.remappings) == {'belief/state': '/team/belief/state',
                                     'human/observations': '/team/human/observations'}


def test_bad_agents_are_refused() -> None:
    with pytest.raises(ValueError, match='not a human'):
        belief_nodes(HUMANS, ['nurse'])
    with pytest.raises(ValueError, match='no agents'):
        belief_nodes(HUMANS, [])
    with pytest.raises(ValueError, match='ROS namespace'):
        belief_nodes(['commander', '2nd-medic'], ['2nd-medic'])


def test_parse_agents() -> None:
    assert parse_agents(' commander, medic ') == HUMANS
    assert parse_agents('') == []
    for bad in ('a,,b', 'a,a'):
        with pytest.raises(ValueError):
            parse_agents(bad)


def test_scenario_humans() -> None:
    assert scenario_humans(str(SCENARIOS / 'usar2')) == HUMANS
    with pytest.raises(ValueError, match='no scenario'):
        scenario_humans('no-such-scenario')


def test_runner_nodes_and_overrides(tmp_path: Path) -> None:
    args = parse_args([str(SCENARIOS / 'usar2'), '--agents', 'medic', '-p', 'horizon:=16',
                       '--params', str(default_params_file())])
    specs = node_specs(args)
    assert [s.name for s in specs] == ['medic/belief_node', 'recognition_node', 'planner_node']
    doc = yaml.safe_load(overrides_yaml(args, specs))
    assert list(doc) == ['/medic/belief_node', '/recognition_node', '/planner_node']
    assert doc['/medic/belief_node']['ros__parameters'] == {
        'scenario': str(SCENARIOS / 'usar2'), 'horizon': 16, 'agent': 'medic'}
    assert doc['/planner_node']['ros__parameters']['horizon'] == 16
    single = parse_args([str(SCENARIOS / 'usar')])
    assert [s.name for s in node_specs(single)] == ['belief_node', 'recognition_node',
                                                    'planner_node']


def test_every_runner_adds_the_viz_node_unless_told_not_to() -> None:
    args = parse_args([str(SCENARIOS / 'usar')])
    specs = with_viz(args, node_specs(args))
    assert [s.name for s in specs] == ['belief_node', 'recognition_node', 'planner_node',
                                       'viz_node']
    assert (specs[-1].package, specs[-1].executable) == ('cohab_viz', 'viz_node')
    assert with_viz(args, specs) == specs  # once
    doc = yaml.safe_load(overrides_yaml(args, specs))
    assert doc['/viz_node']['ros__parameters'] == {'scenario': str(SCENARIOS / 'usar')}
    quiet = parse_args([str(SCENARIOS / 'usar'), '--no-viz'])
    assert VIZ not in with_viz(quiet, node_specs(quiet))
