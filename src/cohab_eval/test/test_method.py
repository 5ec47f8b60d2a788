"""``eval run --method``: the live protocols' recognition method, the paper's unchanged."""

from __future__ import annotations

import pytest
from cohab_eval.cli import parser
from cohab_eval.protocol import robot_side, settings_for


def test_method_overrides_the_live_protocols_only():
    side = robot_side('usar_eval', 'landmarks')
    assert settings_for('live', side).method == 'landmarks'
    assert settings_for('closed', side).method == 'landmarks'
    assert settings_for('paper', side).method == 'fast'
    assert settings_for('live', robot_side('usar_eval')).method == 'fast'  # the scenario's


def test_method_is_one_of_the_recognizer_methods(capsys):
    args = parser().parse_args(['run', 'set', '--out', 'o', '--method', 'landmarks'])
    assert args.method == 'landmarks'
    with pytest.raises(SystemExit):
        parser().parse_args(['run', 'set', '--out', 'o', '--method', 'slow'])
    assert "invalid choice: 'slow'" in capsys.readouterr().err
