"""Report: summary means, tables in the paper's shape, CSV round trip, figures."""

from __future__ import annotations

import csv
import re
import struct

import pytest
from cohab_core.errors import CohabError
from cohab_eval.configs import CONFIGS, FIGURES, PROTOCOLS, ROW_FIELDS, TIMING_FIELDS
from cohab_eval.report import (
    DPI,
    SIZE,
    SIZE_WIDE,
    figures,
    read_csv,
    summary,
    tables_markdown,
    write_csv,
    write_report,
)

PNG = b'\x89PNG\r\n\x1a\n'
# Per configuration, C, U, S of protocol 'paper' (the paper's table values; r0.5_T16 takes
# table 1's); 'live' adds 0.03 to C and 0.01 to U.
BASE = {
    'r0.05_T16': (9.47, 0.18, 0.85),
    'r0.5_T16': (6.37, 0.17, 0.579),
    'r5_T16': (6.31, 0.17, 0.578),
    'r0.5_T10': (9.0, 0.469, 1.0),
    'r0.5_T13': (5.6, 0.044, 0.487),
    'optimal': (9.0, None, None),
}
# instance: (psi, obs, C offset, F, solve_s); offsets average 0, F averages 25 %.
INSTANCES = {
    'i0': (2, 1, -0.3, 1, 0.01),
    'i1': (2, 3, -0.1, 0, 0.02),
    'i2': (5, 3, 0.1, 0, 0.03),
    'i3': (5, 1, 0.3, 0, 0.10),
}
UNSOLVED = ('live', 'r0.5_T10', 'i3')
"""The one unsolved row, with values that would show if it were counted."""


def make_rows() -> list[dict]:
    rows = []
    for protocol in PROTOCOLS:
        for config in CONFIGS:
            c, u, s = BASE[config.name]
            if protocol == 'live':
                c, u = c + 0.03, None if u is None else u + 0.01
            for name, (psi, obs, offset, f, solve_s) in INSTANCES.items():
                status = 'optimal-plan' if config.optimal else 'OPTIMAL'
                row = {
                    'instance': name, 'psi': psi, 'obs': obs, 'protocol': protocol,
                    'config': config.name, 'T': config.T, 'k1': 10.0, 'k2': 100.0,
                    'k3': config.k3, 'status': status, 'C': c + offset, 'U': u, 'S': s,
                    'F': f, 'conflicts': f, 'robot_failed': 0, 'robot_goal': 1,
                    'solve_s': solve_s, 'recognition_s': 0.005, 'real_rank': 1,
                    'real_posterior': 0.5, 'goal_step': None, 'best_C': None,
                    'best_goal_step': None, 'regret_steps': None, 'regret_cost': None,
                }
                if protocol == 'closed' and not config.optimal:
                    steps = 2 if offset > 0 else 0
                    row.update(goal_step=9 + steps, best_C=c, best_goal_step=9,
                               regret_steps=steps, regret_cost=offset)
                if (protocol, config.name, name) == UNSOLVED:
                    row.update(status='INFEASIBLE', C=1000.0, U=1.0, S=0.0, F=1, solve_s=9.0)
                rows.append(row)
    return rows


def make_timing(curves: tuple[str, ...] = ('horizon', 'medkits')) -> list[dict]:
    rows = []
    for protocol in PROTOCOLS:
        for curve in curves:
            xs = (5, 10, 15) if curve == 'horizon' else (2, 3, 4)
            for x in xs:
                for instance, factor in (('a', 1.0), ('b', 2.0)):
                    rows.append({
                        'curve': curve, 'protocol': protocol, 'instance': instance,
                        'T': x if curve == 'horizon' else 10,
                        'medkits': 2 if curve == 'horizon' else x,
                        'status': 'OPTIMAL', 'solve_s': 0.001 * x * factor,
                    })
    return rows


def as_strings(rows: list[dict]) -> list[dict]:
    """Rows as csv.DictReader gives them back: strings, '' for None."""
    return [{k: '' if v is None else str(v) for k, v in row.items()} for row in rows]


def tables_of(md: str, protocol: str, heading: str) -> list[dict[str, list[str]]]:
    """The tables below a ### heading in a protocol's section: {first cell: other cells}."""
    section = md.split(f'## Protocol `{protocol}`')[1].split('\n## ')[0]
    block = section.split(f'### {heading}')[1].split('\n### ')[0]
    tables, current = [], None
    for line in block.splitlines():
        if line.startswith('|'):
            cells = [c.strip() for c in line.strip('|').split('|')]
            if current is None:
                current = {}
                tables.append(current)
            if not set(cells[0]) <= set('-: '):
                current[cells[0]] = cells[1:]
        else:
            current = None
    return tables


