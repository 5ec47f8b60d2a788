#!/usr/bin/env python3
"""Load and soak of the node graph: thousands of observations at the highest rate it takes.

    ./cohab python bench/load.py [--count 10000] [--soak-seconds 600] [--method fast]
                                 [--horizon 12] [--paced-share 0.9] [--scenario usar]

Starts belief_node, recognition_node and planner_node as processes (``NodeGraph``, as
bench/graph.py does) in a free ROS domain, localhost-only. A probe node publishes on
/human/observations with the observation stream's QoS (reliable keep_all: when the graph
falls behind, its writer fills, ``publish`` fails after a wait and is retried: back-pressure)
and reads /belief/state (raw, decoded only to check it) and /robot/plan. The valid stream is
the USAR commander walking room8 -> room5 -> room8 ... (``move``, ``move_reverse``: each
action applies after the previous one), steps 1..count. Each stream starts from a reset
belief; every stream must end with a BeliefState holding steps 1..count.

1. burst: ``count`` observations published back to back. Sustained rate: count divided by
   the time from the first publish to the BeliefState at step ``count``.
2. paced: the same at ``--paced-share`` of that rate. Plan latency under load: for every
   RobotPlan received, its arrival minus the publish of the observation of its
   ``origin_step`` (recognition and planner coalesce: they plan from the newest belief).
   In the burst the same figure is mostly the time the observation waited in the backlog.
3. 50 % invalid: ``count`` valid observations back to back, each followed by an invalid one
   (an unknown action, an unknown object, a wrong arity, a wrong type, an unstamped action
   not applicable, a different action for a step already held, step 4294967295): every
   valid one accepted, every invalid one logged by the belief node (one line each, counted
   here) and counted in its summary line.
4. soak: bursts again and again for ``--soak-seconds``; each node's resident memory (VmRSS)
   is read at the start, after the phases and after the soak.

Prints a table; the exit code is 1 if an observation was lost or an invalid one not logged.
The default recognition method is ``fast``: ``exact`` recognition costs grow with the length
of θ (a 200-observation update takes tens of seconds), so it cannot follow such a stream.
"""

from __future__ import annotations

import argparse
import re
import statistics
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy
from cohab_bringup.harness import NodeGraph, Probe, free_domain
from cohab_ros.qos import OBSERVATION_QOS, STATE_QOS, state_qos
from rclpy.serialization import deserialize_message

from cohab_msgs.msg import BeliefState, HumanAction, RobotPlan
from cohab_msgs.srv import ResetBelief

AGENT = 'commander'
CYCLE = (('move', [AGENT, 'room8', 'room5']), ('move_reverse', [AGENT, 'room5', 'room8']))
"""Step k of the valid stream is CYCLE[(k - 1) % 2]: room8 -> room5 -> room8 ..."""
INVALID = (
    ('fly', [AGENT, 'room8', 'room5'], 'step'),  # unknown action
    ('move', [AGENT, 'room8', 'atlantis'], 'step'),  # unknown object
    ('move', [AGENT, 'room8'], 'step'),  # wrong arity
    ('move', ['mk1', 'room2', 'hall2'], 'step'),  # an object of the wrong type
    ('move', [AGENT, 'room1', 'hall1'], 'unstamped'),  # not applicable where he is
    ('conduct_triage', [AGENT, 'room8'], 'step'),  # a step already held: a conflict
    ('move', [AGENT, 'room8', 'room5'], 'far'),  # step 4294967295
)
"""Invalid observations: (action, arguments, how stamped): each rejected with one log line."""
REJECTION = re.compile(r'/human/observations: (?!\d+ received).*(rejected|not applied)')
SUMMARY = re.compile(r'(\d+) received, (\d+) accepted in the belief .* not applied: (\d+) ')
NODES = ('belief_node', 'recognition_node', 'planner_node')


def valid(step: int) -> HumanAction:
    """The valid observation of a step."""
    action, args = CYCLE[(step - 1) % 2]
    return HumanAction(agent=AGENT, action=action, arguments=args, step=step)


