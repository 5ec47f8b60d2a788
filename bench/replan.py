#!/usr/bin/env python3
"""Latency of a re-plan: a RobotState that leaves the plan, to the new RobotPlan.

    ./cohab python bench/replan.py [--count 60] [--horizon 12] [--scenario usar]

Starts belief_node, recognition_node and planner_node as processes (a free ROS domain,
localhost-only), waits for the first plan, then a probe publishes ``--count`` RobotStates on
/robot/state, one at a time: at step s = 1, 2, ... the robot reports that its last action (the
first action of its plan) FAILED and it is still in its initial state, which leaves every plan.
Each figure is the time from ``publish()`` to the arrival of the RobotPlan whose origin_step is
s (time.monotonic() in the probe, which both sends and receives); the next state goes out only
after that plan arrived. Last line: ``median_ms=X p95_ms=Y``. Target: median <= 50 ms,
p95 <= 150 ms.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy
from cohab_bringup.harness import NodeGraph, Probe, free_domain
from cohab_core.execution import Outcome, RobotStatus
from cohab_core.pddl import load_task
from cohab_core.scenario import load_scenario
from cohab_ros.convert.robot import robot_state_to_msg
from cohab_ros.qos import STATE_QOS

from cohab_msgs.msg import RobotPlan, RobotState


def main(argv: list[str]) -> int:
    """Run the benchmark; print the summary lines."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--scenario', default='usar')
    parser.add_argument('--horizon', type=int, default=12)
    parser.add_argument('--count', type=int, default=60)
    parser.add_argument('--timeout', type=float, default=30.0,
                        help='seconds to wait for one plan before giving up')
    args = parser.parse_args(argv)
    if not 1 <= args.count <= 10_000:
        parser.error(f'--count {args.count} must be in 1..10000')

    scenario = load_scenario(args.scenario)
    task = load_task(scenario.robot.domain, scenario.robot.problem)
    atoms = tuple(task.facts_of(task.init))
    # no chance constraints: with the whole hypothesis goal set every step then has a plan
    params = {'/**': {'scenario': args.scenario},
              'planner_node': {'horizon': args.horizon, 'usage_limit': 0.0, 'epsilon': 0.01}}
    every: list[float] = []
    solve: list[float] = []
    with free_domain() as domain, Probe(domain, 'bench_probe') as probe:
        plans = probe.inbox('/robot/plan', RobotPlan)
        pub = probe.node.create_publisher(RobotState, '/robot/state', STATE_QOS)
        with NodeGraph(domain, probe, params) as graph:
            graph.start_all(timeout=60.0)
            _, first = probe.spin_until(lambda: next(iter(plans.items), None), args.timeout,
                                        'first plan')
            probe.spin_until(lambda: pub.get_subscription_count() > 0, 10.0, 'planner')
            action = next(s for s in first.steps if s.action != 'noop')
            for step in range(1, args.count + 1):
                plans.clear()
                msg = robot_state_to_msg(RobotStatus(
                    scenario.robot.agent, step, atoms, action.action, tuple(action.arguments),
                    Outcome.FAILED, 'bench: blocked'))
                msg.header.stamp = probe.node.get_clock().now().to_msg()
                sent = time.monotonic()
                pub.publish(msg)

                def arrived(step: int = step) -> tuple[float, RobotPlan] | None:
                    return next(((t, m) for t, m in plans.items if m.origin_step == step), None)

                received, plan = probe.spin_until(arrived, args.timeout, f'plan for step {step}')
                every.append((received - sent) * 1000.0)
                solve.append(plan.solve_time * 1000.0)
    print(f're-plan latency, {args.scenario}, T={args.horizon}: RobotState (FAILED) published '
          f'-> RobotPlan received, {len(every)} states')
    print(f'solve_ms median={statistics.median(solve):.1f} max={max(solve):.1f}')
    print(f'n={len(every)} min_ms={min(every):.1f} max_ms={max(every):.1f}')
    p95 = float(numpy.percentile(every, 95))
    print(f'median_ms={statistics.median(every):.1f} p95_ms={p95:.1f}')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