def test_summary_means_and_f():
    stats = summary(make_rows())
    assert list(stats) == list(PROTOCOLS)
    live = stats['live']['configs']['r0.05_T16']
    assert live['n'] == 4 and live['solved'] == 4 and live['unsolved'] == 0
    assert live['C'] == pytest.approx(9.50)
    assert live['U'] == pytest.approx(0.19)
    assert live['S'] == pytest.approx(0.85)
    assert live['F'] == pytest.approx(25.0)
    assert live['solve_mean_s'] == pytest.approx(0.04)
    assert live['solve_median_s'] == pytest.approx(0.025)
    assert live['solve_max_s'] == pytest.approx(0.10)
    assert live['recognition_mean_s'] == pytest.approx(0.005)
    optimal = stats['paper']['configs']['optimal']
    assert optimal['C'] == pytest.approx(9.0)
    assert optimal['U'] is None and optimal['S'] is None
    assert optimal['solved'] == 4


def test_unsolved_rows_excluded_and_counted():
    stats = summary(make_rows())
    t10 = stats['live']['configs']['r0.5_T10']
    assert (t10['n'], t10['solved'], t10['unsolved']) == (4, 3, 1)
    assert t10['C'] == pytest.approx(9.03 - 0.1)  # offsets of i0..i2
    assert t10['U'] == pytest.approx(0.479)
    assert t10['F'] == pytest.approx(100 / 3)
    assert t10['solve_max_s'] == pytest.approx(0.03)
    assert t10['solve_median_s'] == pytest.approx(0.02)
    live = stats['live']
    assert (live['instances'], live['rows'], live['unsolved'], live['failed_instances']) == (
        4, 4 * len(CONFIGS), 1, 1)
    assert stats['paper']['unsolved'] == 0
    assert stats['paper']['configs']['r0.5_T10']['F'] == pytest.approx(25.0)


def test_summary_of_string_rows_is_the_same():
    assert summary(as_strings(make_rows())) == summary(make_rows())


def test_csv_round_trip(tmp_path):
    rows = make_rows()
    path = write_csv(tmp_path / 'sub' / 'results.csv', rows, ROW_FIELDS)
    with path.open(newline='') as stream:
        assert next(csv.reader(stream)) == list(ROW_FIELDS)
    back = read_csv(path)
    assert back == rows
    first = back[0]
    assert isinstance(first['psi'], int) and isinstance(first['F'], int)
    assert isinstance(first['C'], float) and isinstance(first['k1'], float)
    assert isinstance(first['instance'], str)
    assert next(r for r in back if r['config'] == 'optimal')['U'] is None

    timing = make_timing()
    back = read_csv(write_csv(tmp_path / 'timing.csv', timing, TIMING_FIELDS))
    assert back == timing and isinstance(back[0]['medkits'], int)


def test_read_csv_infers_unknown_columns_and_reports_bad_numbers(tmp_path):
    path = tmp_path / 'x.csv'
    path.write_text('name,n,x,C\na,1,0.5,2\nb,,1,\n')
    assert read_csv(path) == [{'name': 'a', 'n': 1, 'x': 0.5, 'C': 2.0},
                              {'name': 'b', 'n': None, 'x': 1.0, 'C': None}]
    path.write_text('instance,C\na,1.5\nb,lots\n')
    with pytest.raises(CohabError, match=r'x\.csv:3: .*lots'):
        read_csv(path)


