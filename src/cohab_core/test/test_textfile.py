"""Files that are not UTF-8 are one clear error naming file, line and byte (never a traceback)."""

from __future__ import annotations

import pytest
from cohab_core.errors import BeliefModelError
from cohab_core.scenario import load_scenario
from cohab_core.textfile import read_text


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
