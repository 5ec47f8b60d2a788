"""``eval run --quick --protocol both``: one real run, its files and their invariants.

In the usar_eval world every action costs 1 and the robot's optimal plan ignoring the human
has 9 actions, so C counts actions: at most the plan's length (T live, T - 1 paper), and 9 for
the ``optimal`` rows and for every solved paper row at T = 10 (its T - 1 = 9 steps leave no
room for a NOOP or a detour if the goal is to hold at the end).
"""

from __future__ import annotations

import csv
import io
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

import cohab_eval.cli as cli
import pytest
from cohab_core.errors import EvaluationError
from cohab_eval.configs import CONFIGS, ROW_FIELDS
from cohab_eval.report import check_results_folder, read_csv
from cohab_eval.runner import QUICK_CELLS, QUICK_PER_CELL

FIGURES = ('fig4a_horizon.png', 'fig4b_medkits.png', 'fig5_psi.png', 'fig6_psi.png',
           'fig6_obs.png')
BOTH = ('live', 'paper')
"""The protocols of ``--protocol both``."""
STATUSES = {'OPTIMAL', 'INFEASIBLE', 'optimal-plan'}


@dataclass(frozen=True)
class Run:
    """What one ``cli.main`` call returned, printed and wrote (``folder``: --out)."""

    code: int
    out: str
    err: str
    folder: Path = Path()


def run(capsys: pytest.CaptureFixture[str], *argv: str | Path) -> Run:
    code = cli.main([str(a) for a in argv])
    captured = capsys.readouterr()
    return Run(code, captured.out, captured.err)


@pytest.fixture(scope='module')
def quick(small_set: tuple[Path, list[Path]], tmp_path_factory: pytest.TempPathFactory,
          ) -> Run:
    """One quick run of both protocols on the 30-instance set (module-scoped: about 15 s)."""
    out = tmp_path_factory.mktemp('run') / 'res'
    mp = pytest.MonkeyPatch()  # capsys is function-scoped
    stdout, stderr = io.StringIO(), io.StringIO()
    mp.setattr(sys, 'stdout', stdout)
    mp.setattr(sys, 'stderr', stderr)
    try:
        code = cli.main(['run', str(small_set[0]), '--out', str(out), '--quick',
                         '--protocol', 'both', '--jobs', '2'])
    finally:
        mp.undo()
    return Run(code, stdout.getvalue(), stderr.getvalue(), out)


@pytest.fixture(scope='module')
def rows(quick: Run) -> list[dict]:
    return read_csv(quick.folder / 'results.csv')


def horizon(row: dict) -> int:
    """The plan's length: T (live) or T - 1 (paper)."""
    return row['T'] - 1 if row['protocol'] == 'paper' else row['T']


def test_the_run_exits_0_and_says_what_it_wrote(quick: Run) -> None:
    assert quick.code == 0, quick.err
    assert quick.err == ''
    assert quick.out.startswith(f'eval: {QUICK_CELLS * QUICK_PER_CELL} instances (0 skipped)')
    assert f'wrote {quick.folder / "results.csv"}' in quick.out


def test_results_have_the_documented_columns(quick: Run, rows: list[dict]) -> None:
    with (quick.folder / 'results.csv').open(newline='') as stream:
        assert tuple(next(csv.reader(stream))) == ROW_FIELDS
    names = {c.name for c in CONFIGS}
    assert {r['protocol'] for r in rows} == set(BOTH)
    assert {r['config'] for r in rows} == names
    instances = {r['instance'] for r in rows}
    assert len(instances) == QUICK_CELLS * QUICK_PER_CELL
    assert len(rows) == len(instances) * len(BOTH) * len(CONFIGS)


def test_every_row_is_within_its_bounds(rows: list[dict]) -> None:
    for row in rows:
        where = f"{row['protocol']} {row['config']} {row['instance']}"
        assert row['status'] in STATUSES, where
        solved = row['status'] != 'INFEASIBLE'
        assert (row['status'] == 'optimal-plan') == (row['config'] == 'optimal'), where
        if not solved:
            assert [row[k] for k in ('C', 'U', 'S', 'F')] == [None] * 4, where
            continue
        assert row['C'] >= 0, where
        if row['status'] == 'OPTIMAL':
            assert row['C'] <= horizon(row), where
        for key in ('U', 'S'):
            assert row[key] is None or 0 <= row[key] <= 1, where
        assert row['F'] in (0, 1), where
        assert row['conflicts'] == 0 or row['F'] == 1, where
        assert row['robot_failed'] in (0, 1) and row['robot_goal'] in (0, 1), where


def test_the_optimal_rows_cost_9(rows: list[dict]) -> None:
    optimal = [r for r in rows if r['config'] == 'optimal']
    assert optimal and all(r['C'] == 9.0 and r['U'] is None and r['S'] is None
                           for r in optimal)


def test_the_paper_protocol_at_t10_leaves_9_actions(rows: list[dict]) -> None:
    t10 = [r for r in rows if r['protocol'] == 'paper' and r['config'] == 'r0.5_T10'
           and r['status'] == 'OPTIMAL']
    assert t10 and all(r['C'] == 9.0 for r in t10)


