"""Planner benchmark: solve times to proven optimality on the scaled USAR scenario.

    ./cohab python bench/planner.py                       # curves, both encodings
    ./cohab python bench/planner.py --horizon 16 --medkits 2 [--vs-highs]

One case prints details and, as its last line, ``cpsat_ms=X`` (median over ``--repeats``
solves with the default state-graph encoding by one Planner: the first solve of a task
builds its transition graph, later ones reuse it as the node does on a profile update),
or with ``--vs-highs`` ``cpsat_ms=X highs_ms=Y ratio=Z`` where Y is the median HiGHS time
on the paper's factored MIP of the same instance (``highs_factored.py``) and Z = Y / X.
Times include model building, not PDDL grounding.
"""

from __future__ import annotations

import argparse
import statistics

from cohab_planner.factored import build
from cohab_planner.problem import PlanningProblem
from cohab_planner.random_tasks import usar_problem
from cohab_planner.result import PlanResult
from cohab_planner.solve import Planner
from cohab_planner.stategraph import ModelSize

HORIZONS = (10, 16, 20, 30, 40, 50, 60)
MEDKITS = (2, 4, 6, 8)


def stategraph_times(problem: PlanningProblem,
                     repeats: int) -> tuple[list[float], ModelSize, PlanResult]:
    """Solve ``repeats`` times with a new Planner; seconds per solve, sizes, last result."""
    planner = Planner()
    times, sizes, result = [], [], None
    for _ in range(repeats):
        result = planner.solve(problem, encoding='stategraph', sizes=sizes)
        times.append(result.seconds)
    return times, sizes[-1], result


def factored_time(problem: PlanningProblem, limit: float) -> tuple[float, str, int]:
    """One solve with the factored encoding: seconds, status, model variables."""
    result = Planner().solve(problem, encoding='factored', time_limit=limit, workers=2)
    return result.seconds, result.status, len(build(problem).model.proto.variables)


def curves(args: argparse.Namespace) -> None:
    """The table: T x medkits, both encodings, model sizes."""
    print(f'{"M":>2} {"T":>3} | {"sg cold":>8} {"sg med":>7} {"states":>6} {"edges":>6} '
          f'{"vars":>4} | {"fact ms":>8} {"status":>8} {"vars":>6} | objective')
    for medkits in MEDKITS:
        for horizon in HORIZONS:
            problem = usar_problem(horizon, medkits, args.behaviour)
            times, size, result = stategraph_times(problem, args.repeats)
            line = (f'{medkits:>2} {horizon:>3} | {times[0] * 1e3:8.1f} '
                    f'{statistics.median(times) * 1e3:7.1f} {size.states:>6} {size.edges:>6} '
                    f'{size.variables:>4} | ')
            if horizon <= args.factored_max_horizon:
                seconds, status, variables = factored_time(problem, args.factored_limit)
                line += f'{seconds * 1e3:8.1f} {status:>8} {variables:>6} | '
            else:
                line += f'{"-":>8} {"-":>8} {"-":>6} | '
            print(line + f'{result.objective:.4g} {result.status}', flush=True)


def one(args: argparse.Namespace) -> None:
    """One case, with the machine-readable last line."""
    problem = usar_problem(args.horizon, args.medkits, args.behaviour)
    times, size, result = stategraph_times(problem, args.repeats)
    cpsat_ms = statistics.median(times) * 1e3
    print(f'stategraph: {result.status} objective={result.objective:.6g} '
          f'cold={times[0] * 1e3:.1f}ms median={cpsat_ms:.1f}ms states={size.states} '
          f'edges={size.edges} vars={size.variables} rounds={size.rounds}')
    if not args.vs_highs:
        print(f'cpsat_ms={cpsat_ms:.2f}')
        return
    from highs_factored import solve_highs
    highs = [solve_highs(problem, args.highs_limit) for _ in range(args.highs_repeats)]
    for h in highs:
        same = abs(h.objective - result.objective) <= 1e-6
        print(f'highs: {h.status} objective={h.objective:.6g} ({"=" if same else "!="} '
              f'cohab) {h.seconds * 1e3:.0f}ms cols={h.columns} rows={h.rows}', flush=True)
    highs_ms = statistics.median(h.seconds for h in highs) * 1e3
    if any(h.status != 'OPTIMAL' for h in highs):
        print(f'note: HiGHS hit the {args.highs_limit} s limit; highs_ms is a lower bound')
    print(f'cpsat_ms={cpsat_ms:.2f} highs_ms={highs_ms:.1f} ratio={highs_ms / cpsat_ms:.1f}')


def main() -> None:
    """Parse the command line and run the curves or one case."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--horizon', type=int)
    parser.add_argument('--medkits', type=int, default=2)
    parser.add_argument('--behaviour', default='compromise')
    parser.add_argument('--repeats', type=int, default=7)
    parser.add_argument('--vs-highs', action='store_true')
    parser.add_argument('--highs-repeats', type=int, default=5)
    parser.add_argument('--highs-limit', type=float, default=300.0)
    parser.add_argument('--factored-max-horizon', type=int, default=30)
    parser.add_argument('--factored-limit', type=float, default=10.0)
    args = parser.parse_args()
    if args.repeats < 5 or args.highs_repeats < 1:
        parser.error('--repeats must be >= 5 and --highs-repeats >= 1')
    if args.horizon is None:
        curves(args)
    else:
        one(args)


if __name__ == '__main__':
    main()
