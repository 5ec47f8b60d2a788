#!/usr/bin/env python3
"""Regenerate the shipped observation bag(s) of cohab_bringup: ./cohab python scripts/make_bags.py.

The USAR bag holds what the robot would observe of the commander executing his optimal plan
for the goal it believes he has (section 3.1: triage in room1, ending without a medkit; the
plan holds mk1 during steps 7-12): one ``cohab_msgs/msg/HumanAction`` per action on
``/human/observations``, ``--spacing`` seconds apart (0.5 s: a 6 s replay), step 1..n, offered
QoS reliable + volatile as the graph's observation publishers use. The plan is the first
cost-optimal plan of ``cohab_core.search.astar`` (a uniform-cost search over the
ground task when that module is unavailable); the timestamps start at a fixed epoch, so the
bag is byte-for-byte the same on every run.
"""

from __future__ import annotations

import argparse
import heapq
import shutil
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

from cohab_belief.belief import load_beliefs
from cohab_core.scenario import load_scenario
from cohab_core.task import GroundTask, Operator

from cohab_bringup import bagio

ROOT = Path(__file__).resolve().parents[1]
BAGS = ROOT / 'src' / 'cohab_bringup' / 'bags'
EPOCH_NS = 1_462_752_000 * 10**9
"""2016-05-09 00:00:00 UTC (AAMAS 2016): the first observation's time."""


def optimal_plan(task: GroundTask) -> list[Operator]:
    """A cost-optimal plan for the task's goal from its initial state (deterministic)."""
    try:
        from cohab_core.search import astar
    except ImportError:
        return uniform_cost(task)
    result = astar(task, task.goal)
    if not result.solved:
        raise SystemExit(f'make_bags: no plan for {task.name!r}')
    return list(result.plans[0])


def uniform_cost(task: GroundTask) -> list[Operator]:
    """Dijkstra over the ground task, operators tried in task order (the fallback search)."""
    frontier: list[tuple[int, int, int]] = [(0, 0, task.init)]
    parents: dict[int, tuple[int, Operator] | None] = {task.init: None}
    best = {task.init: 0}
    tie = 0
    while frontier:
        cost, _, state = heapq.heappop(frontier)
        if cost > best[state]:
            continue
        if task.satisfies(task.goal, state):
            plan: list[Operator] = []
            while parents[state] is not None:
                state, op = parents[state]
                plan.append(op)
            return plan[::-1]
        for op in task.operators:
            if op.applicable(state):
                child = op.apply(state)
                if cost + op.cost < best.get(child, 1 << 60):
                    best[child] = cost + op.cost
                    parents[child] = (state, op)
                    tie += 1
                    heapq.heappush(frontier, (cost + op.cost, tie, child))
    raise SystemExit(f'make_bags: no plan for {task.name!r}')


def write_bag(path: Path, agent: str, plan: Sequence[Operator], spacing: float,
              storage: str = 'mcap', topic: str = bagio.OBSERVATIONS_TOPIC) -> None:
    """Write one HumanAction per plan step into a new bag at path (replacing it)."""
    with tempfile.TemporaryDirectory(dir=path.parent) as tmp:
        staged = Path(tmp) / path.name
        writer = bagio.open_writer(staged, storage)
        try:
            conn = bagio.add_connection(writer, topic, bagio.HUMAN_ACTION, [bagio.event_qos()])
            for step, op in enumerate(plan, start=1):
                t = EPOCH_NS + round((step - 1) * spacing * 1e9)
                writer.write(conn, t, bagio.human_action_cdr(agent, op.schema, list(op.args),
                                                             step, t))
        finally:
            writer.close()
        if path.exists():
            shutil.rmtree(path)
        staged.rename(path)


def main(argv: list[str]) -> int:
    """Regenerate the bags."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--scenario', default='usar',
                        help='scenario folder or bundled name (default usar)')
    parser.add_argument('--out', type=Path, default=BAGS / 'usar_observations',
                        help='bag directory to (re)write')
    parser.add_argument('--spacing', type=float, default=0.5, help='seconds between actions')
    parser.add_argument('--storage', choices=('mcap', 'sqlite3'), default='mcap')
    args = parser.parse_args(argv)

    scenario = load_scenario(args.scenario)
    human = scenario.humans[0].agent
    belief = load_beliefs(scenario)[human]
    plan = optimal_plan(belief.task)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    write_bag(args.out, human, plan, args.spacing, args.storage)
    for step, op in enumerate(plan, start=1):
        print(f'{step:02d} {op.listing_name}')
    print(f'wrote {args.out} ({len(plan)} HumanAction messages on {bagio.OBSERVATIONS_TOPIC}, '
          f'{args.spacing:g} s apart, cost {sum(op.cost for op in plan)})')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
