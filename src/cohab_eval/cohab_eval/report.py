"""Tables 1 and 2 and figures 4 to 6 of the paper's section 4 from result and timing rows.

A result row has the columns :data:`~cohab_eval.configs.ROW_FIELDS` (one instance x one
configuration), a timing row :data:`~cohab_eval.configs.TIMING_FIELDS`. Rows may come straight
from ``csv.DictReader`` (every value a string, ``''`` undefined) or typed (None undefined);
every function here types them first. Each report covers every protocol present (``live``,
``paper``, ``closed``; a closed-loop row's C is the cost of what the robot did, its U and S
its first plan's, its solve time the episode's, see :mod:`cohab_eval.closed`).

A row is solved when its status is ``OPTIMAL``, ``FEASIBLE`` or ``optimal-plan``; unsolved rows
are counted and left out of every mean of C, U, S, F and solve time. F is the share of the
solved rows that met an actual conflict during execution, in % (section 4.2); robot goal the
share of the solved rows whose robot reached its goal, in % (not in the paper).
"""

from __future__ import annotations

import csv
import math
import statistics
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cohab_core.errors import CohabError, EvaluationError
from cohab_core.textfile import check_path, shown

from .authors import AuthorsRow, ratio_label, reference_times, time_lines
from .configs import (
    CONFIGS,
    FIGURES,
    MEDKIT_T,
    PAPER_TABLE1,
    PAPER_TABLE2,
    PROTOCOLS,
    ROW_FIELDS,
    TABLE1,
    TABLE2,
    TIMING_FIELDS,
)

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

Value = str | float | int | None
Row = dict[str, Value]

SOLVED = frozenset({'OPTIMAL', 'FEASIBLE', 'optimal-plan'})
"""Statuses of a solved row (``optimal-plan``: the Optimal column's plan ignoring the human)."""
METRICS = ('C', 'U', 'S', 'F')
INT_FIELDS = frozenset({'psi', 'obs', 'T', 'F', 'conflicts', 'robot_failed', 'robot_goal',
                        'real_rank', 'medkits', 'goal_step', 'best_goal_step', 'regret_steps'})
FLOAT_FIELDS = frozenset({'k1', 'k2', 'k3', 'C', 'U', 'S', 'solve_s', 'recognition_s',
                          'real_posterior', 'best_C', 'regret_cost'})
STR_FIELDS = frozenset({'instance', 'protocol', 'config', 'status', 'curve'})
DPI = 100
SIZE = (6.4, 4.8)
"""Figures 4 and 5, in inches (640 x 480 pixels at :data:`DPI`)."""
SIZE_WIDE = (12.0, 4.0)
"""Figure 6 (C, U, S side by side), in inches."""

_KIND: dict[str, type] = {**dict.fromkeys(INT_FIELDS, int), **dict.fromkeys(FLOAT_FIELDS, float),
                          **dict.fromkeys(STR_FIELDS, str)}
_BY_NAME = {c.name: c for c in CONFIGS}
_DIGITS = {'C': 2, 'U': 3, 'S': 3, 'F': 1}
_LABELS = {'C': 'C (plan cost)', 'U': 'U (expected conflict per step)',
           'S': 'S (demand success per step)'}
_PSI = r'$|\Psi_\alpha|$'
CLOSED_NOTE = ('Closed loop (the robot re-plans from its real state at every step): C is the '
               'cost of the actions the robot did, U and S are those of its first plan (the '
               "live protocol's), status is the first solve's, solve times are each episode's "
               'total; no Optimal column (cohab_eval.closed).')
_FIG_CONFIG = r'$k_1/k_3 = 0.5$, $T = 16$'


# --- CSV ---------------------------------------------------------------------------------


