"""``recognize DIR``: goal recognition on a benchmark-format instance (sections 2.2, 2.3).

::

    recognize DIR [--method exact|fast|landmarks] [--beta B] [--json]
                  [--max-plans N] [--likelihood spread|goal|length] [--plot FILE.png]
                  [--strict] [--planner auto|internal|fd|fd-pdb] [--jobs N]
                  [--search-seconds S] [--time-limit S] [--tolerance E]

DIR holds domain.pddl, template.pddl (``<HYPOTHESIS>`` in the goal), hyps.dat, obs.dat
and optionally real_hyp.dat and resources.yaml (see ``benchmark``). The text output
ranks the posterior, lists the predicted plans and the profiles, and the real goal's
rank; ``--json`` prints one object with ``goals`` (each ``goal``, ``posterior``, ...),
``real_goal_rank`` (int or null), ``profiles`` and ``seconds``. Infinite costs are
``null`` in JSON. A goal whose costs a search left unknown (``--search-seconds``) has
``"unknown": true`` and ``lower_bounds`` for its unknown costs (``unknown_goals`` counts
them); the text report marks it ``?`` and its costs ``>=N``. ``--planner`` chooses the
search backend of the exact method, ``--jobs`` how many goals are searched in parallel.
``--time-limit S`` bounds the whole command: reading and grounding run to their end, the
searches get what is left (past it their goals are unknown, their predictions empty).
``--tolerance E`` caps the exact method's G+θ searches (``costs.ExactCosts``): a goal
left at a bound is ``"bounded": true`` and marked ``<``. Long work prints its stages on
stderr (``progress``).
``--plot FILE.png`` also draws the posterior (bars, the real goal in its own colour) and
the profiles (heat strips) into a PNG (``cohab_viz.plots.recognition_figure``).
Bad input: a ``file:line:`` message on stderr and exit code 2; so is a ``--plot`` whose folder
is missing or not writable, checked before any work.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from cohab_core.errors import BeliefModelError, ProfileError, RecognitionError
from cohab_core.profile import ProfileKind, ProfileSet
from cohab_core.quirks import reading
from cohab_core.search import DEFAULT_LIMITS
from cohab_core.task import goal_name
from cohab_viz.plots import plot_path_problem, recognition_figure

from . import pipeline as pipelines
from .benchmark import load_instance
from .costs import DEFAULT_PLANNER, DEFAULT_TOLERANCE, MAX_JOBS, PLANNERS
from .pipeline import (
    DEFAULT_MAX_PLANS,
    RecognitionOutput,
    RecognitionPipeline,
    RecognitionSettings,
)
from .prediction import DEFAULT_LIKELIHOOD, LIKELIHOODS
from .progress import Progress
from .recognizer import METHODS, GoalPosterior

EXIT_INPUT = 2
EXIT_INTERRUPTED = 130
MAX_TIME_LIMIT = 86400.0
"""The largest --time-limit (a day)."""


def _number(value: float) -> float | None:
    return None if math.isinf(value) or math.isnan(value) else value


def profiles_json(profiles: ProfileSet) -> dict:
    """A ProfileSet as plain JSON data."""
    return {'origin_step': profiles.origin_step, 'length': profiles.length,
            'profiles': [{'resource': p.resource, 'kind': p.kind.name.lower(),
                          'fluent': str(p.fluent) if p.fluent else None,
                          'values': list(p.values), 'source_agent': p.source_agent,
                          'priority': p.priority, 'zero_conflict': p.zero_conflict}
                         for p in profiles.profiles]}


def to_json(out: RecognitionOutput, real_rank: int | None, real_name: str | None,
            seconds: float) -> dict:
    """The ``--json`` object."""
    ranked = out.ranked()
    return {
        'goals': [goal_json(g) for g in ranked],
        'unknown_goals': sum(1 for g in ranked if g.unknown),
        'real_goal': real_name,
        'real_goal_rank': real_rank,
        'predictions': [{'goal': p.name, 'posterior': p.posterior,
                         'plans': [{'weight': pl.weight, 'actions': list(pl.labels)}
                                   for pl in p.plans]}
                        for p in out.predictions if p.plans],
        'profiles': profiles_json(out.profiles),
        'observations': out.observation_count,
        'method': out.method,
        'beta': out.beta,
        'seconds': seconds,
    }


def goal_json(g: GoalPosterior) -> dict:
    """One goal of the ``--json`` ranking; unknown costs are null, their bounds aside.

    A goal the tolerance capped has ``"bounded": true`` (its posterior is an upper bound);
    the landmarks method adds ``completion`` and ``uniqueness`` and has null costs.
    """
    out = {'goal': g.name, 'posterior': g.posterior, 'prior': g.prior,
           'likelihood': g.likelihood,
           'cost_plus': _number(g.cost_plus) if g.plus_known else None,
           'cost_minus': _number(g.cost_minus) if g.minus_known else None,
           'complete': g.complete, 'unknown': g.unknown, 'bounded': g.capped}
    if g.completion is not None:
        out['completion'] = g.completion
        out['uniqueness'] = g.uniqueness
    if not g.complete:
        out['lower_bounds'] = {k: v for k, v, known in (('cost_plus', g.cost_plus, g.plus_known),
                                                        ('cost_minus', g.cost_minus,
                                                         g.minus_known)) if not known}
    return out


def _cost(value: float, known: bool = True) -> str:
    if not known:
        return f'>={value:g}'
    return 'inf' if math.isinf(value) else f'{value:g}'


def to_text(out: RecognitionOutput, real_rank: int | None, real_name: str | None,
            seconds: float) -> str:
    """The human-readable report."""
    landmarks = out.method == 'landmarks'
    head = '  h_uniq    h_gc' if landmarks else '   C(G+θ)  C(G−θ)'
    lines = [f'{out.observation_count} observation(s), method {out.method}, '
             f'beta {out.beta:g}', '', f'rank  posterior{head}  goal']
    for i, g in enumerate(out.ranked(), start=1):
        mark = '?' if g.unknown else '<' if g.capped else ' '
        if landmarks:
            columns = f'{g.uniqueness or 0.0:>8.3f}  {g.completion or 0.0:>6.3f}'
        else:
            columns = (f'{_cost(g.cost_plus, g.plus_known):>7}  '
                       f'{_cost(g.cost_minus, g.minus_known):>6}')
        lines.append(f'{i:>4}{mark} {g.posterior:9.4f}  {columns}  {g.name}')
    unknown = sum(1 for g in out.posterior if g.unknown)
    if unknown:
        lines.append(f'  ? {unknown} goal(s) unknown: a search hit its time limit; their '
                     'P(θ|G) takes Δ = 0 within the proven bounds')
    capped = sum(1 for g in out.posterior if g.capped)
    if capped:
        lines.append(f'  < {capped} goal(s) bounded: C(G+θ) searched up to the tolerance; '
                     'their posterior is an upper bound, below the tolerance of the best')
    lines += ['', 'predicted plans (from now; weight l(π)):']
    for p in sorted(out.predictions, key=lambda p: -p.posterior):
        for pl in p.plans:
            if pl.weight > 0:
                lines.append(f'  {pl.weight:.4f}  {p.name}:')
                lines.append('          ' + (' '.join(pl.labels) or '(goal holds: no action)'))
    lines += ['', f'profiles (origin step {out.profiles.origin_step}; values for t = 0, 1, ...):']
    if not out.profiles.profiles:
        lines.append('  none (no resources.yaml: Λ is empty)')
    for prof in out.profiles.profiles:
        if prof.kind is ProfileKind.FLUENT and not any(prof.values):
            continue
        what = 'usage' if prof.kind is ProfileKind.USAGE else str(prof.fluent)
        lines.append(f'  {prof.resource:<6} {what:<28} ' +
                     ' '.join(f'{v:.2f}' for v in prof.values))
    lines.append('')
    if real_name is not None:
        lines.append(f'real goal {real_name}: rank {real_rank} of {len(out.posterior)}')
    lines.append(f'{seconds:.3f} s')
    return '\n'.join(lines)


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    """Command-line options."""
    parser = argparse.ArgumentParser(prog='recognize', description=__doc__.splitlines()[0])
    parser.add_argument('dir', help='benchmark-format instance folder')
    parser.add_argument('--method', choices=METHODS, default='exact')
    parser.add_argument('--beta', type=float, default=1.0, help='β of P(θ|G) (default 1)')
    parser.add_argument('--json', action='store_true', help='print one JSON object')
    parser.add_argument('--max-plans', type=int, default=DEFAULT_MAX_PLANS,
                        help='optimal plans kept per goal (default %(default)s)')
    parser.add_argument('--likelihood', choices=LIKELIHOODS, default=DEFAULT_LIKELIHOOD,
                        help='plan likelihood l(π) (default %(default)s)')
    parser.add_argument('--plot', default=None, metavar='FILE.png',
                        help='also draw the posterior and the profiles into the PNG FILE.png')
    parser.add_argument('--strict', action='store_true',
                        help='PDDL quirks are errors, not warnings')
    parser.add_argument('--planner', choices=PLANNERS, default=DEFAULT_PLANNER,
                        help='search backend of the exact method (default %(default)s)')
    parser.add_argument('--jobs', type=int, default=1,
                        help=f'goals searched in parallel, 1..{MAX_JOBS} (default 1)')
    parser.add_argument('--search-seconds', type=float, default=DEFAULT_LIMITS.max_seconds,
                        help='time limit of one search (default %(default)g)')
    parser.add_argument('--time-limit', type=float, default=None, metavar='S',
                        help='time limit of the whole command, loading included (0 < S <= '
                             f'{MAX_TIME_LIMIT:g}; default none): searches still to run '
                             'then leave their goals unknown')
    parser.add_argument('--tolerance', type=float, default=DEFAULT_TOLERANCE,
                        help='posterior tolerance of the exact method, [0, 0.5) (default '
                             '%(default)g; 0: every search to the end)')
    args = parser.parse_args(argv)
    if args.time_limit is not None and not 0 < args.time_limit <= MAX_TIME_LIMIT:
        parser.error(f'--time-limit {args.time_limit:g}: must be in (0, {MAX_TIME_LIMIT:g}] s')
    return args


def plot(out: RecognitionOutput, path: str, instance: str, real_rank: int | None,
         real_name: str | None) -> None:
    """The posterior and the profiles as a PNG (OSError if it cannot be written)."""
    title = (f'{instance}: {out.observation_count} observation(s), method {out.method}, '
             f'beta {out.beta:g}')
    if real_name is not None:
        title += f'; real goal rank {real_rank} of {len(out.posterior)}'
    recognition_figure([(g.name, g.posterior) for g in out.ranked()], out.profiles, path,
                       real_goal=real_name, title=title)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; the exit code: 0, 2 bad input, 1 no figure written, 130 interrupted.

    Ctrl-C prints one line, ``recognize: interrupted``.
    """
    args = parse_args(argv)
    problem = plot_path_problem(args.plot) if args.plot is not None else None
    if problem:
        print(f'recognize: --plot {args.plot}: {problem}', file=sys.stderr)
        return EXIT_INPUT
    start = time.perf_counter()
    deadline = None if args.time_limit is None else time.monotonic() + args.time_limit
    try:
        with Progress('recognize') as progress:
            progress(f'loading {args.dir}')
            with reading(args.strict, report=lambda w: print(w, file=sys.stderr)):
                inst = load_instance(args.dir)
            settings = RecognitionSettings(method=args.method, beta=args.beta,
                                           max_plans_per_goal=args.max_plans,
                                           likelihood=args.likelihood, planner=args.planner,
                                           jobs=args.jobs, search_seconds=args.search_seconds,
                                           tolerance=args.tolerance)
            pipeline = RecognitionPipeline(inst.task, inst.resources, inst.agent, settings)
            try:
                out = pipeline.run(inst.hypotheses, inst.observations, deadline=deadline,
                                   progress=progress)
            finally:
                pipeline.close()
    except (RecognitionError, BeliefModelError, ProfileError) as err:
        print(f'recognize: {err}', file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print('recognize: interrupted', file=sys.stderr)
        return EXIT_INTERRUPTED
    if out.method != args.method:
        print(f'recognize: {out.observation_count} observations, more than the {args.method} '
              f'method takes ({pipelines.MAX_EXACT_OBSERVATIONS}): the posterior is the '
              f"{out.method} method's", file=sys.stderr)
    seconds = time.perf_counter() - start
    real_name = None if inst.real_goal is None else goal_name(inst.real_goal)
    rank = out.rank_of(real_name) if real_name is not None else None
    if args.json:
        print(json.dumps(to_json(out, rank, real_name, seconds)))
    else:
        print(to_text(out, rank, real_name, seconds))
    if args.plot is not None:
        try:
            plot(out, args.plot, Path(args.dir).name, rank, real_name)
        except OSError as err:
            print(f'recognize: --plot {args.plot}: {err}', file=sys.stderr)
            return 1
        print(f'recognize: figure written to {args.plot}', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
