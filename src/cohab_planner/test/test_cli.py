"""The ``plan`` executable: listings, JSON, profiles files, errors."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from cohab_belief.profile import ProfileKind, ResourceProfile, make_set
from cohab_belief.task import Fact
from cohab_planner.cli import main
from cohab_planner.profiles_io import read_profiles, write_profiles

DATA = Path(__file__).parent / 'data' / 'commander_profiles.yaml'
SCENARIO = str(Path(__file__).resolve().parents[2] / 'cohab_bringup' / 'scenarios' / 'usar')

COMPROMISE_12 = ['01 MOVE_ROBOT_ROOM1_HALL1', '02 MOVE_ROBOT_HALL1_HALL2',
                 '03 MOVE_ROBOT_HALL2_HALL3', '04 MOVE_ROBOT_HALL3_HALL4',
                 '05 MOVE_REVERSE_ROBOT_HALL4_ROOM4', '06 MOVE_REVERSE_ROBOT_ROOM4_ROOM3',
                 '07 PICK_UP_MEDKIT_ROBOT_MK2_ROOM3', '08 MOVE_ROBOT_ROOM3_ROOM4',
                 '09 MOVE_ROBOT_ROOM4_HALL4', '10 MOVE_REVERSE_ROBOT_HALL4_HALL3',
                 '11 CONDUCT_TRIAGE_ROBOT_HALL3', '12 DROP_OFF_ROBOT_MK2_HALL3']
OPPORTUNISM_TAIL = ['14 PICK_UP_MEDKIT_ROBOT_MK1_ROOM1', '15 MOVE_ROBOT_ROOM1_HALL1',
                    '16 MOVE_ROBOT_HALL1_HALL2', '17 MOVE_ROBOT_HALL2_HALL3',
                    '18 CONDUCT_TRIAGE_ROBOT_HALL3', '19 DROP_OFF_ROBOT_MK1_HALL3',
                    '20 NOOP']
NEGOTIATION_12 = ['01 MOVE_ROBOT_ROOM1_HALL1', '02 MOVE_ROBOT_HALL1_HALL2',
                  '03 MOVE_REVERSE_ROBOT_HALL2_ROOM2', '04 PICK_UP_MEDKIT_ROBOT_MK1_ROOM2',
                  '05 MOVE_ROBOT_ROOM2_HALL2', '06 MOVE_ROBOT_HALL2_HALL3',
                  '07 CONDUCT_TRIAGE_ROBOT_HALL3', '08 MOVE_REVERSE_ROBOT_HALL3_HALL2',
                  '09 MOVE_REVERSE_ROBOT_HALL2_ROOM2', '10 DROP_OFF_ROBOT_MK1_ROOM2',
                  '11 NOOP', '12 NOOP']
SENTENCE = 'Can you please not use mk1 from step 7 to 9?'


@pytest.fixture
def profiles_file(tmp_path):
    """Write the commander's predicted plan, built here, with profiles_io."""
    usage, fluent, steps = ProfileKind.USAGE, ProfileKind.FLUENT, range(14)
    profiles = make_set(0, [
        ResourceProfile('mk1', usage, [float(7 <= t <= 12) for t in steps], None, 'commander'),
        ResourceProfile('mk1', fluent, [float(t <= 6) for t in steps],
                        Fact('at', ('mk1', 'room2')), 'commander'),
        ResourceProfile('mk1', fluent, [float(t >= 13) for t in steps],
                        Fact('at', ('mk1', 'room1')), 'commander'),
        ResourceProfile('mk2', fluent, [1.0] * 14, Fact('at', ('mk2', 'room3')), 'commander'),
    ])
    path = tmp_path / 'profiles.yaml'
    write_profiles(path, profiles)
    assert read_profiles(path) == profiles
    return str(path)


