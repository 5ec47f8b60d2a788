"""Goal recognition on a folder of benchmark-format instances (Ramirez & Geffner's suite).

Every folder under DIR holding domain.pddl, template.pddl, hyps.dat, obs.dat (and
real_hyp.dat) is one problem, and so is every ``.tar.bz2`` / ``.tar.gz`` / ``.tar``
archive holding them (the public suite's form; unpacked to a temporary folder). Each
problem is loaded, grounded and recognised from scratch (``Recognizer``: the posterior
over Ψ after θ; ``--pipeline`` adds the predicted plans and profiles of ``recognize``),
one problem at a time, ``--jobs`` goals of it in parallel, within ``--time-limit`` seconds
(loading included; searches still to run then leave their goals unknown). Printed per
domain (the first folder under DIR, unless that is an observability level, else the PDDL
domain's name) and overall:

- Q: share of the problems whose real goal is among the top-ranked goals (the goals of
  maximal posterior; a tie counts as in); Q/k counts a tie of k goals as 1/k;
- S: mean number of top-ranked goals;
- mean and max seconds per problem (load, grounding and recognition), and the mean CPU
  seconds of this process and its finished subprocesses (FD searches; the workers of
  ``--jobs`` > 1 are not counted, so it means most with ``--jobs 1``);
- fail: problems refused or failed (each one's error goes to stderr); unknown: problems
  with a goal whose costs a search left unknown (its time limit, ``--search-seconds``, or
  the problem's); bounded: problems with a goal the exact method's tolerance capped.

``--suite DIR`` runs the exact, fast and landmarks methods on every problem (loaded once;
each method's seconds include the loading) and prints one line per domain with n, then
Q, S, mean s, max s and failures of each method side by side (and the exact method's
problems with an unknown goal), then the line ``all``.

    ./cohab python bench/recognition_suite.py DIR [--jobs N] [--planner P]
        [--method exact|fast|landmarks] [--search-seconds S] [--time-limit S] [--beta B]
        [--tolerance E] [--by-level] [--pipeline] [--progress] [--json FILE]
    ./cohab python bench/recognition_suite.py --suite DIR [--jobs N] [--time-limit S] ...
"""

from __future__ import annotations

import argparse
import json
import re
import resource
import statistics
import sys
import tarfile
import tempfile
import time
from collections.abc import Iterator
from dataclasses import asdict, dataclass
from pathlib import Path

from cohab_core.errors import BeliefModelError, ProfileError, RecognitionError
from cohab_core.quirks import reading
from cohab_core.search import DEFAULT_LIMITS, MAX_SEARCH_SECONDS
from cohab_recognition.benchmark import Instance, load_instance
from cohab_recognition.costs import DEFAULT_PLANNER, DEFAULT_TOLERANCE, MAX_JOBS, PLANNERS
from cohab_recognition.pipeline import RecognitionPipeline, RecognitionSettings
from cohab_recognition.recognizer import METHODS, Recognizer

FILES = ('domain.pddl', 'template.pddl', 'hyps.dat', 'obs.dat')
ARCHIVES = ('.tar.bz2', '.tar.gz', '.tgz', '.tar')
TIE = 1e-9
"""Relative gap under which two posteriors count as tied at the top."""


@dataclass
class Outcome:
    """What one problem gave (under one method)."""

    path: str
    domain: str
    level: str
    seconds: float
    cpu: float = 0.0
    error: str = ''
    top: int = 0
    real_in_top: bool = False
    goals: int = 0
    unknown_goals: int = 0
    bounded_goals: int = 0
    method: str = 'exact'


def problems(root: Path) -> Iterator[Path]:
    """Instance folders and archives under ``root``, sorted."""
    if root.is_file():
        yield root
        return
    for path in sorted(root.rglob('*')):
        if path.is_dir() and all((path / f).is_file() for f in FILES):
            yield path
        elif path.is_file() and path.name.endswith(ARCHIVES):
            yield path


