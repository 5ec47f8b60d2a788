"""Planner benchmark: solve times to proven optimality, scaled USAR and generated buildings.

    ./cohab python bench/planner.py                       # curves, both encodings
    ./cohab python bench/planner.py --horizon 16 --medkits 2 [--vs-highs]
    ./cohab python bench/planner.py --world building --rooms 36 --resources 10 --humans 3 \
        --horizon 40 [--behaviour negotiation] [--updates 10]
    ./cohab python bench/planner.py --world building --curves   # sizes x T, both encodings

Buildings (``cohab_core.building``, profiles from the humans' plans: ``building_world.py``):
one case prints, per encoding, the cold solve (first of the task: graph exploration, model
building) and the median and max of ``--updates`` re-plans, each on a profile update (every
human one step further, the previous plan as hint, as the planner node does), with status
and model size; then what ``auto`` predicted (``cohab_planner.estimate``) and chose, and
as its last line ``replan_ms=X`` (median re-plan with ``auto``). ``--curves`` prints one
line per (size, T) with both encodings and marks where ``auto``'s choice and the faster
encoding differ. Times are wall-clock; ``cpu`` is the process time (the machine is shared).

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
import time
from dataclasses import dataclass

from building_world import building_case
from cohab_core.building import BuildingSpec
from cohab_core.plan import PlanResult
from cohab_planner.factored import build
from cohab_planner.problem import PlanningProblem
from cohab_planner.random_tasks import usar_problem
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


# -- generated buildings -----------------------------------------------------------------
BUILDING_SIZES = ((8, 3, 1), (16, 5, 2), (36, 10, 3), (64, 15, 3), (120, 20, 3))
"""(rooms, resources, humans) of ``--curves``: 15, 29, 60, 106, 209 locations."""
BUILDING_HORIZONS = (20, 40, 60)


@dataclass
class Run:
    """One encoding on one case: cold solve, re-plans, sizes."""

    encoding: str
    cold: float
    replans: list[float]
    cpu: list[float]
    status: str
    objective: float
    edges: int | None = None
    states: int | None = None

    @property
    def median(self) -> float:
        """Median re-plan seconds."""
        return statistics.median(self.replans)


def run_building(case, encoding: str, updates: int, limit: float) -> Run:
    """A cold solve, then ``updates`` re-plans on profile updates, with one Planner."""
    planner = Planner()
    sizes: list[ModelSize] = []
    start = time.perf_counter()
    first = planner.solve(case.problem(0), encoding=encoding, time_limit=limit, sizes=sizes)
    cold = time.perf_counter() - start
    replans, cpu, last, statuses = [], [], first, {first.status}
    for update in range(1, updates + 1):
        problem = case.problem(update)
        start, clock = time.perf_counter(), time.process_time()
        result = planner.solve(problem, encoding=encoding, time_limit=limit,
                               hint=last if last.solved else None, sizes=sizes)
        replans.append(time.perf_counter() - start)
        cpu.append(time.process_time() - clock)
        statuses.add(result.status)
        last = result
    status = '/'.join(sorted(statuses))
    run = Run(encoding, cold, replans, cpu, status, last.objective)
    if sizes:
        run.states, run.edges = sizes[-1].states, sizes[-1].edges
    return run


def building_line(case, runs: dict[str, Run], choice) -> str:
    """One line of the curves: size, T, both encodings, auto's prediction."""
    sg, fa = runs['stategraph'], runs['factored']
    faster = min(runs.values(), key=lambda r: (not r.status.startswith('OPTIMAL') or
                                                '/' in r.status, r.median)).encoding
    mark = '' if choice.encoding == faster else ' <- auto differs'
    spec = case.building.spec
    return (f'{case.locations:>4} {spec.resources:>3} {spec.humans:>2} {case.horizon:>3} | '
            f'{sg.cold * 1e3:8.1f} {sg.median * 1e3:8.1f} {sg.status:>8} {sg.states or 0:>6} | '
            f'{fa.cold * 1e3:8.1f} {fa.median * 1e3:8.1f} {fa.status:>8} | '
            f'{choice.encoding:>10} {choice.stategraph_s * 1e3:8.1f} '
            f'{choice.factored_s * 1e3:8.1f} | {faster}{mark}')