def write_csv(path: str | Path, rows: Iterable[Mapping[str, Any]], fields: Sequence[str]) -> Path:
    """Write rows under the header ``fields`` (None: empty cell; other keys are dropped)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open('w', newline='', encoding='utf-8') as stream:
        writer = csv.DictWriter(stream, fieldnames=list(fields), restval='',
                                extrasaction='ignore')
        writer.writeheader()
        for row in rows:
            writer.writerow({k: int(v) if isinstance(v, bool) else v for k, v in row.items()})
    return path


def read_csv(path: str | Path) -> list[Row]:
    """Rows of a CSV file, typed: ints and floats where the column is numeric, None if empty.

    The columns of ROW_FIELDS and TIMING_FIELDS have fixed types; another column is numeric
    when all its non-empty cells are numbers. A bad number raises CohabError at path:line.
    """
    path = Path(path)
    with path.open(newline='', encoding='utf-8') as stream:
        reader = csv.DictReader(stream)
        raw = [(reader.line_num, row) for row in reader]
        names = list(reader.fieldnames or ())
    kinds = {name: _KIND.get(name) or _infer(row.get(name) for _, row in raw) for name in names}
    typed: list[Row] = []
    for line, row in raw:
        try:
            typed.append({name: _cell(name, row.get(name), kinds[name]) for name in names})
        except ValueError as err:
            raise CohabError(str(err), str(path), line) from None
    return typed


def _number(value: object) -> int | float:
    """A cell as a number (``True``/``False``: 1/0); ValueError if it is none."""
    if isinstance(value, bool):
        return int(value)
    if isinstance(value, int | float):
        return value
    if isinstance(value, str):
        text = value.strip()
        if text.lower() in ('true', 'false'):
            return int(text.lower() == 'true')
        try:
            return int(text)
        except ValueError:
            return float(text)
    raise ValueError(f'{value!r} is not a number')


def _infer(values: Iterable[str | None]) -> type:
    """Int, float or str: the narrowest type of a column's non-empty cells."""
    kind: type = int
    for value in values:
        if value is None or not value.strip():
            continue
        try:
            number = _number(value)
        except ValueError:
            return str
        if isinstance(number, float):
            kind = float
    return kind


def _cell(name: str, value: object, kind: type | None) -> Value:
    """One cell typed as its column (``''`` and None: undefined; kind None: kept as is)."""
    if value is None or (isinstance(value, str) and not value.strip()):
        return None
    if kind is None:
        return value
    if kind is str:
        return str(value)
    try:
        number = _number(value)
    except ValueError:
        raise ValueError(f'column {name!r}: {value!r} is not a number') from None
    if kind is int and float(number).is_integer():
        return int(number)
    return float(number) if kind is float else number


def _typed(rows: Iterable[Mapping[str, Any]]) -> list[Row]:
    """Rows typed as read_csv types them (the columns it knows; others kept)."""
    typed: list[Row] = []
    for i, row in enumerate(rows):
        try:
            typed.append({k: _cell(k, v, _KIND.get(k)) for k, v in row.items()})
        except ValueError as err:
            raise CohabError(f'row {i}: {err}') from None
    return typed


# --- summary -----------------------------------------------------------------------------


def _defined(values: Iterable[Value]) -> list[float]:
    return [float(v) for v in values
            if isinstance(v, int | float) and not isinstance(v, bool) and not math.isnan(v)]


def _mean(values: Iterable[Value]) -> float | None:
    xs = _defined(values)
    return statistics.fmean(xs) if xs else None


def _solved(row: Mapping[str, Value]) -> bool:
    return row.get('status') in SOLVED


def _protocol(row: Mapping[str, Value]) -> str:
    return str(row.get('protocol') or 'unknown')


def _ordered(present: Iterable[str], preferred: Sequence[str]) -> list[str]:
    """``present`` in ``preferred``'s order, the others sorted after."""
    seen = set(present)
    return [p for p in preferred if p in seen] + sorted(seen - set(preferred))


