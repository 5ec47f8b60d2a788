"""Goal recognition on a folder of benchmark-format instances (Ramirez & Geffner's suite).

Every folder under DIR holding domain.pddl, template.pddl, hyps.dat, obs.dat (and
real_hyp.dat) is one problem, and so is every ``.tar.bz2`` / ``.tar.gz`` / ``.tar``
archive holding them (the public suite's form; unpacked to a temporary folder). Each
problem is loaded, grounded and recognised from scratch (``Recognizer``: the posterior
over Ψ after θ; ``--pipeline`` adds the predicted plans and profiles of ``recognize``),
one problem at a time, ``--jobs`` goals of it in parallel. Printed per domain (the
first folder under DIR, unless that is an observability level, else the PDDL domain's
name) and overall:

- Q: share of the problems whose real goal is among the top-ranked goals (the goals of
  maximal posterior; a tie counts as in); Q/k counts a tie of k goals as 1/k;
- S: mean number of top-ranked goals;
- mean and max seconds per problem (load, grounding and recognition), and the mean CPU
  seconds of this process and its finished subprocesses (FD searches; the workers of
  ``--jobs`` > 1 are not counted, so it means most with ``--jobs 1``);
- fail: problems refused or failed (each one's error goes to stderr); unknown: problems
  with a goal whose costs a search left unknown (its time limit, ``--search-seconds``).

    ./cohab python bench/recognition_suite.py DIR [--jobs N] [--planner auto|internal|fd]
        [--method exact|fast] [--search-seconds S] [--beta B] [--by-level] [--pipeline]
        [--progress] [--json FILE]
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
from cohab_recognition.benchmark import load_instance
from cohab_recognition.costs import DEFAULT_PLANNER, MAX_JOBS, PLANNERS
from cohab_recognition.pipeline import RecognitionPipeline, RecognitionSettings
from cohab_recognition.recognizer import METHODS, Recognizer
from cohab_recognition.search import DEFAULT_LIMITS, MAX_SEARCH_SECONDS

FILES = ('domain.pddl', 'template.pddl', 'hyps.dat', 'obs.dat')
ARCHIVES = ('.tar.bz2', '.tar.gz', '.tgz', '.tar')
TIE = 1e-9
"""Relative gap under which two posteriors count as tied at the top."""


@dataclass
class Outcome:
    """What one problem gave."""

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
    found = re.search(r'_(\d{1,3}|full)_\d+(?:\.tar\.\w+|\.tgz|\.tar)?$', path.name)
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


def run_one(folder: Path, settings: RecognitionSettings, pipeline: bool) -> tuple[int, bool,
                                                                                  int, int]:
    """Recognise one instance: (top-ranked goals, real goal among them, |Ψ|, unknown goals)."""
    inst = load_instance(folder)
    if pipeline:
        pipe = RecognitionPipeline(inst.task, inst.resources, inst.agent, settings)
        try:
            post = pipe.run(inst.hypotheses, inst.observations).posterior
        finally:
            pipe.close()
    else:
        rec = Recognizer(inst.task, inst.hypotheses, beta=settings.beta, method=settings.method,
                         limits=settings.limits, planner=settings.planner, jobs=settings.jobs)
        try:
            rec.reset(inst.observations)
            post = rec.posterior()
        finally:
            rec.close()
    best = max(g.posterior for g in post)
    top = [g for g in post if g.posterior >= best * (1 - TIE)]
    real = inst.real_goal is not None and any(g.goal == inst.real_goal for g in top)
    return len(top), real, len(post), sum(1 for g in post if not g.complete)


def cpu_seconds() -> float:
    """CPU time of this process and its waited-for children so far."""
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(
        resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def measure(root: Path, path: Path, settings: RecognitionSettings, pipeline: bool) -> Outcome:
    """One problem, timed; errors are kept, never raised."""
    start, cpu = time.perf_counter(), cpu_seconds()
    level = level_of(path)
    with tempfile.TemporaryDirectory(prefix='cohab-suite-') as tmp:
        folder = path
        try:
            if path.is_file():
                folder = unpacked(path, Path(tmp))
            top, real, goals, unknown = run_one(folder, settings, pipeline)
        except (RecognitionError, BeliefModelError, ProfileError, OSError,
                tarfile.TarError) as err:
            domain = group_of(root, path) or domain_name(folder)
            return Outcome(str(path), domain, level, time.perf_counter() - start,
                           cpu_seconds() - cpu, str(err))
        domain = group_of(root, path) or domain_name(folder)
    return Outcome(str(path), domain, level, time.perf_counter() - start, cpu_seconds() - cpu,
                   '', top, real, goals, unknown)


def row(name: str, outs: list[Outcome]) -> str:
    """One line of the table."""
    done = [o for o in outs if not o.error]
    secs = [o.seconds for o in outs]
    if done:
        q = sum(o.real_in_top for o in done) / len(done)
        qk = sum(1 / o.top for o in done if o.real_in_top) / len(done)
        s = statistics.fmean(o.top for o in done)
        stats = f'{q:6.3f} {qk:6.3f} {s:6.2f}'
    else:
        stats = f'{"-":>6} {"-":>6} {"-":>6}'
    cpu = statistics.fmean(o.cpu for o in outs)
    return (f'{name:<28} {len(outs):>5} {stats} {statistics.fmean(secs):8.2f} {max(secs):8.2f} '
            f'{cpu:7.2f} {sum(1 for o in outs if o.error):>5} '
            f'{sum(1 for o in done if o.unknown_goals):>7}')


def table(outs: list[Outcome], by_level: bool) -> str:
    """The per-domain (and per-level) table and the overall line."""
    lines = [f'{"domain":<28} {"n":>5} {"Q":>6} {"Q/k":>6} {"S":>6} {"mean s":>8} '
             f'{"max s":>8} {"cpu s":>7} {"fail":>5} {"unknown":>7}']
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


def main(argv: list[str] | None = None) -> int:
    """Run the suite, print the table; exit 2 if DIR holds no problem."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('dir', type=Path)
    parser.add_argument('--jobs', type=int, default=1, help=f'goals in parallel, 1..{MAX_JOBS}')
    parser.add_argument('--planner', choices=PLANNERS, default=DEFAULT_PLANNER)
    parser.add_argument('--method', choices=METHODS, default='exact')
    parser.add_argument('--search-seconds', type=float, default=DEFAULT_LIMITS.max_seconds,
                        help='time limit of one search (default %(default)s)')
    parser.add_argument('--beta', type=float, default=1.0)
    parser.add_argument('--by-level', action='store_true', help='also a row per level')
    parser.add_argument('--pipeline', action='store_true',
                        help='also predict plans and profiles, as recognize does')
    parser.add_argument('--progress', action='store_true', help='a line per problem (stderr)')
    parser.add_argument('--json', type=Path, default=None, help='write every outcome here')
    args = parser.parse_args(argv)
    if not 1 <= args.jobs <= MAX_JOBS:
        parser.error(f'--jobs must be in 1..{MAX_JOBS}')
    if not 0.01 <= args.search_seconds <= MAX_SEARCH_SECONDS:
        parser.error(f'--search-seconds must be in 0.01..{MAX_SEARCH_SECONDS:g}')
    try:
        settings = RecognitionSettings(method=args.method, beta=args.beta, planner=args.planner,
                                       jobs=args.jobs, search_seconds=args.search_seconds)
    except RecognitionError as err:
        parser.error(str(err))
    found = list(problems(args.dir)) if args.dir.exists() else []
    if not found:
        print(f'recognition_suite: {args.dir}: no benchmark instance', file=sys.stderr)
        return 2
    print(f'{len(found)} problems, method {args.method}, planner {args.planner}, jobs '
          f'{args.jobs}, search limit {args.search_seconds:g} s'
          + (', with predictions' if args.pipeline else ''), flush=True)
    outs = []
    for path in found:
        out = measure(args.dir, path, settings, args.pipeline)
        if out.error:
            print(f'recognition_suite: {path}: {out.error}', file=sys.stderr)
        elif args.progress:
            print(f'{path}: top {out.top} of {out.goals}, real goal '
                  f'{"in" if out.real_in_top else "out"}, {out.unknown_goals} unknown, '
                  f'{out.seconds:.2f} s', file=sys.stderr, flush=True)
        outs.append(out)
    print(table(outs, args.by_level))
    if args.json is not None:
        args.json.write_text(json.dumps([asdict(o) for o in outs], indent=1))
    return 0


if __name__ == '__main__':
    sys.exit(main())
