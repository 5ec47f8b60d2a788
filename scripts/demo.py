#!/usr/bin/env python3
"""``make demo``: run the USAR graph, replay the commander's observations, show the robot's plans.

    ./cohab python scripts/demo.py [--scenario usar] [--bag DIR] [--rate R] [--timeout S]

Starts ``./cohab graph SCENARIO --print`` (its output, the goal posterior after every
observation, a compact profile view and every new robot plan in the paper's listing format,
is passed through), waits for ``graph active``, runs ``./cohab replay BAG``, waits until the
plan made after the bag's last observation arrived on /robot/plan, then stops the graph
(Ctrl-C, as a user would) and exits 0. Any step that fails or times out ends the demo with
status 1; every child process is ended in all cases. Runs in ROS_DOMAIN_ID from the
environment (``make demo`` reserves a free one) or in a free domain it reserves itself,
always with localhost-only discovery.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import time
from collections.abc import Iterator
from pathlib import Path

from cohab_bringup.harness import Probe, free_domain, spawn

from cohab_bringup import bagio

BAG = bagio.bundled_bag()


@contextlib.contextmanager
def domain() -> Iterator[int]:
    """The environment's ROS_DOMAIN_ID if set (make demo reserved it), else a free one."""
    if os.environ.get('ROS_DOMAIN_ID', '').strip():
        yield int(os.environ['ROS_DOMAIN_ID'])
    else:
        with free_domain() as free:
            yield free


def say(text: str) -> None:
    """A demo message, flushed, set apart from the graph's output."""
    print(f'demo: {text}', flush=True)


def run(args: argparse.Namespace) -> int:
    """The demo proper; returns the exit status."""
    from cohab_msgs.msg import RobotPlan

    steps = [m for _, m in bagio.read_bag(args.bag, msgtype=bagio.HUMAN_ACTION)]
    if not steps:
        say(f'{args.bag}: no HumanAction messages')
        return 1
    began = time.monotonic()
    with domain() as domain_id:
        say(f'ROS_DOMAIN_ID={domain_id}, localhost-only; {len(steps)} observations in {args.bag}')
        graph = spawn('graph', 'graph', args.scenario, '--print', domain=domain_id, echo=True)
        replay = None
        try:
            with Probe(domain_id, 'demo') as probe:
                plans = probe.inbox('/robot/plan', RobotPlan)
                graph.wait_for_line(r'^graph active$', args.timeout)
                replay = spawn('replay', 'replay', str(args.bag), '--rate', str(args.rate),
                               domain=domain_id, echo=True)
                probe.spin_until(lambda: not replay.alive, args.timeout, 'replay')
                if replay.wait(5.0) != 0:
                    say(f'replay failed (status {replay.popen.returncode})')
                    return 1
                probe.spin_until(
                    lambda: any(p.origin_step >= len(steps) for p in plans.messages),
                    args.timeout, f'the plan after observation {len(steps)}')
                probe.spin_for(0.5)  # let the graph print it
            code = graph.stop(timeout=10.0)
            say(f'final plan received; graph stopped (status {code}); '
                f'{time.monotonic() - began:.1f} s in all')
            return 0
        except TimeoutError as err:
            say(f'timed out: {err}')
            return 1
        finally:
            if replay is not None:
                replay.stop()
            graph.stop()


def main(argv: list[str]) -> int:
    """Entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--scenario', default='usar')
    parser.add_argument('--bag', type=Path, default=BAG)
    parser.add_argument('--rate', type=float, default=1.0)
    parser.add_argument('--timeout', type=float, default=40.0,
                        help='seconds allowed for each stage (graph up, replay, final plan)')
    args = parser.parse_args(argv)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    return run(args)


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
