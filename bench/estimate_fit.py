"""Fit ``auto``'s predictions (``cohab_planner.estimate``) to measured solves of both encodings.

    ./cohab python bench/estimate_fit.py [--limit 30] [--world usar|building|both]

Per case (USAR: T = 10..40, 2 and 4 medkits, every behaviour; generated buildings of 9, 15
and 29 locations, T = 20..40, compromise and negotiation) one line: the state graph's cold
solve (with the tracking it needed), a repeated solve (the DP alone), the exploration of the
tracked space and its |E|, then the factored model (``--limit`` seconds). Then the fits:
exploration seconds per edge and DP seconds per (edge, step) as medians over the spaces of
more than 20,000 edges, and ``log t = log A + a log T + b log(|A_R| + |F|) + c [negotiate]``
by least squares over the factored solves that proved optimality, next to the constants in
use and what they predict.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from building_world import building_case
from cohab_core.building import BuildingSpec
from cohab_planner.deadline import Deadline
from cohab_planner.problem import PlanningProblem
from cohab_planner.random_tasks import usar_problem
from cohab_planner.solve import MAX_TIME_LIMIT, Planner
from cohab_planner.timegraph import MAX_STATES, GraphCache, explore

from cohab_planner import estimate

BEHAVIOURS = ('compromise', 'opportunism', 'negotiation')
USAR_HORIZONS = (10, 16, 20, 30, 40)
BUILDINGS = ((4, 3, 1), (8, 3, 1), (16, 5, 2))
"""(rooms, resources, humans): 9, 15 and 29 locations."""
BUILDING_HORIZONS = (20, 30, 40)


@dataclass
class Measured:
    """Both encodings on one case."""

    name: str
    horizon: int
    units: int
    """|A_R| + |F|."""
    negotiate: bool
    stategraph: float
    status: str
    again: float
    edges: int | None
    """|E| of the tracked space (None: the state graph outgrew its bounds)."""
    explore: float
    factored: float
    factored_status: str


def cases(world: str) -> Iterator[tuple[str, PlanningProblem]]:
    """The measured problems."""
    if world in ('usar', 'both'):
        for behaviour in BEHAVIOURS:
            for medkits in (2, 4):
                for horizon in USAR_HORIZONS:
                    yield (f'usar {behaviour} mk{medkits} T{horizon}',
                           usar_problem(horizon, medkits, behaviour))
    if world in ('building', 'both'):
        for rooms, resources, humans in BUILDINGS:
            for behaviour in ('compromise', 'negotiation'):
                for horizon in BUILDING_HORIZONS:
                    case = building_case(BuildingSpec(rooms, resources, humans, 1), horizon,
                                         behaviour)
                    yield f'building{case.locations} {behaviour} T{horizon}', case.problem(0)


def measure(name: str, problem: PlanningProblem, limit: float) -> Measured:
    """Cold and repeated state-graph solves, the tracked exploration, the factored solve."""
    planner = Planner()
    start = time.perf_counter()
    first = planner.solve(problem, encoding='stategraph', time_limit=limit)
    cold = time.perf_counter() - start
    start = time.perf_counter()
    planner.solve(problem, encoding='stategraph', time_limit=limit)
    again = time.perf_counter() - start
    edges, seconds = None, math.nan
    if first.encoding == 'stategraph' and first.status in ('OPTIMAL', 'INFEASIBLE'):
        cache = GraphCache()
        cache.remember(problem, planner.graphs.tracked(problem))
        cache.graph(problem, cache.tracked(problem))
        start = time.perf_counter()
        edges = explore(problem, cache, MAX_STATES, 10**9, Deadline())
        seconds = time.perf_counter() - start
    start = time.perf_counter()
    factored = Planner().solve(problem, encoding='factored', time_limit=limit)
    return Measured(name, problem.horizon, len(problem.operators) + len(problem.task.facts),
                    problem.weights.negotiate, cold, first.status, again, edges, seconds,
                    time.perf_counter() - start, factored.status)


def fit(rows: list[Measured]) -> None:
    """Print the fitted constants next to those in use."""
    large = [r for r in rows if r.edges and r.edges > 20_000 and r.status == 'OPTIMAL']
    if large:
        new = statistics.median(r.explore / r.edges for r in large)
        step = statistics.median(r.again / (r.edges * r.horizon) for r in large)
        print(f'state graph ({len(large)} spaces): {new:.2e} s per new edge (in use '
              f'{estimate.STATEGRAPH_S_PER_NEW_EDGE:.2e}), {step:.2e} s per edge-step (in use '
              f'{estimate.STATEGRAPH_S_PER_EDGE_STEP:.2e})')
    proved = [r for r in rows if r.factored_status == 'OPTIMAL' and r.factored > 0.05]
    if len(proved) < 4:
        print('factored: too few optimal solves to fit')
        return
    x = np.array([[1.0, math.log(r.horizon), math.log(r.units), float(r.negotiate)]
                  for r in proved])
    y = np.array([math.log(r.factored) for r in proved])
    (log_a, a, b, c), *_ = np.linalg.lstsq(x, y, rcond=None)
    print(f'factored ({len(proved)} optimal solves): t = {math.exp(log_a):.2e} T^{a:.2f} '
          f'units^{b:.2f} x {math.exp(c):.2f} if negotiating (in use: '
          f'{estimate.FACTORED_SCALE_S:.2e} T^3 units^0.5 x '
          f'{estimate.FACTORED_NEGOTIATION_FACTOR:g})')


def main() -> None:
    """Measure every case, then fit."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--limit', type=float, default=30.0, help='seconds per solve')
    parser.add_argument('--world', choices=('usar', 'building', 'both'), default='both')
    args = parser.parse_args()
    if not 0 < args.limit <= MAX_TIME_LIMIT:
        parser.error(f'--limit must be in (0, {MAX_TIME_LIMIT:g}] seconds, got {args.limit}')
    print(f'{"case":<32} {"T":>3} {"units":>5} | {"sg cold":>7} {"status":>10} {"again":>6} '
          f'{"|E|":>7} {"explore":>7} | {"factored":>8} {"status":>10} | predicted factored')
    rows = []
    for name, problem in cases(args.world):
        r = measure(name, problem, args.limit)
        rows.append(r)
        print(f'{r.name:<32} {r.horizon:>3} {r.units:>5} | {r.stategraph:7.3f} {r.status:>10} '
              f'{r.again:6.3f} {r.edges or 0:>7} {r.explore:7.3f} | {r.factored:8.2f} '
              f'{r.factored_status:>10} | {estimate.factored_seconds(problem):.2f}', flush=True)
    fit(rows)


if __name__ == '__main__':
    main()