def building_curves(args: argparse.Namespace) -> None:
    """Sizes x T, both encodings: where the faster encoding and auto's choice switch."""
    print(f'{"loc":>4} {"K":>3} {"H":>2} {"T":>3} | {"sg cold":>8} {"sg med":>8} '
          f'{"status":>8} {"states":>6} | {"fa cold":>8} {"fa med":>8} {"status":>8} | '
          f'{"auto":>10} {"pred sg":>8} {"pred fa":>8} | faster (ms, median of '
          f'{args.updates} re-plans)')
    for rooms, resources, humans in BUILDING_SIZES:
        for horizon in BUILDING_HORIZONS:
            case = building_case(BuildingSpec(rooms, resources, humans, args.seed), horizon,
                                 args.behaviour)
            runs = {'stategraph': run_building(case, 'stategraph', args.updates,
                                               args.factored_limit),
                    'factored': run_building(case, 'factored', min(args.updates, 2),
                                             args.factored_limit)}
            planner = Planner()
            planner.solve(case.problem(0), time_limit=args.factored_limit)
            print(building_line(case, runs, planner.last_choice), flush=True)


def building_one(args: argparse.Namespace) -> None:
    """One building case, every encoding, and the machine-readable last line."""
    spec = BuildingSpec(args.rooms, args.resources, args.humans, args.seed)
    start = time.perf_counter()
    case = building_case(spec, args.horizon, args.behaviour)
    medkits, tools, doors = spec.kinds
    print(f'{spec.name}: {case.locations} locations, {spec.resources} resources ({medkits} '
          f'medkits, {tools} tools, {doors} doors), {spec.humans} humans, T = {args.horizon}, '
          f'{args.behaviour}; {len(case.task.operators)} operators, '
          f'{len(case.task.facts)} facts (generated and grounded in '
          f'{time.perf_counter() - start:.1f} s)')
    print(f'{"encoding":>10} {"cold ms":>9} {"median ms":>9} {"max ms":>8} {"cpu ms":>7} '
          f'{"status":>16} {"states":>6} {"edge-steps":>10} objective')
    encodings = ['auto', 'stategraph'] + (['factored'] if not args.no_factored else [])
    runs = {}
    for encoding in encodings:
        run = runs[encoding] = run_building(case, encoding, args.updates, args.time_limit)
        print(f'{encoding:>10} {run.cold * 1e3:9.1f} {run.median * 1e3:9.1f} '
              f'{max(run.replans) * 1e3:8.1f} {statistics.median(run.cpu) * 1e3:7.1f} '
              f'{run.status:>16} {run.states or 0:>6} {run.edges or 0:>10} '
              f'{run.objective:.6g}', flush=True)
    planner = Planner()
    planner.solve(case.problem(0), time_limit=args.time_limit)
    choice = planner.last_choice
    print(f'auto: {choice.encoding} (predicted: state graph {choice.stategraph_s * 1e3:.1f} ms, '
          f'factored {choice.factored_s * 1e3:.1f} ms; |E| = {choice.edges})')
    print(f'replan_ms={runs["auto"].median * 1e3:.1f}')


def main() -> None:
    """Parse the command line and run the curves or one case."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--world', choices=('usar', 'building'), default='usar')
    parser.add_argument('--rooms', type=int, default=36)
    parser.add_argument('--resources', type=int, default=10)
    parser.add_argument('--humans', type=int, default=3)
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--updates', type=int, default=10,
                        help='re-plans on profile updates per encoding (building)')
    parser.add_argument('--time-limit', type=float, default=30.0,
                        help='seconds per solve (building)')
    parser.add_argument('--no-factored', action='store_true',
                        help='building: skip the factored encoding')
    parser.add_argument('--curves', action='store_true', help='building: sizes x T')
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
    if args.world == 'building':
        if not 1 <= args.updates <= 1000:
            parser.error('--updates must be in 1..1000')
        if args.curves:
            building_curves(args)
            return
        if args.horizon is None:
            parser.error('--world building needs --horizon T (or --curves)')
        building_one(args)
        return
    if args.horizon is None:
        curves(args)
    else:
        one(args)


if __name__ == '__main__':
    main()
