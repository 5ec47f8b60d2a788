"""The ``eval`` command line: generate, argument bounds, one-line errors."""

from __future__ import annotations

from pathlib import Path

import cohab_eval.cli as cli
import pytest
from cohab_eval.instances import generate_set


def test_generate_writes_a_set_and_says_so(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    calls = []

    def small(out: Path, seed: int, medkits: int, per_cell: int) -> list[Path]:
        calls.append((seed, medkits, per_cell))
        return generate_set(out, seed=seed, medkits=medkits, sizes=(2,), observations=(1,),
                            per_cell=2)

    monkeypatch.setattr(cli, 'generate_set', small)
    out = tmp_path / 'set'
    assert cli.main(['generate', str(out), '--seed', '5', '--medkits', '3']) == 0
    assert calls == [(5, 3, 12)]
    assert cli.main(['generate', str(out), '--per-cell', '4']) == 0
    assert calls[-1] == (0, 2, 4)
    capsys.readouterr()
    assert cli.main(['generate', str(out), '--seed', '5', '--medkits', '3']) == 0
    assert capsys.readouterr().out == f'wrote 2 instances to {out} (robot: {out}/robot)\n'


@pytest.mark.parametrize('value', ['0', '9', 'two'])
def test_a_bad_medkit_count_exits_2(tmp_path: Path, value: str,
                                    capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        cli.main(['generate', str(tmp_path / 'set'), '--medkits', value])
    assert exit_info.value.code == 2
    assert 'argument --medkits' in capsys.readouterr().err
    assert not (tmp_path / 'set').exists()


@pytest.mark.parametrize('value', ['0', '65'])
def test_jobs_are_bounded(tmp_path: Path, value: str) -> None:
    with pytest.raises(SystemExit) as exit_info:
        cli.main(['run', str(tmp_path), '--out', str(tmp_path / 'r'), '--jobs', value])
    assert exit_info.value.code == 2


def test_jobs_default_to_the_cpus() -> None:
    args = cli.parser().parse_args(['run', 'x', '--out', 'y'])
    assert 1 <= args.jobs <= 64 and args.protocol == 'live' and args.robot is None


def test_a_foreign_out_dir_is_one_line_on_stderr(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / 'notes.txt').write_text('mine\n')
    assert cli.main(['generate', str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith('eval: error: ') and err.count('\n') == 1
    assert 'not empty and not an instance set' in err


def test_run_calls_the_runner_with_keywords(tmp_path: Path,
                                            monkeypatch: pytest.MonkeyPatch) -> None:
    import sys
    import types

    seen = {}
    runner = types.ModuleType('cohab_eval.runner')

    def run_eval(**kwargs: object) -> int:
        seen.update(kwargs)
        return 1

    runner.run_eval = run_eval
    monkeypatch.setitem(sys.modules, 'cohab_eval.runner', runner)
    assert cli.main(['run', str(tmp_path), '--out', str(tmp_path / 'r'), '--protocol', 'live',
                     '--quick', '--jobs', '3', '--seed', '7']) == 1
    assert seen == {'instances': tmp_path, 'out': tmp_path / 'r', 'protocols': ('live',),
                    'robot': cli.robot_dir(tmp_path), 'quick': True, 'jobs': 3, 'seed': 7,
                    'posterior': 'pipss', 'human': None, 'force': False, 'authors': None,
                    'method': None}
    assert cli.main(['run', str(tmp_path), '--out', str(tmp_path / 'r'), '--protocol', 'paper',
                     '--posterior', 'exact', '--human', 'bob', '--force', '--authors',
                     str(tmp_path / 'a.csv'), '--method', 'landmarks']) == 1
    assert (seen['posterior'], seen['human'], seen['force'], seen['authors'],
            seen['method']) == ('exact', 'bob', True, tmp_path / 'a.csv', 'landmarks')


def test_a_posterior_without_the_paper_protocol_is_refused(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(['run', str(tmp_path), '--out', str(tmp_path / 'r'), '--protocol', 'live',
                     '--posterior', 'exact']) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and "--posterior is the paper protocol's" in err
