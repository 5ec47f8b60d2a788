"""Scenario files and bundled-name lookup."""

from __future__ import annotations

import pytest
from cohab_core.errors import BeliefModelError
from cohab_core.scenario import load_scenario, resolve
from cohab_core.task import Fact
from cohab_testing.fixtures import USAR


def test_usar_scenario(usar_scenario):
    sc = usar_scenario
    assert sc.name == 'usar'
    assert [h.agent for h in sc.humans] == ['commander'] and sc.robot.agent == 'robot'
    assert sc.resources.objects == ('mk1', 'mk2')
    assert sc.resources.influenced(Fact('at', ('mk1', 'room2'))) == 'mk1'
    assert sc.resources.influenced(Fact('at', ('robot', 'room2'))) is None
    assert sc.resources.in_use_by(Fact('has', ('commander', 'mk2')), 'commander') == 'mk2'
    assert 'horizon' not in sc.parameters  # the behaviour's preset T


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


def _usar_copy(tmp_path, layout_text: str):
    """The bundled usar scenario in tmp_path with its layout block replaced by ``layout_text``."""
    text = (USAR / 'scenario.yaml').read_text()
    assert '\nlayout:\n' in text
    for name in ('domain.pddl', 'commander.pddl', 'robot.pddl'):
        (tmp_path / name).write_text((USAR / name).read_text())
    path = tmp_path / 'scenario.yaml'
    path.write_text(text[:text.index('\nlayout:\n') + 1] + layout_text)
    return path


def test_layout_block(usar_scenario, tmp_path):
    assert usar_scenario.layout['hall1'] == (0.0, 0.0)
    assert len(usar_scenario.layout) == 13
    path = _usar_copy(tmp_path, 'layout:\n  Room1: [0, 2]\n  hall1: [1.5, -0.25]\n')
    assert load_scenario(path).layout == {'room1': (0.0, 2.0), 'hall1': (1.5, -0.25)}
    assert load_scenario(_usar_copy(tmp_path, '')).layout == {}
    assert load_scenario(_usar_copy(tmp_path, 'layout: {}\n')).layout == {}


@pytest.mark.parametrize(('block', 'fragment'), [
    ('layout: [1, 2]\n', 'layout: expected a mapping location -> [x, y]'),
    ('layout:\n  room1: [0]\n', 'layout.room1: expected [x, y], two finite numbers, got [0]'),
    ('layout:\n  room1: [0, 1, 2]\n', 'layout.room1: expected [x, y]'),
    ('layout:\n  room1: [0, x]\n', "layout.room1: expected [x, y], two finite numbers, got "
     "[0, 'x']"),
    ('layout:\n  room1: 3\n', 'layout.room1: expected [x, y]'),
    ('layout:\n  room1: [true, 0]\n', 'layout.room1: expected [x, y]'),
    ('layout:\n  room1: [.nan, 0]\n', 'layout.room1: expected [x, y]'),
    ('layout:\n  room1: [0, 0]\n  ROOM1: [1, 1]\n', "layout.ROOM1: 'room1' is given twice"),
    ('layout:\n  1: [0, 0]\n', 'layout: 1 is not a location name'),
])
def test_layout_errors_name_file_and_key(tmp_path, block, fragment):
    path = _usar_copy(tmp_path, block)
    with pytest.raises(BeliefModelError) as info:
        load_scenario(path)
    assert str(info.value).startswith(f'{path}: ')
    assert fragment in str(info.value)