def test_tables_in_the_papers_shape():
    md = tables_markdown(make_rows(), skipped=['bad_07', 'bad_11'])
    t1, d1 = tables_of(md, 'live', 'Table 1')
    assert t1['k1/k3'] == ['0.05', '0.5', '5.0']
    assert t1['C'] == ['9.50 (9.47)', '6.40 (6.37)', '6.34 (6.31)']
    assert t1['U'] == ['0.190 (0.18)', '0.180 (0.17)', '0.180 (0.17)']
    assert t1['S'] == ['0.850 (0.85)', '0.579 (0.579)', '0.578 (0.578)']
    assert t1['F'] == ['25.0 (27.5)', '25.0 (23.0)', '25.0 (21.3)']
    assert t1['solved'] == ['4/4', '4/4', '4/4']
    assert d1['C'][0] == f'{100 * 0.03 / 9.47:+.1f}'
    assert d1['F'] == [f'{100 * (25 - p) / p:+.1f}' for p in (27.5, 23.0, 21.3)]

    t2, d2 = tables_of(md, 'live', 'Table 2')
    assert t2['T'] == ['10', '13', '16', 'Optimal']
    assert t2['C'] == ['8.93 (9.0)', '5.63 (5.6)', '6.40 (4.53)', '9.03 (9.0)']
    assert t2['U'] == ['0.479 (0.469)', '0.054 (0.044)', '0.180 (0.0)', 'n/a']
    assert t2['S'][3] == 'n/a'
    assert t2['F'] == ['33.3 (53.3)', '25.0 (11.9)', '25.0 (6.6)', '25.0 (53.3)']
    assert t2['solved'] == ['3/4', '4/4', '4/4', '4/4']
    assert d2['U'][2:] == ['–', '–']  # paper 0 and n/a

    p1, _ = tables_of(md, 'paper', 'Table 1')
    assert p1['C'] == ['9.47 (9.47)', '6.37 (6.37)', '6.31 (6.31)']
    times = tables_of(md, 'live', 'Solve time')[0]
    assert times['`r0.05_T16`'] == ['16', '0.05', '4/4', '40.0', '25.0', '100.0', '5.0']
    assert times['`optimal`'][:2] == ['16', '– (optimal)']

    live = md.split('## Protocol `live`')[1]
    assert re.search(r'Instances: 4; rows: 24; unsolved rows: 1 \(r0\.5_T10: 1\); instances '
                     r'with an unsolved row: 1; skipped instance folders: 2 \(bad_07, bad_11\)',
                     live)
    assert 'Mean recognition time: 5.0 ms' in live


def test_another_world_shows_no_paper_numbers():
    md = tables_markdown(make_rows(), world='building_r30')
    [t1] = tables_of(md, 'live', 'Table 1')  # no table of differences
    assert t1['C'] == ['9.50', '6.40', '6.34']
    [t2] = tables_of(md, 'live', 'Table 2')
    assert t2['U'][3] == '–' and t2['solved'] == ['3/4', '4/4', '4/4', '4/4']
    assert 'Relative difference' not in md and '(9.47)' not in md
    assert 'World: scenario `building_r30`, not the paper' in md
    assert md.count('Cells: ours.') == 1


def test_tables_without_rows():
    assert 'No result rows.' in tables_markdown([])


def png_size(path) -> tuple[int, int]:
    """Width and height from the PNG's IHDR chunk (stdlib only: PIL is no declared dependency)."""
    data = path.read_bytes()
    assert data[:8] == PNG and data[12:16] == b'IHDR'
    return struct.unpack('>II', data[16:24])


def test_figures_written(tmp_path):
    paths = figures(make_rows(), make_timing(), tmp_path / 'fig')
    assert [p.name for p in paths] == ['fig4a_horizon.png', 'fig4b_medkits.png',
                                       'fig5_psi.png', 'fig6_psi.png', 'fig6_obs.png']
    small = (round(SIZE[0] * DPI), round(SIZE[1] * DPI))
    wide = (round(SIZE_WIDE[0] * DPI), round(SIZE_WIDE[1] * DPI))
    for path in paths:
        assert png_size(path) == (wide if path.name.startswith('fig6') else small)


def test_missing_data_skips_figures(tmp_path):
    no_figure_rows = [r for r in make_rows() if r['config'] != FIGURES]
    assert figures(no_figure_rows, [], tmp_path / 'none') == []
    assert not (tmp_path / 'none').exists()
    paths = figures(no_figure_rows, make_timing(('horizon',)), tmp_path / 'h')
    assert [p.name for p in paths] == ['fig4a_horizon.png']


def test_write_report_without_timing(tmp_path):
    paths = write_report(tmp_path, as_strings(make_rows()), [], ['bad_07'])
    assert [p.name for p in paths] == ['results.csv', 'timing.csv', 'tables.md',
                                       'fig5_psi.png', 'fig6_psi.png', 'fig6_obs.png']
    assert all(p.stat().st_size > 0 for p in paths)
    assert read_csv(tmp_path / 'results.csv') == make_rows()
    assert read_csv(tmp_path / 'timing.csv') == []
    assert '9.50 (9.47)' in (tmp_path / 'tables.md').read_text()
