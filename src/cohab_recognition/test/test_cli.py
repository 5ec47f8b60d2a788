"""The ``recognize`` CLI: JSON shape, text report, bad input with file:line and exit 2."""

from __future__ import annotations

import json
import math
import os
import shutil
import struct
import subprocess
import sys

import pytest
from cohab_recognition.cli import main

INSTANCE = 'p05_psi6_obs5'


@pytest.fixture
def inst(gr_dir, tmp_path):
    """A writable copy of a shipped instance."""
    return shutil.copytree(gr_dir / INSTANCE, tmp_path / INSTANCE)


def test_json_shape(inst, capsys):
    """One object: goals ranked (goal, posterior), real_goal_rank int, profiles, seconds."""
    assert main([str(inst), '--json']) == 0
    data = json.loads(capsys.readouterr().out)
    assert {'goals', 'real_goal_rank', 'profiles', 'seconds'} <= set(data)
    assert len(data['goals']) == 6
    assert all({'goal', 'posterior'} <= set(g) for g in data['goals'])
    posts = [g['posterior'] for g in data['goals']]
    assert posts == sorted(posts, reverse=True) and math.fsum(posts) == pytest.approx(1.0)
    assert isinstance(data['real_goal_rank'], int) and 1 <= data['real_goal_rank'] <= 6
    assert data['profiles']['origin_step'] == 5
    kinds = {(p['resource'], p['kind']) for p in data['profiles']['profiles']}
    assert ('mk1', 'usage') in kinds and ('mk2', 'fluent') in kinds
    assert data['seconds'] > 0


def test_json_without_real_goal_or_resources(inst, capsys):
    """No real_hyp.dat -> null rank; no resources.yaml -> no profiles."""
    (inst / 'real_hyp.dat').unlink()
    (inst / 'resources.yaml').unlink()
    assert main([str(inst), '--json', '--method', 'fast', '--beta', '2']) == 0
    data = json.loads(capsys.readouterr().out)
    assert data['real_goal_rank'] is None and data['profiles']['profiles'] == []
    assert data['method'] == 'fast' and data['beta'] == 2.0


def test_text_report(inst, capsys):
    """Ranked posterior, predicted plans, profiles and the real goal's rank."""
    assert main([str(inst)]) == 0
    out = capsys.readouterr().out
    assert 'rank  posterior' in out and 'predicted plans' in out and 'profiles' in out
    assert 'real goal (conducted_triage' in out and 'rank ' in out


def test_plot_writes_a_png_1600_wide(inst, tmp_path, capsys):
    """--plot: the posterior and profiles as a PNG 1600 px wide; the text report as before."""
    png = tmp_path / 'recognition.png'
    assert main([str(inst), '--plot', str(png)]) == 0
    assert 'rank  posterior' in capsys.readouterr().out
    head = png.read_bytes()[:24]
    assert head[:8] == b'\x89PNG\r\n\x1a\n' and head[12:16] == b'IHDR'
    width, height = struct.unpack('>II', head[16:24])
    assert width == 1600 and height > 0