def group_of(root: Path, path: Path) -> str:
    """The domain a problem is counted under (module docstring)."""
    parts = path.relative_to(root).parts if path != root else ()
    if len(parts) >= 2 and not parts[0].isdigit():
        return parts[0]
    return ''


def level_of(path: Path) -> str:
    """The observability level in the path (a folder 1..100, or ``_NN_`` / ``_full``)."""
    for part in reversed(path.parts[:-1]):
        if part.isdigit() and 0 < int(part) <= 100:
            return part
    found = re.search(r'_(\d{1,3}|full)(?:_\d+)?(?:\.tar\.\w+|\.tgz|\.tar)?$', path.name)
    if found:
        return '100' if found.group(1) == 'full' else found.group(1)
    return '?'


def unpacked(archive: Path, into: Path) -> Path:
    """Extract an archive; the folder inside that holds the instance files."""
    with tarfile.open(archive) as tar:
        tar.extractall(into, filter='data')
    for folder in [into, *sorted(p for p in into.rglob('*') if p.is_dir())]:
        if all((folder / f).is_file() for f in FILES):
            return folder
    raise RecognitionError('archive holds no domain.pddl, template.pddl, hyps.dat and '
                           'obs.dat', str(archive))


def domain_name(folder: Path) -> str:
    """The name in ``(define (domain NAME) ...``, or the folder's name."""
    try:
        text = (folder / 'domain.pddl').read_text(errors='replace')
    except OSError:
        return folder.name
    found = re.search(r'\(\s*domain\s+([^\s()]+)', text, re.IGNORECASE)
    return found.group(1).lower() if found else folder.name


def recognise(inst: Instance, settings: RecognitionSettings, pipeline: bool,
              deadline: float | None) -> tuple[int, bool, int, int, int]:
    """(top-ranked goals, real goal among them, |Ψ|, unknown goals, bounded goals)."""
    if pipeline:
        pipe = RecognitionPipeline(inst.task, inst.resources, inst.agent, settings)
        try:
            post = pipe.run(inst.hypotheses, inst.observations, deadline=deadline).posterior
        finally:
            pipe.close()
    else:
        rec = Recognizer(inst.task, inst.hypotheses, beta=settings.beta, method=settings.method,
                         limits=settings.limits, planner=settings.planner, jobs=settings.jobs,
                         tolerance=settings.tolerance)
        try:
            rec.reset(inst.observations)
            post = rec.posterior(deadline=deadline)
        finally:
            rec.close()
    best = max(g.posterior for g in post)
    top = [g for g in post if g.posterior >= best * (1 - TIE)]
    real = inst.real_goal is not None and any(g.goal == inst.real_goal for g in top)
    return (len(top), real, len(post), sum(1 for g in post if g.unknown),
            sum(1 for g in post if g.capped))


