"""The ``belief`` executable."""

from __future__ import annotations

import json

from cohab_belief.cli import main
from cohab_testing.fixtures import USAR


def test_text_report(capsys):
    assert main([str(USAR), '--observe', '(move commander room8 room5)']) == 0
    out = capsys.readouterr().out
    assert out.startswith('agent commander (scenario usar)\nbelieved state (3 atoms')
    assert '  (at commander room5)\n' in out
    assert 'hypothesis goal set (13 goals, prior  goal):\n  0.0769  (conducted_triage ' \
        'commander room1) & (not (has_medkit commander))' in out
    assert 'observations: 1 accepted, 0 rejected\n  01 (move commander room8 room5)' in out


def test_json(capsys):
    assert main([str(USAR), '--json']) == 0
    data = json.loads(capsys.readouterr().out)
    (belief,) = data['beliefs']
    assert belief['agent'] == 'commander' and len(belief['hypotheses']) == 13
    assert abs(sum(h['prior'] for h in belief['hypotheses']) - 1) < 1e-9


def test_bad_observation_exit_code(capsys):
    assert main([str(USAR), '--observe', '(fly commander room8 room1)']) == 2
    assert "unknown action 'fly'" in capsys.readouterr().err
