#!/usr/bin/env python3
"""Latency of the plan executive: a plan update published, to the next goal at the server.

    ./cohab python bench/executive.py [--count 100]

Starts plan_executive as a process (scenario usar, a free ROS domain, localhost-only); the
probe plays the planner (``/robot/plan``) and the robot's ExecutePlanStep server (on
``/robot/execute_step``: it records when each goal arrives and ends it at once, successful).
Two cases, ``--count`` plan updates each; the next update goes out only after the previous
one's goal has been ended and its RobotState received:

- ``settled`` (``clock`` = lockstep, as in simulation): no goal in flight; the settled plan
  of step k is published, the goal for step k + 1 follows;
- ``replan`` (``clock`` = wall): the goal for step k + 1 is in flight (action A, from the
  previous plan); a re-plan that changes step k + 1 to B is published: the executive cancels
  A and sends B once the server accepted the cancel. The time is to B's arrival.

Each figure: ``time.monotonic()`` in the probe, from ``publish()`` to the goal callback of
the server (the probe both sends and receives). Last lines: ``<case> median_ms=X p95_ms=Y``.
Target: median <= 20 ms for both.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy
from cohab_bringup.harness import Probe, free_domain, params_yaml, spawn
from cohab_core.execution import StepResult
from cohab_ros.convert.robot import step_goal_from_msg, step_result_to_msg
from cohab_ros.held_goals import HeldGoals
from cohab_ros.params import STEP_ACTION
from cohab_ros.qos import STATE_QOS, state_qos

from cohab_msgs.action import ExecutePlanStep
from cohab_msgs.msg import PlanStep, RobotPlan, RobotState

A = 'move robot room1 hall1'
B = 'noop'


def plan_msg(origin: int, *actions: str) -> RobotPlan:
    """An OPTIMAL RobotPlan of these actions from ``origin``."""
    return RobotPlan(status='OPTIMAL', origin_step=origin, horizon=len(actions), steps=[
        PlanStep(index=i, action=a.split()[0], arguments=a.split()[1:])
        for i, a in enumerate(actions, start=1)])


class Bench:
    """The probe's server and planner; one executive process."""

    def __init__(self, probe: Probe, clock: str, folder: Path, timeout: float) -> None:
        self.probe, self.timeout = probe, timeout
        self.goals: list[tuple[float, object, object]] = []  # (arrival, StepGoal, handle)
        self.server = HeldGoals(probe.node, ExecutePlanStep, STEP_ACTION,
                                on_goal=self._on_goal, on_cancel=self._on_cancel)
        self.plans = probe.node.create_publisher(RobotPlan, '/robot/plan', STATE_QOS)
        self.states: list[RobotState] = []
        self.sub = probe.node.create_subscription(RobotState, '/robot/state',
                                                  self.states.append, state_qos(100))
        params = folder / f'{clock}.yaml'
        params.write_text(params_yaml({'/plan_executive': {'scenario': 'usar',
                                                           'clock': clock}}))
        self.proc = spawn('plan_executive', 'plan_executive', '--ros-args', '--params-file',
                          str(params), domain=probe.domain)
        client = probe.lifecycle('plan_executive')
        client.wait(60.0, alive=lambda: self.proc.alive)
        client.configure(60.0)
        client.activate(60.0)
        self.until(lambda: self.state(0), 'the state of step 0')

    def _on_goal(self, handle: object) -> None:
        self.goals.append((time.monotonic(), step_goal_from_msg(handle.request), handle))

    def _on_cancel(self, handle: object) -> object:
        return step_result_to_msg(StepResult(False, 'canceled'))

    def until(self, condition, what: str):
        """Spin until ``condition()`` is truthy (its value)."""
        return self.probe.spin_until(condition, self.timeout, what)

    def state(self, step: int) -> RobotState | None:
        """The RobotState of ``step`` received, if any."""
        return next((s for s in self.states if s.step == step), None)

    def goal(self, step: int, action: str, since: int):
        """The goal for ``step`` with ``action`` among those from index ``since``, if any."""
        return next((g for g in self.goals[since:] if g[1].step == step
                     and g[1].action == action.split()[0]), None)

    def finish(self, goal) -> None:
        """End a goal successfully and wait for the executive's RobotState of its step."""
        self.server.end(goal[2], 'succeed', step_result_to_msg(StepResult(True)))
        self.until(lambda: self.state(goal[1].step), f'the state of step {goal[1].step}')

    def close(self) -> None:
        """Stop the executive; drop the probe's entities."""
        self.proc.stop()
        self.server.destroy()
        self.probe.node.destroy_subscription(self.sub)
        self.probe.node.destroy_publisher(self.plans)


def settled(bench: Bench, count: int) -> list[float]:
    """Lockstep: the settled plan of step k published -> the goal of step k + 1."""
    every = []
    for k in range(count):
        since = len(bench.goals)
        sent = time.monotonic()
        bench.plans.publish(plan_msg(k, A if k % 2 == 0 else B))
        goal = bench.until(lambda k=k, since=since: bench.goal(k + 1, A if k % 2 == 0 else B,
                                                                since), f'goal {k + 1}')
        every.append((goal[0] - sent) * 1000.0)
        bench.finish(goal)
    return every


def replan(bench: Bench, count: int) -> list[float]:
    """Wall: a re-plan changes the goal in flight (A -> B): published -> B at the server."""
    every = []
    bench.plans.publish(plan_msg(0, A))
    for k in range(count):
        since = len(bench.goals)
        first = bench.until(lambda k=k: bench.goal(k + 1, A, 0), f'goal {k + 1} ({A})')
        sent = time.monotonic()
        bench.plans.publish(plan_msg(k, B, A))  # step k + 1: B now; k + 2: A
        goal = bench.until(lambda k=k, since=since: bench.goal(k + 1, B, since),
                           f'goal {k + 1} ({B})')
        assert first[0] <= sent
        every.append((goal[0] - sent) * 1000.0)
        bench.finish(goal)
    return every


def main(argv: list[str]) -> int:
    """Run the benchmark; print the summary lines."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--count', type=int, default=100)
    parser.add_argument('--timeout', type=float, default=30.0,
                        help='seconds to wait for one goal or state before giving up')
    args = parser.parse_args(argv)
    if not 1 <= args.count <= 10_000:
        parser.error(f'--count {args.count} must be in 1..10000')
    results = {}
    with tempfile.TemporaryDirectory(prefix='cohab-bench-') as tmp:
        for case, clock, run in (('settled', 'lockstep', settled), ('replan', 'wall', replan)):
            with free_domain() as domain, Probe(domain, 'bench_probe') as probe:
                bench = Bench(probe, clock, Path(tmp), args.timeout)
                try:
                    results[case] = run(bench, args.count)
                finally:
                    bench.close()
    print('plan executive latency: plan update published -> next goal at the server')
    for case, every in results.items():
        print(f'{case} n={len(every)} min_ms={min(every):.1f} max_ms={max(every):.1f}')
    for case, every in results.items():
        print(f'{case} median_ms={statistics.median(every):.1f} '
              f'p95_ms={float(numpy.percentile(every, 95)):.1f}')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