def _config_summary(rows: Sequence[Row]) -> dict[str, Any]:
    solved = [r for r in rows if _solved(r)]
    flags = _defined(r.get('F') for r in solved)
    goals = _defined(r.get('robot_goal') for r in solved)
    times = _defined(r.get('solve_s') for r in solved)
    return {
        'n': len(rows),
        'solved': len(solved),
        'unsolved': len(rows) - len(solved),
        **{m: _mean(r.get(m) for r in solved) for m in ('C', 'U', 'S')},
        'F': 100.0 * sum(f == 1 for f in flags) / len(flags) if flags else None,
        'goal': 100.0 * sum(g == 1 for g in goals) / len(goals) if goals else None,
        'solve_mean_s': statistics.fmean(times) if times else None,
        'solve_median_s': statistics.median(times) if times else None,
        'solve_max_s': max(times) if times else None,
        'recognition_mean_s': _mean(r.get('recognition_s') for r in rows),
        **_regret_summary(rows),
    }


def _regret_summary(rows: Sequence[Row]) -> dict[str, Any]:
    """Closed loop: the regret against the clairvoyant robot (empty for other rows)."""
    steps = sorted(int(v) for v in _defined(r.get('regret_steps') for r in rows))
    if not steps:
        return {}
    best = _defined(r.get('best_C') for r in rows if r.get('regret_steps') is not None)
    cost = _defined(r.get('C') for r in rows if r.get('regret_steps') is not None)
    return {'regret_n': len(steps), 'regret_median': statistics.median(steps),
            'regret_p95': steps[math.ceil(0.95 * len(steps)) - 1], 'regret_max': steps[-1],
            'misses': sum(1 for r in rows if r.get('regret_steps') is None),
            'regret_cost_mean': _mean(r.get('regret_cost') for r in rows),
            'cost_ratio': statistics.fmean(cost) / statistics.fmean(best) if best and
            statistics.fmean(best) > 0 else None}


