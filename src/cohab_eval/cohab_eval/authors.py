"""The authors' per-instance results, and ours against them (solve times, C, U, S).

The authors publish one row per instance and T of their evaluation (their
``results/RESULTS.txt``; as CSV ``instance,T,time_s,cost,conflict,success``, optionally a
``medkits`` column, default 2): the solve time of Gurobi on a Xeon E5-1620 and the C, U and
S of their plan, for k1 = 10, k2 = 100, k3 = 20 (our configurations ``r0.5_T{T}``).
``read_authors`` checks such a file (errors name file:line); ``agreement`` matches it with
our paper-protocol rows by instance and T; ``time_lines`` states our median solve time
against theirs for tables.md, and figures 4a and 4b plot their times beside ours, the ratio
of the medians in the legend (``report``).
"""

from __future__ import annotations

import csv
import math
import statistics
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from cohab_core.errors import EvaluationError
from cohab_core.textfile import read_text

COLUMNS = ('instance', 'T', 'time_s', 'cost', 'conflict', 'success')
"""The columns an authors' file must have (``medkits`` is optional)."""
METRICS = {'C': 'cost', 'U': 'conflict', 'S': 'success'}
"""Our metric -> their column."""
TOLERANCE = 0.01
"""U and S agree when within this; C when equal."""
PROTOCOL = 'paper'
MAX_ROWS = 100_000
"""Rows read from an authors' file (theirs has 1,080)."""


@dataclass(frozen=True)
class AuthorsRow:
    """One row of the authors' results."""

    instance: str
    T: int
    medkits: int
    time_s: float
    C: float
    U: float
    S: float


def _number(text: str | None, path: Path, line: int, column: str) -> float:
    if text is None or not text.strip():
        raise EvaluationError(f'{column}: missing', str(path), line)
    try:
        value = float(text)
    except ValueError:
        raise EvaluationError(f'{column}: expected a number, got {text!r}', str(path),
                              line) from None
    if not math.isfinite(value) or value < 0:
        raise EvaluationError(f'{column}: expected a finite number >= 0, got {text!r}',
                              str(path), line)
    return value


def _whole(text: str | None, path: Path, line: int, column: str) -> int:
    value = _number(text, path, line, column)
    if value != int(value) or not 1 <= value <= 10_000:
        raise EvaluationError(f'{column}: expected an integer in 1..10000, got {text!r}',
                              str(path), line)
    return int(value)


def read_authors(path: str | Path) -> tuple[AuthorsRow, ...]:
    """The rows of an authors' results CSV (module docstring); errors name file:line."""
    path = Path(path)
    try:
        text = read_text(path)
    except OSError as err:
        raise EvaluationError(f'cannot read the authors\' results: {err.strerror}',
                              str(path)) from err
    reader = csv.DictReader(text.splitlines())
    missing = [c for c in COLUMNS if c not in (reader.fieldnames or ())]
    if missing:
        raise EvaluationError(f'expected the columns {",".join(COLUMNS)}; missing '
                              f'{",".join(missing)}', str(path), 1)
    rows = []
    for number, row in enumerate(reader, start=2):
        if len(rows) >= MAX_ROWS:
            raise EvaluationError(f'more than {MAX_ROWS} rows', str(path), number)
        name = (row.get('instance') or '').strip()
        if not name:
            raise EvaluationError('instance: empty', str(path), number)
        medkits = row.get('medkits')
        rows.append(AuthorsRow(
            name, _whole(row['T'], path, number, 'T'),
            _whole(medkits, path, number, 'medkits') if medkits not in (None, '') else 2,
            *(_number(row[c], path, number, c)
              for c in ('time_s', 'cost', 'conflict', 'success'))))
    if not rows:
        raise EvaluationError('no result rows', str(path))
    return tuple(rows)


def _value(row: Mapping[str, Any], key: str) -> float | None:
    value = row.get(key)
    if value is None or value == '':
        return None
    return float(value)


def our_rows(rows: Iterable[Mapping[str, Any]]) -> dict[tuple[str, int], dict[str, Any]]:
    """(instance, T) -> our paper row of configuration ``r0.5_T{T}`` (k1/k3 = 0.5)."""
    out = {}
    for row in rows:
        config = str(row.get('config', ''))
        if row.get('protocol') != PROTOCOL or not config.startswith('r0.5_T'):
            continue
        out[(str(row['instance']), int(config.removeprefix('r0.5_T')))] = dict(row)
    return out


def _ours(row: Mapping[str, Any], metric: str) -> float | None:
    """Our C, U or S of a row (None unsolved); an undefined U is 0, as in their code."""
    if row.get('status') not in ('OPTIMAL', 'FEASIBLE'):
        return None
    value = _value(row, metric)
    return 0.0 if value is None and metric == 'U' else value


def _agrees(metric: str, ours: float | None, theirs: float) -> bool:
    if ours is None:
        return False
    if metric == 'C':
        return math.isclose(ours, theirs, abs_tol=1e-6)
    return abs(ours - theirs) <= TOLERANCE


@dataclass(frozen=True)
class Agreement:
    """One T: rows matched, and per metric the rows that agree and both means."""

    T: int
    matched: int
    theirs_missing: int
    ours_missing: int
    agree: dict[str, int]
    mean_ours: dict[str, float]
    mean_theirs: dict[str, float]


