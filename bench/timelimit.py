#!/usr/bin/env python3
"""Time limits: a solve's wall time against its limit, behaviours x horizons.

    ./cohab python bench/timelimit.py [--limit 1] [--world usar|building] [--rooms 36 ...]

Per behaviour (compromise, opportunism, negotiation) and T in ``HORIZONS`` (10..200): one
cold solve with encoding ``auto`` and ``--limit`` seconds on the bundled USAR task (with
the commander's profiles, ``usar_problem``) or a generated building (``building_world``),
then one re-plan on a profile update with the first result as hint. Times are wall clock
around ``Planner.solve``: model building included, PDDL grounding not. Prints status,
encoding, seconds and seconds / limit; last line ``worst_ratio=X over=N`` (N solves above
limit + 20 %).
"""

from __future__ import annotations

import argparse
import sys
import time

from building_world import building_case
from cohab_core.building import BuildingSpec
from cohab_planner.random_tasks import usar_problem
from cohab_planner.solve import Planner

HORIZONS = (10, 20, 40, 60, 100, 150, 200)
BEHAVIOURS = ('compromise', 'opportunism', 'negotiation')
SLACK = 1.2
"""A solve may take its limit + 20 %."""


def main(argv: list[str]) -> int:
    """Run every behaviour x horizon; print one line each and the summary."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--limit', type=float, default=1.0)
    parser.add_argument('--world', choices=('usar', 'building'), default='usar')
    parser.add_argument('--rooms', type=int, default=36)
    parser.add_argument('--resources', type=int, default=10)
    parser.add_argument('--humans', type=int, default=3)
    parser.add_argument('--seed', type=int, default=1)
    args = parser.parse_args(argv)
    if not 0 < args.limit <= 600:
        parser.error('--limit must be in (0, 600] seconds')
    print(f'{"behaviour":>12} {"T":>4} | {"cold s":>7} {"/limit":>6} {"status":>9} '
          f'{"encoding":>10} | {"replan s":>8} {"/limit":>6} {"status":>9} | reason')
    ratios: list[float] = []
    for behaviour in BEHAVIOURS:
        case = None
        if args.world == 'building':
            case = building_case(BuildingSpec(args.rooms, args.resources, args.humans,
                                              args.seed), max(HORIZONS), behaviour)
        for horizon in HORIZONS:
            if case is not None:
                case.horizon = horizon
                first, update = case.problem(0), case.problem(1)
            else:
                first = usar_problem(horizon, 2, behaviour)
                update = first
            planner = Planner()
            start = time.perf_counter()
            cold = planner.solve(first, time_limit=args.limit)
            cold_s = time.perf_counter() - start
            start = time.perf_counter()
            again = planner.solve(update, time_limit=args.limit,
                                  hint=cold if cold.solved else None)
            again_s = time.perf_counter() - start
            ratios += [cold_s / args.limit, again_s / args.limit]
            print(f'{behaviour:>12} {horizon:>4} | {cold_s:7.2f} {cold_s / args.limit:6.2f} '
                  f'{cold.status:>9} {cold.encoding:>10} | {again_s:8.2f} '
                  f'{again_s / args.limit:6.2f} {again.status:>9} | {again.reason[:60]}',
                  flush=True)
    over = sum(r > SLACK for r in ratios)
    print(f'worst_ratio={max(ratios):.2f} over={over}')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
