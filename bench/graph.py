#!/usr/bin/env python3
"""Latency of the node graph: an observation's publication to the resulting RobotPlan.

    ./cohab python bench/graph.py [--rounds 5] [--horizon 16] [--scenario usar]

Starts belief_node, recognition_node and planner_node as processes (USAR, planner horizon
T = 16, everything else the nodes' defaults) in a free ROS domain, localhost-only. A probe
node publishes the commander's observations from the shipped bag one at a time on
/human/observations and takes the time from ``publish()`` to the arrival of the RobotPlan
whose origin_step is that observation's step (clock: time.monotonic() in the probe, which
both sends and receives). The next observation goes out only after that plan arrived, so
each figure is the end-to-end latency of one update (belief -> recognition -> planner ->
three DDS hops), not queueing. After each round the belief is reset (``/belief_node/reset``)
and the bag's observations are sent again: 5 rounds x 12 = 60 observations.
Prints one row per observation step (the first, cold round and the median over rounds;
later rounds meet warm recognition caches) and, as the last line, ``median_ms=X p95_ms=Y``
over all observations. Target: median < 150 ms, p95 < 300 ms.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy
from cohab_belief.belief_node import OBSERVATION_QOS
from cohab_bringup.harness import NodeGraph, Probe, free_domain
from rclpy.serialization import deserialize_message

from cohab_bringup import bagio
from cohab_msgs.msg import HumanAction, RobotPlan
from cohab_msgs.srv import ResetBelief

BAG = bagio.bundled_bag()


def main(argv: list[str]) -> int:
    """Run the benchmark; print the table and the summary line."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--scenario', default='usar')
    parser.add_argument('--horizon', type=int, default=16)
    parser.add_argument('--rounds', type=int, default=5)
    parser.add_argument('--bag', type=Path, default=BAG)
    parser.add_argument('--timeout', type=float, default=30.0,
                        help='seconds to wait for one plan before giving up')
    args = parser.parse_args(argv)

    observations = [deserialize_message(m.data, HumanAction)
                    for _, m in bagio.read_bag(args.bag, msgtype=bagio.HUMAN_ACTION)]
    params = {'/**': {'scenario': args.scenario},
              'planner_node': {'horizon': args.horizon}}
    rows: dict[int, list[tuple[float, float]]] = {}
    every: list[float] = []
    with free_domain() as domain, Probe(domain, 'bench_probe') as probe:
        plans = probe.inbox('/robot/plan', RobotPlan)
        pub = probe.node.create_publisher(HumanAction, '/human/observations', OBSERVATION_QOS)
        with NodeGraph(domain, probe, params) as graph:
            graph.start_all(timeout=60.0)
            probe.spin_until(lambda: any(p.origin_step == 0 for p in plans.messages),
                             args.timeout, 'first plan')
            probe.spin_until(lambda: pub.get_subscription_count() > 0, 10.0, 'belief node')
            for round_ in range(args.rounds):
                if round_:
                    plans.clear()
                    answer = probe.call(ResetBelief, '/belief_node/reset',
                                        ResetBelief.Request())
                    if not answer.success:
                        print(f'bench: reset failed: {answer.message}', file=sys.stderr)
                        return 1
                    probe.spin_until(lambda: any(p.origin_step == 0 for p in plans.messages),
                                     args.timeout, 'plan after reset')
                for obs in observations:
                    plans.clear()
                    obs.header.stamp = probe.node.get_clock().now().to_msg()
                    sent = time.monotonic()
                    pub.publish(obs)

                    def arrived(step: int = obs.step) -> tuple[float, RobotPlan] | None:
                        return next(((t, m) for t, m in plans.items if m.origin_step == step),
                                    None)

                    received, plan = probe.spin_until(arrived, args.timeout,
                                                      f'plan for step {obs.step}')
                    latency = (received - sent) * 1000.0
                    if plan.horizon != args.horizon:
                        print(f'bench: plan horizon {plan.horizon} != {args.horizon}',
                              file=sys.stderr)
                        return 1
                    rows.setdefault(obs.step, []).append((latency, plan.solve_time * 1000.0))
                    every.append(latency)
    print(f'graph latency, {args.scenario}, T={args.horizon}: observation published -> '
          f'RobotPlan received ({args.rounds} rounds x {len(observations)} observations)')
    print(f'{"step":>4}  {"action":<40} {"first_ms":>8} {"median_ms":>9} {"max_ms":>8} '
          f'{"solve_ms":>8}')
    for obs in observations:
        lat = [x for x, _ in rows[obs.step]]
        solve = [s for _, s in rows[obs.step]]
        label = '(' + ' '.join((obs.action, *obs.arguments)) + ')'
        print(f'{obs.step:>4}  {label:<40} {lat[0]:8.1f} {statistics.median(lat):9.1f} '
              f'{max(lat):8.1f} {statistics.median(solve):8.1f}')
    first = [rows[obs.step][0][0] for obs in observations]
    print(f'first round (cold recognition caches): median_ms={statistics.median(first):.1f} '
          f'max_ms={max(first):.1f}')
    print(f'n={len(every)} min_ms={min(every):.1f} max_ms={max(every):.1f}')
    p95 = float(numpy.percentile(every, 95))
    print(f'median_ms={statistics.median(every):.1f} p95_ms={p95:.1f}')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