def _mean(values: Sequence[float]) -> float:
    return math.fsum(values) / len(values) if values else math.nan


def agreement(rows: Iterable[Mapping[str, Any]], authors: Sequence[AuthorsRow],
              ) -> list[Agreement]:
    """Per T of the authors' rows (2 medkits): how many of our rows agree, and the means."""
    mine = our_rows(rows)
    out = []
    for T in sorted({a.T for a in authors if a.medkits == 2}):
        theirs = {a.instance: a for a in authors if a.T == T and a.medkits == 2}
        both = sorted(name for name in theirs if (name, T) in mine)
        agree, ours_mean, theirs_mean = {}, {}, {}
        for metric in METRICS:
            pairs = [(_ours(mine[(n, T)], metric), getattr(theirs[n], metric)) for n in both]
            agree[metric] = sum(_agrees(metric, a, b) for a, b in pairs)
            ours_mean[metric] = _mean([a for a, _ in pairs if a is not None])
            theirs_mean[metric] = _mean([b for _, b in pairs])
        out.append(Agreement(T, len(both), len(theirs) - len(both),
                             sum(1 for (_, t) in mine if t == T) - len(both), agree, ours_mean,
                             theirs_mean))
    return out


def agreement_lines(results: Sequence[Agreement]) -> list[str]:
    """``agreement`` as text, one block per T."""
    lines = []
    for a in results:
        lines.append(f'T = {a.T}: {a.matched} rows matched ({a.theirs_missing} of theirs '
                     f'missing here, {a.ours_missing} of ours not in theirs)')
        for metric in METRICS:
            how = 'equal' if metric == 'C' else f'within {TOLERANCE:g}'
            share = a.agree[metric] / a.matched * 100 if a.matched else math.nan
            ours, theirs = a.mean_ours[metric], a.mean_theirs[metric]
            rel = (ours - theirs) / theirs * 100 if theirs else math.nan
            lines.append(f'  {metric}: {how} {a.agree[metric]}/{a.matched} ({share:.1f} %); '
                         f'mean ours {ours:.4f}, theirs {theirs:.4f} ({rel:+.1f} %, '
                         f'{ours - theirs:+.4f})')
    return lines


def reference_times(authors: Sequence[AuthorsRow], curve: str,
                    T: int) -> dict[float, list[float]]:
    """Their solve times by x of a figure 4 curve: by T (2 medkits) or by medkits (at T)."""
    out: dict[float, list[float]] = {}
    for a in authors:
        if curve == 'horizon' and a.medkits == 2:
            out.setdefault(float(a.T), []).append(a.time_s)
        elif curve == 'medkits' and a.T == T:
            out.setdefault(float(a.medkits), []).append(a.time_s)
    return out


def time_ratios(rows: Iterable[Mapping[str, Any]], authors: Sequence[AuthorsRow],
                ) -> list[tuple[int, int, int, float, float]]:
    """Per T of theirs (2 medkits): (our solved rows, their rows, our median s, theirs).

    Medians over each side's rows: the same instances when ours ran on the authors' set.
    """
    mine = our_rows(rows)
    out = []
    for T in sorted({a.T for a in authors if a.medkits == 2}):
        theirs = [a.time_s for a in authors if a.T == T and a.medkits == 2]
        ours = [v for (_, t), row in mine.items() if t == T
                and _ours(row, 'C') is not None and (v := _value(row, 'solve_s')) is not None]
        if ours:
            out.append((T, len(ours), len(theirs), statistics.median(ours),
                        statistics.median(theirs)))
    return out


def time_lines(rows: Iterable[Mapping[str, Any]], authors: Sequence[AuthorsRow]) -> list[str]:
    """tables.md's section: our median solve time against the authors'."""
    ratios = time_ratios(rows, authors)
    lines = ['', "## Solve time against the authors' (protocol `paper`, k1/k3 = 0.5)", '',
             "Theirs: Gurobi on a Xeon E5-1620 (their results); ours: CP-SAT, one worker, "
             "this machine; medians over each side's rows at that T (the same instances when "
             "this set is theirs).", '',
             '| T | our rows | their rows | ours median ms | theirs median ms | ours / theirs |',
             '| ---: | ---: | ---: | ---: | ---: | ---: |']
    for T, n, m, ours, theirs in ratios:
        ratio = f'{ours / theirs:.3g}' if theirs > 0 else '–'
        lines.append(f'| {T} | {n} | {m} | {ours * 1000:.1f} | {theirs * 1000:.1f} | {ratio} |')
    if not ratios:
        lines.append('| – | 0 | 0 | – | – | – |')
    return lines


def ratio_label(rows: Iterable[Mapping[str, Any]], authors: Sequence[AuthorsRow],
                T: int | None = None) -> str:
    """The ratio of medians (at ``T``, default every T) for a figure's legend ('' if none)."""
    ratios = time_ratios(rows, authors)
    parts = [f'T = {t}: {ours / theirs:.2g}x' for t, _, _, ours, theirs in ratios
             if theirs > 0 and T in (None, t)]
    return f'ours / theirs (median) {", ".join(parts)}' if parts else ''