def test_plot_into_a_missing_folder_is_one_line_and_exit_2(inst, tmp_path, capsys):
    png = tmp_path / 'no_such_folder' / 'recognition.png'
    assert main([str(inst), '--json', '--plot', str(png)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ''
    assert captured.err == (f'recognize: --plot {png}: no such folder: '
                            f'{tmp_path / "no_such_folder"}\n')
    assert not png.parent.exists()


def run_error(inst, capsys) -> str:
    """Run, expect exit code 2, return stderr."""
    assert main([str(inst)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ''
    return captured.err


def test_unknown_action_in_obs(inst, capsys):
    """obs.dat:2: unknown action 'fly' ..."""
    lines = (inst / 'obs.dat').read_text().splitlines()
    lines[1] = '(fly commander room7 hall5)'
    (inst / 'obs.dat').write_text('\n'.join(lines) + '\n')
    err = run_error(inst, capsys)
    assert f'{inst / "obs.dat"}:2: unknown action \'fly\'' in err
    assert 'Traceback' not in err


def test_hypothesis_with_unknown_predicate(inst, capsys):
    """hyps.dat:3: unknown predicate 'triaged'."""
    lines = (inst / 'hyps.dat').read_text().splitlines()
    lines[2] = '(triaged commander room1)'
    (inst / 'hyps.dat').write_text('\n'.join(lines) + '\n')
    err = run_error(inst, capsys)
    assert f'{inst / "hyps.dat"}:3:' in err and "unknown predicate 'triaged'" in err


def test_empty_hypothesis_set(inst, capsys):
    """An empty hyps.dat is an empty Ψ."""
    (inst / 'hyps.dat').write_text('\n')
    err = run_error(inst, capsys)
    assert f'{inst / "hyps.dat"}: no hypotheses (empty Ψ)' in err


def test_bad_template_and_objects(inst, capsys):
    """A template without the placeholder; an unknown object in obs.dat."""
    (inst / 'obs.dat').write_text('(move commander room7 room9)\n')
    assert "obs.dat:1: unknown object 'room9'" in run_error(inst, capsys)
    text = (inst / 'template.pddl').read_text().replace('<HYPOTHESIS>', '')
    (inst / 'template.pddl').write_text(text)
    assert 'template.pddl: no <HYPOTHESIS> placeholder' in run_error(inst, capsys)


def test_console_exit_code_and_no_traceback(inst):
    """As a process: exit code 2 and a one-line message."""
    (inst / 'hyps.dat').write_text('')
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    proc = subprocess.run([sys.executable, '-m', 'cohab_recognition.cli', str(inst)],
                          capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.startswith('recognize: ') and 'Traceback' not in proc.stderr


def test_landmarks_method_report(inst, capsys):
    """--method landmarks: the two heuristics in place of the costs; JSON adds them."""
    assert main([str(inst), '--method', 'landmarks']) == 0
    out = capsys.readouterr().out
    assert 'method landmarks' in out and 'h_uniq    h_gc' in out
    assert main([str(inst), '--method', 'landmarks', '--json']) == 0
    data = json.loads(capsys.readouterr().out)
    assert data['method'] == 'landmarks'
    assert all(0 <= g['completion'] <= 1 and g['cost_plus'] is None for g in data['goals'])


def test_time_limit_covers_the_searches(inst, capsys, monkeypatch):
    """--time-limit: every search gets at most what is left of the command's limit."""
    from cohab_recognition import costs

    seen = []
    real = costs.plan_search

    def spy(*args, **kwargs):
        seen.append(kwargs['limits'].max_seconds)
        return real(*args, **kwargs)

    monkeypatch.setattr(costs, 'plan_search', spy)
    assert main([str(inst), '--time-limit', '5', '--json']) == 0
    assert seen and max(seen) <= 5
    capsys.readouterr()
    for bad in ('0', '-1', '1e9', 'nan'):
        with pytest.raises(SystemExit):
            main([str(inst), '--time-limit', bad])
        assert '--time-limit' in capsys.readouterr().err


def test_past_the_time_limit_goals_are_unknown(inst, capsys, monkeypatch):
    """A limit spent before recognition starts: no search runs, every goal is unknown."""
    from cohab_recognition import cli

    clock = iter([0.0] + [1e6] * 10_000)
    monkeypatch.setattr(cli.time, 'monotonic', lambda: next(clock))
    assert main([str(inst), '--time-limit', '1', '--json']) == 0
    data = json.loads(capsys.readouterr().out)
    assert data['unknown_goals'] == 6


def test_observations_past_the_exact_method_bound(inst, capsys, monkeypatch):
    """More observations than MAX_EXACT_OBSERVATIONS: the landmarks posterior, said once."""
    from cohab_recognition import pipeline

    monkeypatch.setattr(pipeline, 'MAX_EXACT_OBSERVATIONS', 3)
    assert main([str(inst), '--json']) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)['method'] == 'landmarks'
    assert 'more than the exact method takes (3)' in captured.err


def test_obs_dat_is_bounded(inst, capsys, monkeypatch):
    from cohab_recognition import benchmark

    monkeypatch.setattr(benchmark, 'MAX_OBSERVATIONS', 4)
    assert main([str(inst)]) == 2
    err = capsys.readouterr().err
    assert err == (f'recognize: {inst / "obs.dat"}:5: more than 4 observations (the most '
                   'obs.dat may hold)\n')