def invalid(step: int, index: int) -> HumanAction:
    """The index-th invalid observation, sent after the valid one of ``step``."""
    action, args, stamp = INVALID[index % len(INVALID)]
    number = {'step': step, 'unstamped': 0, 'far': 4_294_967_295}[stamp]
    return HumanAction(agent=AGENT, action=action, arguments=args, step=number)


def rss_mb(pid: int) -> float:
    """Resident memory of a process in MB (VmRSS)."""
    text = Path(f'/proc/{pid}/status').read_text()
    return int(re.search(r'VmRSS:\s+(\d+) kB', text).group(1)) / 1024.0


@dataclass
class Phase:
    """What one stream did."""

    name: str
    sent: int = 0
    valid: int = 0
    accepted: int = 0
    in_order: bool = False
    invalid: int = 0
    logged: int = 0
    summary_rejected: int = -1
    publish_s: float = 0.0
    blocked: int = 0
    belief_s: float = 0.0
    latencies: list[float] = field(default_factory=list)
    final_latency: float = float('nan')


class Bench:
    """The graph, the probe and its raw inboxes."""

    def __init__(self, probe: Probe, graph: NodeGraph, timeout: float) -> None:
        self.probe = probe
        self.graph = graph
        self.timeout = timeout
        self.beliefs: list[tuple[float, bytes]] = []
        self.plans: list[tuple[float, RobotPlan]] = []
        node = probe.node
        node.create_subscription(BeliefState, '/belief/state',
                                 lambda data: self.beliefs.append((time.monotonic(), data)),
                                 STATE_QOS, raw=True)
        node.create_subscription(RobotPlan, '/robot/plan',
                                 lambda msg: self.plans.append((time.monotonic(), msg)),
                                 state_qos(100))
        self.pub = node.create_publisher(HumanAction, '/human/observations', OBSERVATION_QOS)

    @property
    def belief_log(self) -> list[str]:
        """The belief node's output lines so far."""
        return self.graph.procs['belief_node'].lines

    def memory(self) -> dict[str, float]:
        """Each node's resident memory, MB."""
        return {name: rss_mb(self.graph.procs[name].popen.pid) for name in NODES}

    def reset(self) -> None:
        """Reset the belief and wait for the plan from step 0."""
        t0 = time.monotonic()
        answer = self.probe.call(ResetBelief, '/belief_node/reset', ResetBelief.Request(),
                                 timeout=self.timeout)
        if not answer.success:
            raise SystemExit(f'load: reset failed: {answer.message}')
        self.probe.spin_until(lambda: any(t >= t0 and p.origin_step == 0 for t, p in self.plans),
                              self.timeout, 'plan after reset')
        self.beliefs.clear()
        self.plans.clear()

    def send(self, msg: HumanAction) -> int:
        """Publish, again while the keep_all writer is full (it waits, then fails); the retries.

        A full writer means the belief node has not taken what came before: back-pressure.
        """
        for retries in range(1_000_000):
            try:
                self.pub.publish(msg)
                return retries
            except RuntimeError:  # rclpy's RCLError: "cannot publish data" after the wait
                self.probe.executor.spin_once(timeout_sec=0.01)
        raise SystemExit('load: the belief node took nothing for a long time')

    def last_belief(self, since: float) -> tuple[float, BeliefState] | None:
        """The newest BeliefState received after ``since``, decoded."""
        if not self.beliefs or self.beliefs[-1][0] < since:
            return None
        t, data = self.beliefs[-1]
        return t, deserialize_message(data, BeliefState)

    def stream(self, phase: Phase, invalid_share: bool = False, rate: float = 0.0) -> Phase:
        """Publish a stream (back to back, or ``rate`` valid ones a second), measure it."""
        self.reset()
        log_start = len(self.belief_log)
        sent_at: dict[int, float] = {}
        start = time.monotonic()
        for step in range(1, phase.valid + 1):
            if rate:
                due = start + (step - 1) / rate
                while (left := due - time.monotonic()) > 0:
                    self.probe.executor.spin_once(timeout_sec=min(left, 0.01))
            sent_at[step] = time.monotonic()
            phase.blocked += self.send(valid(step))
            phase.sent += 1
            if invalid_share:
                phase.blocked += self.send(invalid(step, step - 1))
                phase.sent += 1
                phase.invalid += 1
            if step % 50 == 0:
                self.probe.executor.spin_once(timeout_sec=0)
        phase.publish_s = time.monotonic() - start
        checked = [0.0]

        def done() -> tuple[float, BeliefState] | None:
            if not self.beliefs or self.beliefs[-1][0] == checked[0]:
                return None
            checked[0] = self.beliefs[-1][0]
            got = self.last_belief(start)
            return got if got and got[1].step == phase.valid else None

        received, final = self.probe.spin_until(done, self.timeout, f'{phase.name}: belief at '
                                                f'step {phase.valid}')
        phase.belief_s = received - start
        steps = [o.step for o in final.observations]
        phase.accepted = len(steps)
        phase.in_order = steps == list(range(1, phase.valid + 1))
        plan = self.probe.spin_until(
            lambda: next(((t, p) for t, p in self.plans if p.origin_step == phase.valid), None),
            self.timeout, f'{phase.name}: plan at step {phase.valid}')
        phase.final_latency = plan[0] - sent_at[phase.valid]
        phase.latencies = [t - sent_at[p.origin_step] for t, p in self.plans
                           if p.origin_step in sent_at and t >= sent_at[p.origin_step]]
        if invalid_share:
            self._count_rejections(phase, log_start)
        return phase

    def _count_rejections(self, phase: Phase, log_start: int) -> None:
        """Rejection lines of the belief node for this stream, and its summary's count."""
        def summary() -> tuple[int, ...] | None:
            lines = self.belief_log
            found = [m for ln in lines[log_start:] if (m := SUMMARY.search(ln))]
            counts = tuple(int(x) for x in found[-1].groups()) if found else None
            return counts if counts and counts[1] == phase.valid and \
                len([ln for ln in lines[log_start:] if REJECTION.search(ln)]) >= phase.invalid \
                else None

        try:  # the summary comes every 10 s
            self.probe.spin_until(summary, 30.0, 'summary line')
        except TimeoutError:
            pass
        lines = self.belief_log[log_start:]
        phase.logged = sum(1 for ln in lines if REJECTION.search(ln))
        before = [m for ln in self.belief_log[:log_start] if (m := SUMMARY.search(ln))]
        after = [m for ln in lines if (m := SUMMARY.search(ln))]
        if after:
            phase.summary_rejected = int(after[-1].group(3)) - (
                int(before[-1].group(3)) if before else 0)


