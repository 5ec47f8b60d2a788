"""The ``plan`` executable: listings, JSON, profiles files, errors."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from cohab_planner.cli import main
from cohab_planner.profiles_io import read_profiles, write_profiles

from .conftest import COMPROMISE, DATA, NEGOTIATION, OPPORTUNISM, USAR, commander_profiles

SCENARIO = str(USAR)
SENTENCE = 'Can you please not use mk1 from step 7 to 9?'


@pytest.fixture
def profiles_file(tmp_path):
    """Write the commander's predicted plan, built by hand, with profiles_io."""
    profiles = commander_profiles()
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
    assert out[:12] == COMPROMISE
    assert out[12:] [:1] == ['cost: 12']
    assert out[13] == 'objective: 11.9 (cost 12, conflict 0, demand 1, deviation 0)'
    assert out[14] == 'status: OPTIMAL'
    assert out[15].startswith('time: ')
    assert len(out) == 16  # no request line

    code, out, _ = run(capsys, SCENARIO, '--profiles', profiles_file, '--encoding', encoding,
                       '--behaviour', 'opportunism')
    assert out[:20] == OPPORTUNISM

    code, out, _ = run(capsys, SCENARIO, '--profiles', profiles_file, '--encoding', encoding,
                       '--behaviour', 'negotiation')
    assert out[:12] == NEGOTIATION
    assert out[-1] == f'request: {SENTENCE}'


def test_json(capsys, profiles_file):
    code, out, _ = run(capsys, SCENARIO, '--profiles', profiles_file, '--json',
                       '--behaviour', 'negotiation', '--encoding', 'factored')
    assert code == 0 and len(out) == 1
    data = json.loads(out[0])
    assert [s['name'] for s in data['steps']] == [line[3:] for line in NEGOTIATION]
    assert [s['index'] for s in data['steps']] == list(range(1, 13))
    assert (data['cost'], data['status'], data['request']) == (10.0, 'OPTIMAL', SENTENCE)
    assert data['seconds'] > 0


def test_weights_and_horizon_flags(capsys, profiles_file):
    # Cheap conflicts, no chance constraint: mk1 from room2 (8 steps, holds it at step 7)
    # beats mk2.
    code, out, _ = run(capsys, SCENARIO, '--profiles', profiles_file, '--k2', '0.01',
                       '--usage_limit', '0', '--horizon', '8', '--json')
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
    code, out, _ = run(capsys, SCENARIO, '--behaviour', 'negotiation')
    assert code == 0
    assert out[:12] == NEGOTIATION
    assert out[-1] == f'request: {SENTENCE}'
    code, out, _ = run(capsys, SCENARIO)  # the scenario's own behaviour and horizon
    assert out[:12] == COMPROMISE


def test_fixture_file_matches(profiles_file):
    assert read_profiles(profiles_file) == read_profiles(DATA)


@pytest.mark.parametrize('args, message', [
    (['--k2', '1e13'], 'weight k2 = 10000000000000.0 must be a number in [0, 1e+06]'),
    (['--k1', 'inf'], 'weight k1 = inf must be a number in'),
    (['--horizon', '1000000'], 'horizon T = 1000000 is above the limit 200'),
])
def test_out_of_range_numbers_are_one_line_errors(capsys, args, message):
    assert main([SCENARIO, *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith('plan: error: ') and message in err and 'Traceback' not in err


def test_a_profiles_file_that_is_not_utf8(tmp_path, capsys):
    bad = tmp_path / 'p.yaml'
    bad.write_bytes(b'profiles: []\n# caf\xe9\n')
    assert main([SCENARIO, '--profiles', str(bad)]) == 2
    assert f'{bad}:2: not UTF-8 text: byte 0xe9 at column 6' in capsys.readouterr().err


@pytest.mark.parametrize('old, new, message', [
    ('  behaviour: compromise', '  behaviour: compromise\n  horizon: -5',
     'scenario.yaml: parameters.horizon: expected an integer'),
    ('  method: exact', '  method: wrong', 'scenario.yaml: parameters: unknown recognition'),
    ('  behaviour: compromise', '  behaviour: cowardly',
     "scenario.yaml: parameters.behaviour: unknown behaviour 'cowardly'"),
])
def test_scenario_parameter_errors_name_the_file(tmp_path, capsys, old, new, message):
    import shutil
    folder = tmp_path / 'usar'
    shutil.copytree(USAR.parent if USAR.is_file() else USAR, folder)
    path = folder / 'scenario.yaml'
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new))
    assert main([str(folder)]) == 2
    assert message in capsys.readouterr().err


def test_time_limit_covers_recognition_and_the_solve(capsys, monkeypatch):
    """--time-limit S bounds the whole command.

    Each prediction search and the solve get at most what is left of S, not the search's
    own ``search_seconds`` (30 s).
    """
    from cohab_planner.replanning import Replanner

    from cohab_recognition import costs, prediction

    searches, solves = [], []
    real_search, real_solve = costs.plan_search, Replanner.solve

    def search(*args, **kwargs):
        searches.append(kwargs['limits'].max_seconds)
        return real_search(*args, **kwargs)

    def solve(self, problem):
        solves.append(self.time_limit)
        return real_solve(self, problem)

    monkeypatch.setattr(costs, 'plan_search', search)
    monkeypatch.setattr(prediction, 'plan_search', search)
    monkeypatch.setattr(Replanner, 'solve', solve)
    code, out, _ = run(capsys, SCENARIO, '--time-limit', '3')
    assert code == 0 and out[:12] == COMPROMISE
    assert searches and max(searches) <= 1.5  # recognition: half of what is left
    assert len(solves) == 1 and solves[0] <= 3


def test_time_limit_is_checked_before_any_work(capsys, monkeypatch):
    from cohab_planner import cli

    monkeypatch.setattr(cli, 'load_scenario', lambda *a, **k: pytest.fail('loaded'))
    for bad in ('0', '-2', '1e9'):
        assert main([SCENARIO, '--time-limit', bad]) == 2
        assert 'must be in [0.01, 86400] seconds' in capsys.readouterr().err
