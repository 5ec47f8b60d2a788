"""Scenario files and bundled-name lookup."""

from __future__ import annotations

import pytest
from cohab_core.errors import BeliefModelError
from cohab_core.scenario import load_scenario, resolve
from cohab_core.task import Fact
from cohab_core.testing import USAR


def test_usar_scenario(usar_scenario):
    sc = usar_scenario
    assert sc.name == 'usar'
    assert [h.agent for h in sc.humans] == ['commander'] and sc.robot.agent == 'robot'
    assert sc.resources.objects == ('mk1', 'mk2')
    assert sc.resources.influenced(Fact('at', ('mk1', 'room2'))) == 'mk1'
    assert sc.resources.influenced(Fact('at', ('robot', 'room2'))) is None
    assert sc.resources.in_use_by(Fact('has', ('commander', 'mk2')), 'commander') == 'mk2'
    assert sc.parameters['horizon'] == 12


def test_bundled_name_via_search_path(monkeypatch):
    monkeypatch.setenv('COHAB_SCENARIO_PATH', str(USAR.parent))
    assert resolve('usar') == USAR / 'scenario.yaml'


def test_unknown_scenario(monkeypatch, tmp_path):
    monkeypatch.setenv('COHAB_SCENARIO_PATH', str(tmp_path))
    with pytest.raises(BeliefModelError, match="no scenario file or bundled scenario named 'x'"):
        load_scenario('x')


@pytest.mark.parametrize(('change', 'fragment'), [
    (('problem: commander.pddl', 'problem: nowhere.pddl'), 'humans[0].problem: file not found'),
    (('priority: 1.0', 'priority: 3'), 'humans[0].priority: expected a number in [0, 1]'),
    (('influences: ["(at {resource} ?l)"]', 'influences: ["at {resource}"]'),
     'resources.influences[0]: not a ground atom'),
    (('humans:', 'people:'), 'humans: expected a non-empty list'),
])
def test_scenario_errors_name_file_and_key(tmp_path, change, fragment):
    text = (USAR / 'scenario.yaml').read_text()
    assert change[0] in text
    for name in ('domain.pddl', 'commander.pddl', 'robot.pddl'):
        (tmp_path / name).write_text((USAR / name).read_text())
    path = tmp_path / 'scenario.yaml'
    path.write_text(text.replace(change[0], change[1]))
    with pytest.raises(BeliefModelError) as info:
        load_scenario(path)
    assert str(info.value).startswith(f'{path}: ')
    assert fragment in str(info.value)


def test_invalid_yaml_has_a_line(tmp_path):
    path = tmp_path / 'scenario.yaml'
    path.write_text('name: x\nhumans: [\n')
    with pytest.raises(BeliefModelError, match=rf'{path}:\d+: invalid YAML'):
        load_scenario(path)
