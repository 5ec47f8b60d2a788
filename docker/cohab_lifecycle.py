#!/usr/bin/env python3
"""cohab-lifecycle: bring lifecycle nodes to ``active``, keep them there, check their state.

The lifecycle manager and the health check of the compose deployment (docker/compose.yaml),
installed in the image as ``/usr/local/bin/cohab-lifecycle``; it drives the nodes through
cohab_bringup's LifecycleClient, as ``./cohab graph`` does::

    cohab-lifecycle check NODE [--timeout S] [--ros-args ...]
    cohab-lifecycle bringup NODE... [--name NAME] [--period S] [--wait S] [--once] [--ros-args ...]

``check``: exit 0 if NODE (a full name, e.g. ``/planner_node``) answers ``get_state`` with
``active`` within ``--timeout`` seconds (default 10), else exit 1 with one line on stderr saying
what it found (no lifecycle services, no answer, or the state).

``bringup``: every ``--period`` seconds (default 2) the NODEs are walked in the order given
(data-flow order): an unconfigured node is configured, an inactive one activated, and the walk
stops at the first node that is not active after that, so no node is activated before the
ones listed ahead of it. A node restarted by its container (``restart: on-failure``) comes back
unconfigured and is brought up again. One line per transition made, per change of a node's
trouble (no lifecycle services yet, a refused transition) and when every node is active, not
one per walk. It runs until SIGINT or SIGTERM (exit 0) and leaves the nodes as they are; with
``--once`` it exits 0 as soon as every node is active and 1 if they are not all active after
``--wait`` seconds (default 60). The manager's own node is ``--name`` (default cohab_bringup),
the check's a hidden ``_cohab_health_<host>_<pid>``. Exit status 2: bad usage.
"""

from __future__ import annotations

import argparse
import os
import re
import signal
import socket
import sys
import time
from collections.abc import Callable
from typing import TextIO

MAX_NODES = 100
NODE_NAME = re.compile(r'(/[A-Za-z_][A-Za-z0-9_]*)+')
PROG = 'cohab-lifecycle'


def say(text: str, stream: TextIO | None = None) -> None:
    """One line of ours, flushed (docker logs shows it as it happens)."""
    stream = stream or sys.stdout
    stream.write(f'{PROG}: {text}\n')
    stream.flush()


def bounded(low: float, high: float) -> Callable[[str], float]:
    """An argparse type: a number of seconds in (low, high]."""
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f'{text!r} is not a number') from None
        if not low < value <= high:
            raise argparse.ArgumentTypeError(f'{text} is not in ({low:g}, {high:g}] s')
        return value
    return parse


def node_name(text: str) -> str:
    """An argparse type: a node's full name, ``planner_node`` read as ``/planner_node``."""
    name = text if text.startswith('/') else '/' + text
    if not NODE_NAME.fullmatch(name):
        raise argparse.ArgumentTypeError(
            f'{text!r} is not a node name (e.g. /planner_node or /medic/belief_node)')
    return name


def health_node_name() -> str:
    """``_cohab_health_<host>_<pid>``: hidden, and unique across containers (own pid spaces)."""
    host = re.sub(r'[^A-Za-z0-9_]', '_', socket.gethostname())[:32]
    return f'_cohab_health_{host}_{os.getpid()}'


def split_ros_args(argv: list[str]) -> tuple[list[str], list[str]]:
    """(own arguments, ROS arguments): everything from ``--ros-args`` on is ROS's."""
    if '--ros-args' in argv:
        at = argv.index('--ros-args')
        return argv[:at], argv[at:]
    return argv, []


def parse_args(argv: list[str]) -> argparse.Namespace:
    """The command line (without the ROS arguments)."""
    parser = argparse.ArgumentParser(
        prog=PROG, description='Bring cohab lifecycle nodes to active and keep them there, or '
        'check that one is active.')
    commands = parser.add_subparsers(dest='command', required=True)
    check = commands.add_parser('check', help='exit 0 if NODE is active, else 1')
    check.add_argument('node', type=node_name, help='full node name, e.g. /planner_node')
    check.add_argument('--timeout', type=bounded(0, 600), default=10.0, metavar='S',
                       help='seconds to wait for its services and its answer (default 10)')
    bringup = commands.add_parser('bringup', help='configure and activate NODEs in order and '
                                  'keep them active')
    bringup.add_argument('nodes', nargs='+', type=node_name, metavar='NODE',
                         help='full node names in data-flow order')
    bringup.add_argument('--name', default='cohab_bringup',
                         help="this manager's node name (default cohab_bringup)")
    bringup.add_argument('--period', type=bounded(0, 3600), default=2.0, metavar='S',
                         help='seconds between two walks over the nodes (default 2)')
    bringup.add_argument('--wait', type=bounded(0, 86400), default=60.0, metavar='S',
                         help='with --once: give up after S seconds (default 60); also the '
                         'time limit of one transition')
    bringup.add_argument('--once', action='store_true',
                         help='exit once every node is active instead of supervising them')
    args = parser.parse_args(argv)
    if args.command == 'bringup':
        if len(args.nodes) > MAX_NODES:
            parser.error(f'{len(args.nodes)} nodes: at most {MAX_NODES}')
        repeated = sorted({n for n in args.nodes if args.nodes.count(n) > 1})
        if repeated:
            parser.error(f'{", ".join(repeated)} named twice')
        if not re.fullmatch(r'[A-Za-z_][A-Za-z0-9_]*', args.name):
            parser.error(f'--name {args.name!r}: not a node name')
    return args