def row(phase: Phase) -> str:
    """One line of the table."""
    lat = phase.latencies
    p95 = float(numpy.percentile(lat, 95)) if lat else 0.0
    latency = (f'{statistics.median(lat):6.2f} {p95:6.2f} {max(lat):6.2f}'
               if lat else f'{"-":>6} {"-":>6} {"-":>6}')
    rejected = f'{phase.invalid}/{phase.logged}/{phase.summary_rejected}' if phase.invalid \
        else '0'
    return (f'{phase.name:<12} {phase.sent:>6} {phase.accepted:>6}/{phase.valid:<6} '
            f'{"yes" if phase.in_order else "NO":>5} {rejected:>17} '
            f'{phase.sent / phase.publish_s:>9.0f} {phase.blocked:>7} '
            f'{phase.valid / phase.belief_s:>9.0f} '
            f'{len(lat):>5} {latency} {phase.final_latency:>7.2f}')


def main(argv: list[str]) -> int:
    """Run the benchmark; print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--scenario', default='usar')
    parser.add_argument('--count', type=int, default=10_000, help='valid observations a stream')
    parser.add_argument('--soak-seconds', type=float, default=600.0)
    parser.add_argument('--method', default='fast', choices=('fast', 'exact'))
    parser.add_argument('--horizon', type=int, default=12)
    parser.add_argument('--paced-share', type=float, default=0.9,
                        help='the paced stream runs at this share of the burst\'s sustained rate')
    parser.add_argument('--timeout', type=float, default=600.0,
                        help='seconds to wait for the graph to take one stream')
    args = parser.parse_args(argv)
    if not 1 <= args.count <= 1_000_000:
        parser.error(f'--count must be in 1..1000000, got {args.count}')
    if not 0.01 <= args.paced_share <= 10:
        parser.error(f'--paced-share must be in 0.01..10, got {args.paced_share}')
    if not 0 <= args.soak_seconds <= 86_400:
        parser.error(f'--soak-seconds must be in 0..86400, got {args.soak_seconds}')

    params = {'/**': {'scenario': args.scenario},
              'recognition_node': {'method': args.method},
              'planner_node': {'horizon': args.horizon}}
    phases: list[Phase] = []
    with free_domain() as domain, Probe(domain, 'load_probe') as probe:
        with NodeGraph(domain, probe, params) as graph:
            graph.start_all(timeout=60.0)
            bench = Bench(probe, graph, args.timeout)
            probe.spin_until(lambda: any(p.origin_step == 0 for _, p in bench.plans), 60.0,
                             'first plan')
            probe.spin_until(lambda: bench.pub.get_subscription_count() > 0, 10.0,
                             'belief node')
            memory = {'start': bench.memory()}
            burst = bench.stream(Phase('burst', valid=args.count))
            phases.append(burst)
            rate = args.paced_share * burst.valid / burst.belief_s
            phases.append(bench.stream(Phase(f'paced {rate:.0f}/s', valid=args.count), rate=rate))
            phases.append(bench.stream(Phase('50% invalid', valid=args.count), True))
            memory['after phases'] = bench.memory()
            soak_start = time.monotonic()
            rounds = 0
            while time.monotonic() - soak_start < args.soak_seconds:
                rounds += 1
                soaked = bench.stream(Phase(f'soak {rounds}', valid=args.count))
                if rounds == 1 or soaked.accepted != soaked.valid or not soaked.in_order:
                    phases.append(soaked)
            soak_s = time.monotonic() - soak_start
            if rounds:
                phases.append(soaked)
                memory[f'after soak ({soak_s:.0f} s, {rounds} rounds)'] = bench.memory()

    print(f'load, {args.scenario}, recognition {args.method}, T={args.horizon}: '
          f'{args.count} valid observations a stream on /human/observations')
    print(f'{"phase":<12} {"sent":>6} {"accepted/valid":>13} {"order":>5} '
          f'{"invalid/logged/sum":>17} {"publish/s":>9} {"retries":>7} {"belief/s":>9} '
          f'{"plans":>5} {"lat_med":>6} {"p95":>6} {"max":>6} {"final_s":>7}')
    for phase in phases:
        print(row(phase))
    print('publish/s: messages the probe published a second (retries: publishes refused by the '
          'full keep_all writer, back-pressure); belief/s: valid observations a second until the '
          'BeliefState held them all (the sustained rate); invalid/logged/sum: invalid sent, '
          'rejection lines in the belief node\'s log, not applied in its summary line')
    print('plan latency (s): RobotPlan arrival minus the publish of its origin step\'s '
          'observation; final_s: that of the plan at the last step')
    print(f'{"resident MB":<36}' + ''.join(f'{n:>18}' for n in NODES))
    for when, values in memory.items():
        print(f'{when:<36}' + ''.join(f'{values[n]:>18.1f}' for n in NODES))
    lost = [p.name for p in phases if p.accepted != p.valid or not p.in_order]
    unlogged = [p.name for p in phases if p.invalid and p.logged < p.invalid]
    if lost or unlogged:
        print(f'load: FAILED: lost observations in {lost}, unlogged invalid ones in {unlogged}',
              file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