def cpu_seconds() -> float:
    """CPU time of this process and its waited-for children so far."""
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(
        resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


ERRORS = (RecognitionError, BeliefModelError, ProfileError, OSError, tarfile.TarError)


def measure(root: Path, path: Path, runs: list[RecognitionSettings], pipeline: bool,
            time_limit: float | None) -> list[Outcome]:
    """One problem, loaded once and recognised by each settings, timed; errors are kept.

    Each outcome's seconds are the loading's plus its own recognition's.
    """
    start, cpu = time.perf_counter(), cpu_seconds()
    level = level_of(path)
    with tempfile.TemporaryDirectory(prefix='cohab-suite-') as tmp:
        folder = path
        try:
            if path.is_file():
                folder = unpacked(path, Path(tmp))
            with reading(False, report=lambda _: None):
                inst = load_instance(folder)
        except ERRORS as err:
            domain = group_of(root, path) or domain_name(folder)
            return [Outcome(str(path), domain, level, time.perf_counter() - start,
                            cpu_seconds() - cpu, str(err), method=s.method) for s in runs]
        domain = group_of(root, path) or domain_name(folder)
        load, load_cpu = time.perf_counter() - start, cpu_seconds() - cpu
        out = []
        for settings in runs:
            begin, begin_cpu = time.perf_counter(), cpu_seconds()
            deadline = None if time_limit is None else time.monotonic() + time_limit - load
            try:
                top, real, goals, unknown, bounded = recognise(inst, settings, pipeline,
                                                               deadline)
                error = ''
            except ERRORS as err:
                top, real, goals, unknown, bounded, error = 0, False, 0, 0, 0, str(err)
            out.append(Outcome(str(path), domain, level,
                               load + time.perf_counter() - begin,
                               load_cpu + cpu_seconds() - begin_cpu, error, top, real, goals,
                               unknown, bounded, settings.method))
    return out


def scores(outs: list[Outcome]) -> tuple[str, str, str]:
    """Q, Q/k and S of the problems done, formatted (dashes if none)."""
    done = [o for o in outs if not o.error]
    if not done:
        return f'{"-":>6}', f'{"-":>6}', f'{"-":>5}'
    q = sum(o.real_in_top for o in done) / len(done)
    qk = sum(1 / o.top for o in done if o.real_in_top) / len(done)
    return f'{q:6.3f}', f'{qk:6.3f}', f'{statistics.fmean(o.top for o in done):5.2f}'


def row(name: str, outs: list[Outcome]) -> str:
    """One line of the table."""
    done = [o for o in outs if not o.error]
    secs = [o.seconds for o in outs]
    q, qk, s = scores(outs)
    cpu = statistics.fmean(o.cpu for o in outs)
    return (f'{name:<28} {len(outs):>5} {q} {qk} {s:>6} {statistics.fmean(secs):8.2f} '
            f'{max(secs):8.2f} {cpu:7.2f} {sum(1 for o in outs if o.error):>5} '
            f'{sum(1 for o in done if o.unknown_goals):>7} '
            f'{sum(1 for o in done if o.bounded_goals):>7}')


def table(outs: list[Outcome], by_level: bool) -> str:
    """The per-domain (and per-level) table and the overall line."""
    lines = [f'{"domain":<28} {"n":>5} {"Q":>6} {"Q/k":>6} {"S":>6} {"mean s":>8} '
             f'{"max s":>8} {"cpu s":>7} {"fail":>5} {"unknown":>7} {"bounded":>7}']
    for domain in sorted({o.domain for o in outs}):
        mine = [o for o in outs if o.domain == domain]
        lines.append(row(domain, mine))
        if by_level:
            for level in sorted({o.level for o in mine}, key=lambda v: (not v.isdigit(),
                                                                        int(v) if v.isdigit()
                                                                        else 0)):
                lines.append(row(f'  {level} %', [o for o in mine if o.level == level]))
    lines.append(row('all', outs))
    return '\n'.join(lines)


SIDE_METHODS = ('exact', 'fast', 'landmarks')


def side_cells(outs: list[Outcome], unknown: bool) -> str:
    """Q, S, mean s, max s, failures (and unknown) of one method's outcomes."""
    q, _, s = scores(outs)
    secs = [o.seconds for o in outs]
    cells = (f'{q} {s} {statistics.fmean(secs):7.2f} {max(secs):7.2f} '
             f'{sum(1 for o in outs if o.error):>4}')
    if unknown:
        cells += f' {sum(1 for o in outs if not o.error and o.unknown_goals):>4}'
    return cells


def side_table(outs: list[Outcome]) -> str:
    """``--suite``: per domain, n and each method's figures side by side; then ``all``."""
    names = [m for m in SIDE_METHODS if any(o.method == m for o in outs)]
    head = f'{"domain":<20} {"n":>4}'
    sub = f'{"":<20} {"":>4}'
    for m in names:
        width = 38 if m == 'exact' else 33
        head += ' | ' + m.ljust(width)
        sub += ' | ' + f'{"Q":>6} {"S":>5} {"mean s":>7} {"max s":>7} {"fail":>4}' + (
            f' {"unk":>4}' if m == 'exact' else '')
    lines = [head.rstrip(), sub]
    groups = [(d, [o for o in outs if o.domain == d]) for d in sorted({o.domain for o in outs})]
    for name, mine in [*groups, ('all', outs)]:
        n = len({o.path for o in mine})
        line = f'{name:<20} {n:>4}'
        for m in names:
            line += ' | ' + side_cells([o for o in mine if o.method == m], m == 'exact')
        lines.append(line)
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the suite, print the table; exit 2 if DIR holds no problem."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('dir', type=Path, nargs='?')
    parser.add_argument('--suite', type=Path, default=None, metavar='DIR',
                        help='exact, fast and landmarks side by side on DIR')
    parser.add_argument('--jobs', type=int, default=None,
                        help=f'goals in parallel, 1..{MAX_JOBS} (default 1; --suite: 2)')
    parser.add_argument('--planner', choices=PLANNERS, default=DEFAULT_PLANNER)
    parser.add_argument('--method', choices=METHODS, default='exact')
    parser.add_argument('--search-seconds', type=float, default=DEFAULT_LIMITS.max_seconds,
                        help='time limit of one search (default %(default)s)')
    parser.add_argument('--time-limit', type=float, default=30.0,
                        help='time limit of one problem, loading included (default '
                             '%(default)s; 0: none)')
    parser.add_argument('--tolerance', type=float, default=DEFAULT_TOLERANCE)
    parser.add_argument('--beta', type=float, default=1.0)
    parser.add_argument('--by-level', action='store_true', help='also a row per level')
    parser.add_argument('--pipeline', action='store_true',
                        help='also predict plans and profiles, as recognize does')
    parser.add_argument('--progress', action='store_true', help='a line per problem (stderr)')
    parser.add_argument('--json', type=Path, default=None, help='write every outcome here')
    args = parser.parse_args(argv)
    root = args.suite if args.suite is not None else args.dir
    if root is None:
        parser.error('give DIR or --suite DIR')
    jobs = args.jobs if args.jobs is not None else (2 if args.suite is not None else 1)
    if not 1 <= jobs <= MAX_JOBS:
        parser.error(f'--jobs must be in 1..{MAX_JOBS}')
    if not 0.01 <= args.search_seconds <= MAX_SEARCH_SECONDS:
        parser.error(f'--search-seconds must be in 0.01..{MAX_SEARCH_SECONDS:g}')
    if not 0 <= args.time_limit <= 86400:
        parser.error('--time-limit must be in 0..86400')
    methods = SIDE_METHODS if args.suite is not None else (args.method,)
    try:
        runs = [RecognitionSettings(method=m, beta=args.beta, planner=args.planner, jobs=jobs,
                                    search_seconds=args.search_seconds,
                                    tolerance=args.tolerance) for m in methods]
    except RecognitionError as err:
        parser.error(str(err))
    found = list(problems(root)) if root.exists() else []
    if not found:
        print(f'recognition_suite: {root}: no benchmark instance', file=sys.stderr)
        return 2
    print(f'{len(found)} problems, method {", ".join(methods)}, planner {args.planner}, jobs '
          f'{jobs}, search limit {args.search_seconds:g} s, problem limit '
          f'{args.time_limit:g} s' + (', with predictions' if args.pipeline else ''),
          flush=True)
    outs: list[Outcome] = []
    for path in found:
        for out in measure(root, path, runs, args.pipeline, args.time_limit or None):
            if out.error:
                print(f'recognition_suite: {path} ({out.method}): {out.error}', file=sys.stderr)
            elif args.progress:
                print(f'{path} ({out.method}): top {out.top} of {out.goals}, real goal '
                      f'{"in" if out.real_in_top else "out"}, {out.unknown_goals} unknown, '
                      f'{out.bounded_goals} bounded, {out.seconds:.2f} s', file=sys.stderr,
                      flush=True)
            outs.append(out)
    print(side_table(outs) if args.suite is not None else table(outs, args.by_level))
    if args.json is not None:
        args.json.write_text(json.dumps([asdict(o) for o in outs], indent=1))
    return 0


if __name__ == '__main__':
    sys.exit(main())