def run(capsys, *argv: str) -> tuple[int, list[str], str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out.splitlines(), err


@pytest.mark.parametrize('encoding', ['factored', 'auto'])
def test_three_listings(capsys, profiles_file, encoding):
    code, out, _ = run(capsys, SCENARIO, '--profiles', profiles_file, '--encoding', encoding)
    assert code == 0
    assert out[:12] == COMPROMISE_12
    assert out[12:] [:1] == ['cost: 12']
    assert out[13] == 'objective: 11.9 (cost 12, conflict 0, demand 1, deviation 0)'
    assert out[14] == 'status: OPTIMAL'
    assert out[15].startswith('time: ')
    assert len(out) == 16  # no request line

    code, out, _ = run(capsys, SCENARIO, '--profiles', profiles_file, '--encoding', encoding,
                       '--behaviour', 'opportunism')
    assert out[:20] == [f'{t:02d} NOOP' for t in range(1, 14)] + OPPORTUNISM_TAIL

    code, out, _ = run(capsys, SCENARIO, '--profiles', profiles_file, '--encoding', encoding,
                       '--behaviour', 'negotiation')
    assert out[:12] == NEGOTIATION_12
    assert out[-1] == f'request: {SENTENCE}'


def test_json(capsys, profiles_file):
    code, out, _ = run(capsys, SCENARIO, '--profiles', profiles_file, '--json',
                       '--behaviour', 'negotiation', '--encoding', 'factored')
    assert code == 0 and len(out) == 1
    data = json.loads(out[0])
    assert [s['name'] for s in data['steps']] == [line[3:] for line in NEGOTIATION_12]
    assert [s['index'] for s in data['steps']] == list(range(1, 13))
    assert (data['cost'], data['status'], data['request']) == (10.0, 'OPTIMAL', SENTENCE)
    assert data['seconds'] > 0


def test_weights_and_horizon_flags(capsys, profiles_file):
    # Cheap conflicts: mk1 from room2 (8 steps, holds it at step 7) beats mk2.
    code, out, _ = run(capsys, SCENARIO, '--profiles', profiles_file, '--k2', '0.01',
                       '--horizon', '8', '--json')
    data = json.loads(out[0])
    assert data['cost'] == 8.0 and len(data['steps']) == 8 and data['request'] is None


def test_infeasible_horizon_is_a_result(capsys, profiles_file):
    code, out, _ = run(capsys, SCENARIO, '--profiles', profiles_file, '--horizon', '5')
    assert code == 1
    assert out[0].startswith('status: INFEASIBLE (') and 'T = 5' in out[0]


@pytest.mark.parametrize('argv, message', [
    (['/no/such/scenario'], 'no scenario file'),
    ([SCENARIO, '--horizon', '0'], 'horizon T = 0'),
    ([SCENARIO, '--profiles', '/no/such.yaml'], 'cannot read profiles'),
    ([SCENARIO, '--k1', '-1'], 'weight k1'),
    ([SCENARIO, '--epsilon', '2'], 'epsilon'),
    ([SCENARIO, '--workers', '0'], 'workers'),
])
def test_errors_are_one_line(capsys, argv, message):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == []
    assert err.count('\n') == 1 and err.startswith('plan: error: ') and message in err


def test_bad_profiles_file(capsys, tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('profiles:\n  - {resource: mk1, kind: usage, values: [0, .nan]}\n')
    code, _, err = run(capsys, SCENARIO, '--profiles', str(bad))
    assert code == 2 and f'{bad}: profiles[0]' in err
    bad.write_text('profiles:\n  - {resource: mk7, kind: usage, values: [0, 1]}\n')
    code, _, err = run(capsys, SCENARIO, '--profiles', str(bad))
    assert code == 2 and "'mk7', which is not a declared resource" in err


def test_no_traceback_from_the_executable(tmp_path):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    proc = subprocess.run([sys.executable, '-m', 'cohab_planner.cli', SCENARIO, '--horizon',
                           '-2'], capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr == 'plan: error: horizon T = -2 must be an integer >= 1\n'


def test_profiles_from_recognition(capsys):
    pytest.importorskip('cohab_recognition.pipeline')
    code, out, _ = run(capsys, SCENARIO, '--behaviour', 'negotiation')
    assert code == 0
    assert out[:12] == NEGOTIATION_12
    assert out[-1] == f'request: {SENTENCE}'
    code, out, _ = run(capsys, SCENARIO)  # the scenario's own behaviour and horizon
    assert out[:12] == COMPROMISE_12


def test_fixture_file_matches(profiles_file):
    assert read_profiles(profiles_file) == read_profiles(DATA)