def test_timing_has_both_curves(quick: Run) -> None:
    timing = read_csv(quick.folder / 'timing.csv')
    assert {(r['curve'], r['protocol']) for r in timing} == {
        (c, p) for c in ('horizon', 'medkits') for p in BOTH}
    assert {r['medkits'] for r in timing if r['curve'] == 'medkits'} == set(range(2, 9))


def test_tables_and_figures_are_written(quick: Run) -> None:
    md = (quick.folder / 'tables.md').read_text()
    for protocol in BOTH:
        section = md.split(f'## Protocol `{protocol}`')[1].split('\n## ')[0]
        assert '### Table 1' in section and '### Table 2' in section
    for name in FIGURES:
        assert (quick.folder / name).stat().st_size > 0, name


def test_a_bad_instance_folder_is_reported_and_skipped(
        small_set: tuple[Path, list[Path]], tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    # Two good instances (two cells) and a broken one (its own cell): --quick keeps all three.
    out, folders = small_set
    copy = tmp_path / 'set'
    shutil.copytree(out / 'robot', copy / 'robot')
    for folder in folders[:2]:
        shutil.copytree(folder, copy / folder.name)
    shutil.copytree(folders[0], copy / 'broken')
    (copy / 'broken' / 'domain.pddl').write_text('(define (domain usar) (:predicates\n')
    got = run(capsys, 'run', copy, '--out', tmp_path / 'res', '--quick', '--protocol', 'live',
              '--jobs', '2')
    assert got.code == 0, got.err
    assert [line for line in got.err.splitlines() if 'broken' in line] != []
    assert got.err.startswith('eval: skipped broken: ')
    assert 'Traceback' not in got.err
    assert got.out.startswith('eval: 3 instances (1 skipped)')
    assert {r['instance'] for r in read_csv(tmp_path / 'res' / 'results.csv')} == {
        f.name for f in folders[:2]}
    assert 'skipped instance folders: 1 (broken)' in (tmp_path / 'res' / 'tables.md').read_text()


def test_a_missing_instances_dir_is_one_line(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    got = run(capsys, 'run', tmp_path / 'nowhere', '--out', tmp_path / 'res', '--quick')
    assert got.code == 2
    assert got.err.startswith('eval: error: ') and got.err.count('\n') == 1
    assert 'nowhere' in got.err and 'Traceback' not in got.err
    assert not (tmp_path / 'res').exists()


def test_an_unknown_protocol_exits_2(small_set: tuple[Path, list[Path]], tmp_path: Path,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        cli.main(['run', str(small_set[0]), '--out', str(tmp_path / 'res'),
                  '--protocol', 'nope'])
    assert exit_info.value.code == 2
    assert "argument --protocol: invalid choice: 'nope'" in capsys.readouterr().err


# -- nothing of a user's is overwritten, every refusal is one line (issue 24) --------------

def test_a_users_file_in_out_is_refused_and_kept(small_set: tuple[Path, list[Path]],
                                                 tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / 'res'
    out.mkdir()
    (out / 'results.csv').write_text('mine\n')
    got = run(capsys, 'run', small_set[0], '--out', out, '--quick')
    assert got.code == 2 and got.err.count('\n') == 1
    assert 'not empty and not a results folder of eval run' in got.err and '--force' in got.err
    assert (out / 'results.csv').read_text() == 'mine\n'


def test_a_previous_results_folder_or_force_is_accepted(quick: Run, tmp_path: Path) -> None:
    assert check_results_folder(quick.folder) == quick.folder
    (tmp_path / 'notes.txt').write_text('mine\n')
    assert check_results_folder(tmp_path, force=True) == tmp_path
    with pytest.raises(EvaluationError, match="'notes.txt' was not written by it"):
        check_results_folder(tmp_path)


def test_out_a_file_is_one_line_without_errno(small_set: tuple[Path, list[Path]],
                                              tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    target = tmp_path / 'file'
    target.write_text('mine\n')
    got = run(capsys, 'run', small_set[0], '--out', target, '--quick')
    assert got.code == 2 and got.err.count('\n') == 1
    assert f'{target}: --out is not a folder' in got.err and '[Errno' not in got.err
    got = run(capsys, 'run', small_set[0], '--out', target / 'res', '--quick')
    assert got.code == 2 and got.err.count('\n') == 1 and '[Errno' not in got.err
    assert f'{target}' in got.err
    assert target.read_text() == 'mine\n'


def test_generate_where_no_folder_can_be_is_one_line(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]):
    target = tmp_path / 'file'
    target.write_text('mine\n')
    got = run(capsys, 'generate', target / 'set')
    assert got.code == 2 and got.err.count('\n') == 1
    assert got.err.startswith(f'eval: error: {target}') and '[Errno' not in got.err
    assert 'not a directory' in got.err


def test_an_instance_folder_asks_for_the_folder_that_holds_it(
        small_set: tuple[Path, list[Path]], tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    folder = small_set[1][0]
    got = run(capsys, 'run', folder, '--out', tmp_path / 'res', '--quick')
    assert got.code == 2 and got.err.count('\n') == 1
    assert 'this is an instance folder: give the folder that holds it' in got.err
    assert str(small_set[0].resolve()) in got.err