class Manager:
    """Walks the nodes toward ``active``, one LifecycleClient each, reporting changes once."""

    def __init__(self, node, executor, names: list[str], timeout: float) -> None:
        from cohab_bringup.lifecycle_client import LifecycleClient

        self.names = names
        self.timeout = timeout
        self.clients = {name: LifecycleClient(node, executor, name) for name in names}
        self.trouble: dict[str, str] = {}

    def note(self, name: str, trouble: str) -> None:
        """Report a node's trouble when it differs from the last one reported."""
        if self.trouble.get(name) != trouble:
            self.trouble[name] = trouble
            say(f'{name}: {trouble}', sys.stderr)

    def bring_up(self, name: str) -> bool:
        """One node one walk toward active; whether it is active now."""
        from cohab_bringup.lifecycle_client import LifecycleError
        from lifecycle_msgs.msg import State

        client = self.clients[name]
        try:
            try:
                client.wait(min(self.timeout, 1.0))
            except LifecycleError:
                self.note(name, 'no lifecycle services yet')
                return False
            state, label = client.state(min(self.timeout, 5.0))
            if state == State.PRIMARY_STATE_UNCONFIGURED:
                client.configure(self.timeout)
                say(f'{name}: configured')
                state = State.PRIMARY_STATE_INACTIVE
            if state == State.PRIMARY_STATE_INACTIVE:
                client.activate(self.timeout)
                say(f'{name}: activated')
                state = State.PRIMARY_STATE_ACTIVE
        except LifecycleError as err:
            self.note(name, str(err).removeprefix(f'{name}: '))
            return False
        if state == State.PRIMARY_STATE_ACTIVE:
            self.trouble.pop(name, None)
            return True
        if state == State.PRIMARY_STATE_FINALIZED:
            self.note(name, 'finalized: only a restart of its process brings it back')
        else:
            self.note(name, f'{label}: waiting for its transition to end')
        return False

    def walk(self) -> bool:
        """Every node in order until one is not active; whether all are."""
        return all(self.bring_up(name) for name in self.names)


def bringup(args: argparse.Namespace, node, executor, stopping: list[str]) -> int:
    """The ``bringup`` command; its exit status."""
    manager = Manager(node, executor, args.nodes, args.wait)
    deadline = time.monotonic() + args.wait
    all_active = False
    while not stopping:
        if manager.walk():
            if not all_active:
                say(f'all {len(args.nodes)} nodes active: {" ".join(args.nodes)}')
            all_active = True
            if args.once:
                return 0
        else:
            all_active = False
            if args.once and time.monotonic() > deadline:
                say(f'not every node active after {args.wait:g} s', sys.stderr)
                return 1
        pause_until = time.monotonic() + args.period
        while not stopping and time.monotonic() < pause_until:
            executor.spin_once(timeout_sec=min(0.1, max(0.0, pause_until - time.monotonic())))
    say(f'{stopping[0]}: stopping (the nodes stay as they are)')
    return 0


def check(args: argparse.Namespace, node, executor) -> int:
    """The ``check`` command; its exit status."""
    from cohab_bringup.lifecycle_client import LifecycleClient, LifecycleError

    client = LifecycleClient(node, executor, args.node)
    began = time.monotonic()
    try:
        client.wait(args.timeout)
        _, label = client.state(max(0.5, args.timeout - (time.monotonic() - began)))
    except LifecycleError as err:
        say(str(err), sys.stderr)
        return 1
    if label != 'active':
        say(f'{args.node}: {label}, not active', sys.stderr)
        return 1
    print(f'{args.node}: active', flush=True)
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run one command; see the module docstring."""
    own, ros_args = split_ros_args(sys.argv[1:] if argv is None else argv)
    args = parse_args(own)
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    stopping: list[str] = []

    def on_signal(signum: int, frame: object) -> None:
        stopping.append(signal.Signals(signum).name)

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    rclpy.init(args=[PROG, *ros_args], signal_handler_options=SignalHandlerOptions.NO)
    name = args.name if args.command == 'bringup' else health_node_name()
    node = rclpy.create_node(name)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        if args.command == 'check':
            return check(args, node, executor)
        return bringup(args, node, executor, stopping)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())
