"""Bad files are one clear error line: not UTF-8 (file, line, byte), bad YAML, impossible paths."""

from __future__ import annotations

import pytest
from cohab_core.errors import BeliefModelError
from cohab_core.scenario import load_scenario
from cohab_core.sexpr import MAX_DEPTH, parse
from cohab_core.textfile import MAX_YAML_DEPTH, NAME_MAX, check_path, parse_yaml, read_text


def test_utf8_text_is_read(tmp_path):
    path = tmp_path / 'a.txt'
    path.write_text('Ψ = {room1}\n', encoding='utf-8')
    assert read_text(path) == 'Ψ = {room1}\n'


def test_not_utf8_names_file_line_and_byte(tmp_path):
    path = tmp_path / 'a.txt'
    path.write_bytes(b'one\ntwo \xff three\n')
    with pytest.raises(BeliefModelError) as err:
        read_text(path)
    assert str(err.value) == f'{path}:2: not UTF-8 text: byte 0xff at column 5'


def test_a_scenario_that_is_not_utf8(tmp_path):
    path = tmp_path / 'scenario.yaml'
    path.write_bytes(b'name: x\n# \xfe\xff\n')
    with pytest.raises(BeliefModelError, match=r'scenario.yaml:2: not UTF-8 text: byte 0xfe'):
        load_scenario(path)


@pytest.mark.parametrize(('text', 'line', 'what'), [
    ('a: 1\nb: [\x0b]\n', 2, 'unacceptable character #x000b'),
    ('a: 1\n\tb: 2\n', 2, "found character '\\t' that cannot start any token"),
    ('a: 1\nb: *c\n', 2, "found undefined alias 'c'"),
    ('a:\n  b: !!int x\n', 2, 'tag:yaml.org,2002:int: invalid literal'),
    ('a: ' + '9' * 5000 + '\n', 1, 'Exceeds the limit (4300 digits)'),
    ('a: !!python/object/apply:os.system ["true"]\n', 1, 'could not determine a constructor'),
    ('\n' + '[' * (MAX_YAML_DEPTH + 1) + ']' * (MAX_YAML_DEPTH + 1), 2,
     f'collections nested deeper than {MAX_YAML_DEPTH} levels'),
])
def test_yaml_errors_are_one_line_with_the_line(text, line, what):
    with pytest.raises(BeliefModelError) as err:
        parse_yaml(text, 'f.yaml')
    assert str(err.value).startswith(f'f.yaml:{line}: invalid YAML: ')
    assert what in str(err.value) and '\n' not in str(err.value)


def test_yaml_nested_to_the_bound_is_read():
    depth = MAX_YAML_DEPTH - 1
    value = parse_yaml('[' * depth + ']' * depth, 'f.yaml')
    for _ in range(depth - 1):
        value = value[0]
    assert value == []


@pytest.mark.parametrize(('name', 'what'), [
    ('a\x00b', r'a\\x00b: file name contains a NUL byte'),
    ('x' * (NAME_MAX + 1), f'file name too long: a part of {NAME_MAX + 1} bytes'),
    ('/'.join(['x' * 200] * 25), r'file path too long: \d+ bytes \(at most 4095\)'),
    ('\ud800', 'cannot encode'),
])
def test_impossible_paths_are_refused(tmp_path, name, what):
    with pytest.raises(BeliefModelError, match=what) as err:
        read_text(tmp_path / name)
    assert len(str(err.value)) < 250 and '\x00' not in str(err.value)
    with pytest.raises(BeliefModelError):
        check_path(name)


def test_a_name_at_the_limit_is_only_missing(tmp_path):
    with pytest.raises(FileNotFoundError):
        read_text(check_path(tmp_path / ('x' * NAME_MAX)))


def test_pddl_lists_are_nested_at_most_max_depth():
    deep = '(a ' * MAX_DEPTH + ')' * MAX_DEPTH
    assert parse(deep, 'd.pddl')
    with pytest.raises(BeliefModelError, match=f'^d.pddl:2: lists nested deeper than {MAX_DEPTH}'):
        parse('(a ' * MAX_DEPTH + '\n(b)' + ')' * MAX_DEPTH, 'd.pddl')
