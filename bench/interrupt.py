#!/usr/bin/env python3
"""Exit time of recognition_node on SIGINT and SIGTERM in the middle of a long update.

    ./cohab python bench/interrupt.py [--repeat 1] [--searches fd,internal,internal-jobs2]

For each backend of ``cohab_bringup.harness.long_update`` (Fast Downward processes, the
in-process A*, two worker processes) and each signal: the node alone in a free ROS domain
(localhost-only), brought to active, gets the long update's BeliefState; once its process
group has used ``--busy`` CPU seconds (it is searching) the node process gets the signal.
Prints per run the seconds until the process exited and until no process of its group was
left (Fast Downward, worker processes), its exit code; last line ``worst=S`` (the target:
2 s).
"""

from __future__ import annotations

import argparse
import signal
import sys
import tempfile
import time
from pathlib import Path

from cohab_bringup.harness import LONG_SEARCHES, NodeGraph, Probe, free_domain, long_update
from cohab_ros.qos import STATE_QOS

from cohab_msgs.msg import BeliefState

TARGET = 2.0


def measure(search: str, signum: signal.Signals, busy: float) -> tuple[float, float, int]:
    """(seconds to exit, seconds until its group is empty, exit code) of one run."""
    with tempfile.TemporaryDirectory(prefix='cohab-interrupt-') as tmp, \
            free_domain() as domain, Probe(domain) as probe:
        params, belief, done = long_update(search, Path(tmp))
        with NodeGraph(domain, probe, {'/recognition_node': params}) as graph:
            proc = graph.start('recognition')
            pub = probe.node.create_publisher(BeliefState, '/belief/state', STATE_QOS)
            base = proc.group_cpu()
            pub.publish(belief)
            probe.spin_until(lambda: not proc.alive or proc.group_cpu() - base >= busy,
                             300.0, 'recognition searching')
            if done in proc.output:
                raise RuntimeError(f'{search}: the update ended before the signal')
            start = time.monotonic()
            proc.popen.send_signal(signum)
            code = proc.wait(120.0)
            exited = time.monotonic() - start
            while proc.group() and time.monotonic() - start < 120.0:
                time.sleep(0.01)
            return exited, time.monotonic() - start, code


def main(argv: list[str]) -> int:
    """Measure every backend x signal; print one line each and the worst exit time."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeat', type=int, default=1)
    parser.add_argument('--busy', type=float, default=4.0, metavar='CPU_S')
    parser.add_argument('--searches', default=','.join(LONG_SEARCHES))
    args = parser.parse_args(argv)
    worst = 0.0
    print(f'{"search":<16} {"signal":<8} {"exit s":>7} {"group s":>8} {"code":>5}')
    for search in args.searches.split(','):
        for signum in (signal.SIGINT, signal.SIGTERM):
            for _ in range(args.repeat):
                exited, gone, code = measure(search, signum, args.busy)
                worst = max(worst, gone)
                print(f'{search:<16} {signum.name:<8} {exited:7.2f} {gone:8.2f} {code:5d}',
                      flush=True)
    print(f'worst={worst:.2f} target={TARGET:g}')
    return 0 if worst <= TARGET else 1


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