def summary(rows: Iterable[Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per protocol, the counts and per configuration the means of tables 1 and 2.

    ``{protocol: {'instances', 'rows', 'unsolved', 'failed_instances', 'recognition_mean_s',
    'configs': {config: {'n', 'solved', 'unsolved', 'C', 'U', 'S', 'F', 'goal',
    'solve_mean_s', 'solve_median_s', 'solve_max_s', 'recognition_mean_s'}}}}``, protocols
    in PROTOCOLS' order and configurations in CONFIGS' (others sorted after). C, U, S, F,
    goal (robot goal reached) and the solve times are over the solved rows where defined
    (None: no such row), F and goal in %;
    ``failed_instances`` counts the instances with an unsolved row. Recognition precedes the
    solve and does not depend on it: its mean is over every row where it is defined.
    """
    typed = _typed(rows)
    out: dict[str, dict[str, Any]] = {}
    for protocol in _ordered({_protocol(r) for r in typed}, PROTOCOLS):
        mine = [r for r in typed if _protocol(r) == protocol]
        names = _ordered({str(r.get('config')) for r in mine}, [c.name for c in CONFIGS])
        unsolved = [r for r in mine if not _solved(r)]
        out[protocol] = {
            'instances': len({r.get('instance') for r in mine}),
            'rows': len(mine),
            'unsolved': len(unsolved),
            'failed_instances': len({r.get('instance') for r in unsolved}),
            'recognition_mean_s': _mean(r.get('recognition_s') for r in mine),
            'configs': {name: _config_summary([r for r in mine if str(r.get('config')) == name])
                        for name in names},
        }
    return out


# --- markdown ----------------------------------------------------------------------------


def _fmt(value: float | None, digits: int) -> str:
    return '–' if value is None else f'{value:.{digits}f}'


def _ms(value: float | None) -> str:
    return '–' if value is None else f'{1000.0 * value:.1f}'


def _row(cells: Iterable[str]) -> str:
    return '| ' + ' | '.join(cells) + ' |'


def _quality_tables(head: str, labels: Sequence[str], names: Sequence[str],
                    paper: Mapping[str, Sequence[float | None]] | None,
                    configs: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """A paper table with cells ``ours (paper)``, and the relative differences.

    ``paper`` None (another world than the paper's): cells ``ours``, no differences.
    """
    top = [_row([head, *labels]), '| --- |' + ' ---: |' * len(labels)]
    quality, delta = list(top), list(top)
    for metric in METRICS:
        cells, diffs = [], []
        refs = paper[metric] if paper is not None else [None] * len(names)
        for name, ref in zip(names, refs, strict=True):
            ours = configs.get(name, {}).get(metric)
            if paper is None:
                cells.append('–' if ours is None else _fmt(ours, _DIGITS[metric]))
            elif ref is None:
                cells.append('n/a' if ours is None else f'{_fmt(ours, _DIGITS[metric])} (n/a)')
            else:
                cells.append(f'{_fmt(ours, _DIGITS[metric])} ({ref})')
            ok = ours is not None and ref not in (None, 0.0)
            diffs.append(f'{100.0 * (ours - ref) / abs(ref):+.1f}' if ok else '–')
        quality.append(_row([metric, *cells]))
        delta.append(_row([metric, *diffs]))
    solved = [f"{configs[n]['solved']}/{configs[n]['n']}" if n in configs else '–' for n in names]
    quality.append(_row(['solved', *solved]))
    quality.append(_row(['robot goal %', *(_fmt(configs.get(n, {}).get('goal'), 1)
                                           for n in names)]))
    if paper is None:
        return quality
    return [*quality, '',
            'Relative difference to the paper, 100 · (ours − paper) / paper, in % '
            '(–: the paper\'s value is 0 or n/a, or ours is undefined):', '', *delta]


def _regret_table(configs: Mapping[str, Mapping[str, Any]],
                  live: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """The closed loop against the clairvoyant robot, beside the open-loop plan run blindly."""
    lines = ['', '### Regret against the clairvoyant robot', '',
             "The clairvoyant robot plans once, knowing what the human did: the cheapest plan "
             "with no actual conflict within T, the earliest goal among those "
             "(cohab_planner.clairvoyant). regret steps = the robot's goal step minus its; "
             "cost ratio = mean C / mean clairvoyant C; misses: episodes whose robot missed its "
             "goal (no regret). Beside it, the live protocol's plan executed blindly "
             "(open loop): F % and robot goal %.", '',
             _row(['config', 'episodes', 'misses', 'regret median', 'p95', 'max',
                   'regret cost mean', 'cost ratio', 'F %', 'robot goal %', 'open-loop F %',
                   'open-loop goal %']),
             '| --- |' + ' ---: |' * 11]
    for name, s in configs.items():
        if 'regret_n' not in s:
            continue
        other = live.get(name, {})
        lines.append(_row([f'`{name}`', str(s['n']), str(s['misses']),
                           _fmt(s['regret_median'], 1), str(s['regret_p95']),
                           str(s['regret_max']), _fmt(s['regret_cost_mean'], 2),
                           _fmt(s['cost_ratio'], 3), _fmt(s['F'], 1), _fmt(s['goal'], 1),
                           _fmt(other.get('F'), 1), _fmt(other.get('goal'), 1)]))
    return lines


def _time_table(configs: Mapping[str, Mapping[str, Any]]) -> list[str]:
    lines = [_row(['config', 'T', 'k1/k3', 'solved/n', 'mean ms', 'median ms', 'max ms',
                   'mean recognition ms']),
             '| --- |' + ' ---: |' * 7]
    for name, s in configs.items():
        config = _BY_NAME.get(name)
        T = str(config.T) if config else '?'
        ratio = ('– (optimal)' if config.optimal else str(config.ratio)) if config else '?'
        lines.append(_row([f'`{name}`', T, ratio, f"{s['solved']}/{s['n']}",
                           _ms(s['solve_mean_s']), _ms(s['solve_median_s']),
                           _ms(s['solve_max_s']), _ms(s['recognition_mean_s'])]))
    return lines


def tables_markdown(rows: Iterable[Mapping[str, Any]], skipped: Sequence[str] = (),
                    world: str | None = None) -> str:
    """Markdown of tables 1 and 2 (cells ``ours (paper)``), solve times and counts, per protocol.

    ``skipped`` names the instance folders the run could not load; ``world`` the robot's
    scenario when it is not the paper's (its numbers are then not shown beside ours).
    """
    stats = summary(rows)
    skipped = list(skipped)
    cells = 'ours (paper)' if world is None else 'ours'
    lines = [TITLE, '',
             f'Cells: {cells}. C, U, S: means over the solved rows where defined; F: % of '
             'the solved rows with an actual conflict during execution; robot goal %: of the '
             'solved rows whose robot reached its goal (not in the paper). Unsolved rows (status '
             'not OPTIMAL, FEASIBLE or optimal-plan) are counted and left out. The paper gives '
             'different numbers for k1/k3 = 0.5, T = 16 in its two tables; ours are the same '
             'rows in both.']
    if world is not None:
        lines += ['', f'World: scenario `{world}`, not the paper\'s: its numbers are for its '
                  'world and are not shown. A configuration keeps the paper\'s slack over the '
                  "robot's optimal plan: T16 is T = 16 for a robot needing 9 actions, as in the "
                  'paper, and 7 steps over the plan here (results.csv holds the T used).']
    paper1, paper2 = (PAPER_TABLE1, PAPER_TABLE2) if world is None else (None, None)
    if not stats:
        lines += ['', 'No result rows.']
    where = f" ({', '.join(skipped)})" if skipped else ''
    for protocol, p in stats.items():
        configs = p['configs']
        by_config = ', '.join(f'{n}: {s["unsolved"]}' for n, s in configs.items() if s['unsolved'])
        lines += ['', f'## Protocol `{protocol}`', '',
                  f"Instances: {p['instances']}; rows: {p['rows']}; unsolved rows: "
                  f"{p['unsolved']}{f' ({by_config})' if by_config else ''}; instances with "
                  f"an unsolved row: {p['failed_instances']}; skipped instance folders: "
                  f'{len(skipped)}{where}.',
                  *(['', CLOSED_NOTE] if protocol == 'closed' else []),
                  '', '### Table 1: quality of plans w.r.t. k1/k3 (T = 16)', '',
                  *_quality_tables('k1/k3', [str(_BY_NAME[n].ratio) for n in TABLE1], TABLE1,
                                   paper1, configs),
                  '', '### Table 2: quality of plans w.r.t. T (k1/k3 = 0.5)', '',
                  *_quality_tables('T', ['Optimal' if _BY_NAME[n].optimal else str(_BY_NAME[n].T)
                                         for n in TABLE2], TABLE2, paper2, configs),
                  *(_regret_table(configs, stats.get('live', {}).get('configs', {}))
                    if protocol == 'closed' else []),
                  '', '### Solve time per configuration (solved rows)', '',
                  *_time_table(configs), '',
                  f"Mean recognition time: {_ms(p['recognition_mean_s'])} ms (every row)."]
    return '\n'.join(lines) + '\n'


# --- figures -----------------------------------------------------------------------------


def _colour(protocol: str) -> str:
    """The same colour for a protocol in every figure."""
    if protocol in PROTOCOLS:
        return f'C{PROTOCOLS.index(protocol)}'
    return f'C{len(PROTOCOLS) + sum(map(ord, protocol)) % (10 - len(PROTOCOLS))}'


def _points(rows: Iterable[Row], x: str, y: str) -> dict[str, dict[float, list[float]]]:
    """``{protocol: {x: [y, ...]}}`` over the rows where x and y are defined."""
    out: dict[str, dict[float, list[float]]] = {}
    for row in rows:
        xs, ys = _defined([row.get(x)]), _defined([row.get(y)])
        if xs and ys:
            out.setdefault(_protocol(row), {}).setdefault(xs[0], []).append(ys[0])
    return {p: out[p] for p in _ordered(out, PROTOCOLS)}


def _integer_ticks(ax: Axes, xs: Iterable[float]) -> None:
    ticks = sorted(set(xs))
    if 0 < len(ticks) <= 15:
        ax.set_xticks(ticks, [f'{t:g}' for t in ticks])


def _time_figure(rows: Sequence[Row], x: str, title: str, xlabel: str,
                 reference: Mapping[float, list[float]] | None = None,
                 note: str = '') -> Figure | None:
    """Median and max solve time per x, one colour per protocol (log y when all positive).

    ``reference``: the authors' solve times by x, drawn in black; ``note`` titles the legend.
    """
    from matplotlib.figure import Figure

    series = _points(rows, x, 'solve_s')
    if not series:
        return None
    ticks = [v for points in series.values() for v in points]
    if reference:
        series['authors (Gurobi)'] = {v: list(ys) for v, ys in reference.items() if ys}
    fig = Figure(figsize=SIZE, layout='constrained')
    ax = fig.add_subplot()
    for protocol, points in series.items():
        xs = sorted(points)
        colour = 'black' if protocol == 'authors (Gurobi)' else _colour(protocol)
        ax.plot(xs, [statistics.median(points[v]) for v in xs], marker='o', color=colour,
                label=f'{protocol}: median')
        ax.plot(xs, [max(points[v]) for v in xs], marker='^', linestyle='--', color=colour,
                label=f'{protocol}: max')
    if all(y > 0 for points in series.values() for ys in points.values() for y in ys):
        ax.set_yscale('log')
    _integer_ticks(ax, ticks)
    ax.set(title=title, xlabel=xlabel, ylabel='solve time (s)')
    ax.grid(True, which='both', alpha=0.3)
    ax.legend(title=note or None, fontsize='small', title_fontsize='small')
    return fig


def _quality_figure(rows: Sequence[Row], x: str, title: str, xlabel: str) -> Figure | None:
    """Mean C, U and S per x side by side, one line per protocol."""
    from matplotlib.figure import Figure

    series = {m: _points(rows, x, m) for m in ('C', 'U', 'S')}
    if not any(series.values()):
        return None
    fig = Figure(figsize=SIZE_WIDE, layout='constrained')
    fig.suptitle(title)
    for ax, (metric, by_protocol) in zip(fig.subplots(1, 3), series.items(), strict=True):
        for protocol, points in by_protocol.items():
            xs = sorted(points)
            ax.plot(xs, [statistics.fmean(points[v]) for v in xs], marker='o',
                    color=_colour(protocol), label=protocol)
        if by_protocol:
            _integer_ticks(ax, (v for points in by_protocol.values() for v in points))
            ax.legend()
        else:
            ax.text(0.5, 0.5, 'no data', ha='center', va='center', transform=ax.transAxes)
        ax.set(xlabel=xlabel, ylabel=_LABELS[metric])
        ax.grid(True, alpha=0.3)
    return fig


def figures(rows: Iterable[Mapping[str, Any]], timing: Iterable[Mapping[str, Any]],
            out_dir: str | Path, authors: Sequence[AuthorsRow] = ()) -> list[Path]:
    """Figures 4a, 4b, 5 and 6 (a, b) as PNGs in out_dir; a figure without data is skipped.

    ``authors``: their results, whose solve times figures 4a and 4b draw beside ours, the
    ratio of the medians (``authors.ratio_label``) in the legend.

    Figure 4 plots every timing row with a solve time, solved or not (a time-out's time is the
    limit); figures 5 and 6 the solved rows of the FIGURES configuration (figure 5, one
    solve's time, leaves ``closed`` out: its solve time is an episode's). matplotlib's
    object API without pyplot: no display, no global figure registry to close.
    """
    typed = _typed(rows)
    times = _typed(timing)
    chosen = [r for r in typed if r.get('config') == FIGURES and _solved(r)]
    horizon = [r for r in times if r.get('curve') == 'horizon']
    medkits = [r for r in times if r.get('curve') == 'medkits']
    note = ratio_label(typed, authors) if authors else ''
    plots: list[tuple[str, Callable[[], Figure | None]]] = [
        ('fig4a_horizon.png', lambda: _time_figure(
            horizon, 'T', r'Figure 4a: solve time w.r.t. T ($|\Lambda| = 2$)',
            'planning horizon T (steps)', reference_times(authors, 'horizon', MEDKIT_T),
            note)),
        ('fig4b_medkits.png', lambda: _time_figure(
            medkits, 'medkits', 'Figure 4b: solve time w.r.t. #medkits ($T = 10$)',
            '#medkits (constrained resources)',
            reference_times(authors, 'medkits', MEDKIT_T),
            ratio_label(typed, authors, MEDKIT_T) if authors else '')),
        ('fig5_psi.png', lambda: _time_figure(
            [r for r in chosen if _protocol(r) != 'closed'], 'psi',
            f'Figure 5: solve time w.r.t. size of the goal set ({_FIG_CONFIG})',
            f'size of the goal set {_PSI}')),
        ('fig6_psi.png', lambda: _quality_figure(
            chosen, 'psi', f'Figure 6a: plan quality w.r.t. {_PSI} ({_FIG_CONFIG})',
            f'size of the goal set {_PSI}')),
        ('fig6_obs.png', lambda: _quality_figure(
            chosen, 'obs', f'Figure 6b: plan quality w.r.t. #obs ({_FIG_CONFIG})',
            '#obs (observations)')),
    ]
    out = Path(out_dir)
    written: list[Path] = []
    for name, draw in plots:
        fig = draw()
        if fig is None:
            continue
        out.mkdir(parents=True, exist_ok=True)
        fig.savefig(out / name, dpi=DPI)
        fig.clear()
        written.append(out / name)
    return written


# --- everything --------------------------------------------------------------------------

FIGURE_FILES = ('fig4a_horizon.png', 'fig4b_medkits.png', 'fig5_psi.png', 'fig6_psi.png',
                'fig6_obs.png')
TITLE = '# Evaluation: Chakraborti et al., AAMAS 2016, section 4'
_PNG = b'\x89PNG\r\n\x1a\n'


def _ours(entry: Path) -> bool:
    """Whether ``entry`` is a file ``write_report`` writes, by its name and its first bytes."""
    if entry.is_symlink() or not entry.is_file():
        return False
    expected = {'results.csv': ','.join(ROW_FIELDS).encode(),
                'timing.csv': ','.join(TIMING_FIELDS).encode(),
                'tables.md': TITLE.encode(), **dict.fromkeys(FIGURE_FILES, _PNG)}.get(entry.name)
    if expected is None:
        return False
    with entry.open('rb') as f:
        return f.read(len(expected)) == expected


def check_results_folder(out: str | Path, force: bool = False) -> Path:
    """``out`` as a results folder: new, empty, or a previous report's (``force``: any folder).

    A file that is not one ``write_report`` writes (by name and first bytes) refuses the
    folder unless ``force``: nothing of a user's is overwritten silently.
    """
    out = check_path(out, 'results folder')
    if out.exists() and not out.is_dir():
        raise EvaluationError('--out is not a folder', shown(out))
    if out.is_dir() and not force:
        foreign = next((e for e in sorted(out.iterdir()) if not _ours(e)), None)
        if foreign is not None:
            raise EvaluationError(f'not empty and not a results folder of eval run '
                                  f'({shown(foreign.name)!r} was not written by it): choose '
                                  'another folder, or give --force to write into it', shown(out))
    return out



def write_report(out_dir: str | Path, rows: Iterable[Mapping[str, Any]],
                 timing: Iterable[Mapping[str, Any]], skipped: Sequence[str] = (),
                 world: str | None = None, authors: Sequence[AuthorsRow] = ()) -> list[Path]:
    """Write results.csv, timing.csv, tables.md and the figures into out_dir; their paths.

    ``world``: the robot's scenario when it is not the paper's (see ``tables_markdown``);
    ``authors``: the authors' results, whose solve times tables.md and figure 4 compare.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows, timing = list(rows), list(timing)
    paths = [write_csv(out / 'results.csv', rows, ROW_FIELDS),
             write_csv(out / 'timing.csv', timing, TIMING_FIELDS)]
    tables = out / 'tables.md'
    extra = '\n'.join(time_lines(rows, authors)) + '\n' if authors else ''
    tables.write_text(tables_markdown(rows, skipped, world) + extra, encoding='utf-8')
    paths.append(tables)
    paths += figures(rows, timing, out, authors)
    return paths
