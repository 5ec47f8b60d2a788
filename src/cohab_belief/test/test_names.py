"""A scenario's agents and resources must be objects of its problems (no silent other plan)."""

from __future__ import annotations

import shutil

import pytest
from cohab_belief.belief import load_beliefs
from cohab_core.errors import BeliefModelError
from cohab_core.names import load_agent_task
from cohab_core.scenario import load_scenario, resolve


@pytest.fixture
def usar_copy(tmp_path):
    folder = tmp_path / 'usar'
    shutil.copytree(resolve('usar').parent, folder)
    return folder / 'scenario.yaml'


def _edit(path, old, new):
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))


def test_a_human_who_is_not_an_object_of_his_problem(usar_copy):
    _edit(usar_copy, 'agent: commander', 'agent: medic')  # would plan with a different human
    with pytest.raises(BeliefModelError, match=r"scenario.yaml: humans\[0\].agent: 'medic' is "
                                               r'not an object of .*commander.pddl'):
        load_beliefs(load_scenario(usar_copy))


def test_a_resource_that_does_not_exist(usar_copy):
    _edit(usar_copy, 'objects: [mk1, mk2]', 'objects: [mk1, mk9]')
    scenario = load_scenario(usar_copy)
    with pytest.raises(BeliefModelError, match=r"resources.objects: 'mk9' is not an object of "
                                               r'.*commander.pddl \(humans\[0\]\)'):
        load_beliefs(scenario)
    with pytest.raises(BeliefModelError, match=r"'mk9' is not an object of .*robot.pddl "
                                               r'\(robot\)'):
        load_agent_task(scenario, scenario.robot)


def test_the_bundled_scenarios_pass():
    for name in ('usar', 'usar2', 'usar_eval'):
        scenario = load_scenario(name)
        assert set(load_beliefs(scenario)) == {h.agent for h in scenario.humans}
        load_agent_task(scenario, scenario.robot)
