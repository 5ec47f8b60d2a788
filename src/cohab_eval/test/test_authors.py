"""The authors' results file, the agreement of our rows with it, and figure 4 beside theirs.

The rows here are written for the test (made-up numbers in the authors' format).
"""

from __future__ import annotations

from pathlib import Path

import pytest
from cohab_core.errors import EvaluationError
from cohab_eval.authors import (
    agreement,
    agreement_lines,
    read_authors,
    reference_times,
    time_lines,
    time_ratios,
)
from cohab_eval.report import write_report

HEADER = 'instance,T,time_s,cost,conflict,success\n'


def authors_file(tmp_path: Path, body: str, header: str = HEADER) -> Path:
    path = tmp_path / 'authors.csv'
    path.write_text(header + body)
    return path


def ours(instance: str, horizon: int, c: float, u: float | None, s: float,
         solve_s: float = 0.01, status: str = 'OPTIMAL', protocol: str = 'paper') -> dict:
    return {'instance': instance, 'protocol': protocol, 'config': f'r0.5_T{horizon}',
            'T': horizon, 'status': status, 'C': c, 'U': u, 'S': s, 'solve_s': solve_s}


@pytest.mark.parametrize(('body', 'message'), [
    ('a,10,0.5,9,0.1\n', 'authors.csv:2: success: missing'),
    ('a,ten,0.5,9,0.1,1.0\n', "authors.csv:2: T: expected a number, got 'ten'"),
    ('a,10,0.5,9,-0.1,1.0\n', 'authors.csv:2: conflict: expected a finite number >= 0'),
    ('a,10.5,0.5,9,0.1,1.0\n', 'authors.csv:2: T: expected an integer in 1..10000'),
    (',10,0.5,9,0.1,1.0\n', 'authors.csv:2: instance: empty'),
    ('', 'authors.csv: no result rows'),
])
def test_a_bad_authors_file_is_one_line_naming_the_row(tmp_path: Path, body: str,
                                                       message: str) -> None:
    with pytest.raises(EvaluationError) as err:
        read_authors(authors_file(tmp_path, body))
    assert message in str(err.value) and str(err.value).count("\n") == 0


def test_missing_columns_are_named(tmp_path: Path) -> None:
    with pytest.raises(EvaluationError, match=':1: expected the columns .*missing success'):
        read_authors(authors_file(tmp_path, 'a,10,0.5,9,0.1\n',
                                  'instance,T,time_s,cost,conflict\n'))


def test_agreement_counts_rows_per_t(tmp_path: Path) -> None:
    authors = read_authors(authors_file(tmp_path, (
        'a,10,0.5,9.0,0.4,1.0\nb,10,0.7,9.0,0.0,1.0\nc,10,0.2,9.0,0.2,1.0\n'
        'a,13,1.5,5.0,0.1,0.5\n')))
    rows = [ours('a', 10, 9.0, 0.405, 1.0), ours('b', 10, 9.0, None, 0.98),
            ours('c', 10, 8.0, 0.2, 1.0, status='INFEASIBLE'),
            ours('a', 13, 5.0, 0.1, 0.5), ours('d', 13, 5.0, 0.1, 0.5),
            ours('a', 10, 1.0, 1.0, 1.0, protocol='live')]
    t10, t13 = agreement(rows, authors)
    assert (t10.T, t10.matched, t10.theirs_missing, t10.ours_missing) == (10, 3, 0, 0)
    # U undefined counts as 0 (their code); an unsolved row agrees with nothing
    assert t10.agree == {'C': 2, 'U': 2, 'S': 1}
    assert t10.mean_ours['C'] == 9.0 and t10.mean_theirs['C'] == 9.0
    assert (t13.matched, t13.ours_missing, t13.agree['S']) == (1, 1, 1)
    lines = agreement_lines([t10, t13])
    assert lines[0] == 'T = 10: 3 rows matched (0 of theirs missing here, 0 of ours not in theirs)'
    assert lines[1].startswith('  C: equal 2/3 (66.7 %); mean ours 9.0000, theirs 9.0000')


def test_solve_times_are_compared_by_their_medians(tmp_path: Path) -> None:
    authors = read_authors(authors_file(tmp_path, (
        'a,10,0.5,9,0,1\nb,10,1.5,9,0,1\nc,10,9.0,9,0,1\n'), HEADER))
    rows = [ours('a', 10, 9, 0, 1, solve_s=0.01), ours('b', 10, 9, 0, 1, solve_s=0.03),
            ours('c', 10, 9, 0, 1, solve_s=5.0, status='INFEASIBLE')]
    assert time_ratios(rows, authors) == [(10, 2, 3, 0.02, 1.5)]
    text = '\n'.join(time_lines(rows, authors))
    assert '| 10 | 2 | 3 | 20.0 | 1500.0 | 0.0133 |' in text
    assert reference_times(authors, 'horizon', 10) == {10.0: [0.5, 1.5, 9.0]}
    assert reference_times(authors, 'medkits', 10) == {2.0: [0.5, 1.5, 9.0]}


def test_the_report_puts_their_times_beside_ours(tmp_path: Path) -> None:
    authors = read_authors(authors_file(tmp_path, 'a,10,0.5,9,0,1\na,13,0.8,5,0,0.5\n'))
    rows = [dict(ours('a', 10, 9.0, 0.0, 1.0), psi=2, obs=1, k1=10.0, k2=100.0, k3=20.0)]
    timing = [{'curve': 'horizon', 'protocol': 'paper', 'instance': 'a', 'T': T, 'medkits': 2,
               'status': 'OPTIMAL', 'solve_s': 0.01 * T} for T in (10, 15)]
    write_report(tmp_path / 'res', rows, timing, authors=authors)
    md = (tmp_path / 'res' / 'tables.md').read_text()
    assert "## Solve time against the authors'" in md
    assert '| 10 | 1 | 1 | 10.0 | 500.0 | 0.02 |' in md
    assert (tmp_path / 'res' / 'fig4a_horizon.png').stat().st_size > 0
    write_report(tmp_path / 'plain', rows, timing)
    assert "against the authors'" not in (tmp_path / 'plain' / 'tables.md').read_text()
