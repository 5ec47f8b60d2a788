"""lifecycle_manager: bring cohab lifecycle nodes to ``active``, keep them there, respawn them.

The one lifecycle manager of the project. ``./cohab graph`` and ``./cohab sim`` run their node
processes through it (bring-up, ``--respawn``, bring-down), the launch file starts it as a
node for ``autostart`` (cohab.launch.py), and the compose deployment runs it as its
``bringup`` services and its healthchecks (docker/compose.yaml). Every lifecycle request goes
through cohab_bringup's LifecycleClient::

    lifecycle_manager check NODE [--timeout S] [--ros-args ...]
    lifecycle_manager bringup NODE... [--name NAME] [--period S] [--wait S] [--once]
                      [--ros-args ...]

``check``: exit 0 if NODE (a full name, e.g. ``/planner_node``) answers ``get_state`` with
``active`` within ``--timeout`` seconds (default 10), else exit 1 with one line on stderr saying
what it found (no lifecycle services, no answer, or the state).

``bringup``: every ``--period`` seconds (default 2) the NODEs are walked in the order given
(data-flow order): an unconfigured node is configured, an inactive one activated, and the walk
stops at the first node that is not active after that, so no node is activated before the
ones listed ahead of it. A node whose process was restarted (a container's ``restart:
on-failure``, launch's ``respawn``) comes back unconfigured and is brought up again. One line
per transition made, per change of a node's trouble (no lifecycle services yet, a refused
transition) and when every node is active, not one per walk. It runs until SIGINT or SIGTERM
(exit 0) and leaves the nodes as they are; with ``--once`` it exits 0 as soon as every node is
active and 1 if they are not all active after ``--wait`` seconds (default 60). The manager's
own node is ``--name`` (default cohab_bringup), the check's a hidden
``_cohab_health_<host>_<pid>``. Exit status 2: bad usage.

As a module: ``Child`` (a node process that dies with its parent) and ``terminate``, and
``LifecycleManager``, which owns one LifecycleClient per node and, when it was given the
nodes' processes, restarts a dead one (``respawn``: at most ``RESPAWN_LIMIT`` times within
``RESPAWN_WINDOW`` s) and brings it back to active.
"""

from __future__ import annotations

import argparse
import contextlib
import ctypes
import os
import re
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TextIO

MAX_NODES = 100
NODE_NAME = re.compile(r'(/[A-Za-z_][A-Za-z0-9_]*)+')
PROG = 'lifecycle_manager'
PR_SET_PDEATHSIG = 1
RESPAWN_LIMIT = 5
RESPAWN_WINDOW = 60.0
"""A node that died RESPAWN_LIMIT times within RESPAWN_WINDOW s is not respawned again."""
try:
    _PRCTL = ctypes.CDLL('libc.so.6', use_errno=True).prctl
except (OSError, AttributeError):
    _PRCTL = None


def write_line(stream: TextIO, text: str) -> None:
    """Write ``text`` and its newline in one call, then flush."""
    stream.write(text + '\n')
    stream.flush()


# -- node processes ---------------------------------------------------------------------------
def _die_with_parent() -> None:
    """Child side (before exec): get SIGTERM when the parent dies, however it dies.

    ``prctl`` is looked up in the parent beforehand: a respawn forks a process with threads,
    where the child must not load anything before exec.
    """
    if _PRCTL is not None:
        _PRCTL(PR_SET_PDEATHSIG, signal.SIGTERM)


def executable(package: str, name: str) -> Path:
    """install/<package>/lib/<package>/<name> (where ``ros2 run`` looks)."""
    from ament_index_python.packages import get_package_prefix
    path = Path(get_package_prefix(package)) / 'lib' / package / name
    if not os.access(path, os.X_OK):
        raise FileNotFoundError(f'{path}: no such executable (run make bootstrap)')
    return path


@dataclass
class Child:
    """One node process, started (and restarted, once exited) by ``start``."""

    name: str
    """The node's full name without the leading slash, e.g. ``medic/belief_node``."""
    command: tuple[str, ...]
    log: TextIO | None = None
    """Where its output goes (None: this terminal)."""
    process: subprocess.Popen | None = None

    def start(self) -> Child:
        """Start the process (own session, dying with the parent), return self; also a restart."""
        self.process = subprocess.Popen(
            self.command, stdin=subprocess.DEVNULL, stdout=self.log,
            stderr=subprocess.STDOUT if self.log else None,
            start_new_session=True,  # Ctrl-C reaches only the parent, which shuts them down
            preexec_fn=_die_with_parent)
        return self

    def alive(self) -> bool:
        """Whether the process still runs."""
        return self.process is not None and self.process.poll() is None


def terminate(children: Sequence[Child], grace: float = 5.0) -> None:
    """End the processes: SIGINT, then SIGTERM, then SIGKILL, waiting ``grace`` each."""
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        running = [c for c in children if c.alive()]
        if not running:
            return
        for child in running:
            with contextlib.suppress(ProcessLookupError):
                child.process.send_signal(sig)
        deadline = time.monotonic() + grace
        for child in running:
            with contextlib.suppress(subprocess.TimeoutExpired):
                child.process.wait(timeout=max(0.0, deadline - time.monotonic()))


# -- the manager ------------------------------------------------------------------------------
@dataclass
class Managed:
    """One managed node: how it is named in messages, its client, its process if ours."""

    name: str
    client: object  # LifecycleClient
    child: Child | None = None
    respawns: list[float] = field(default_factory=list)
    """When it was respawned (monotonic seconds), the last RESPAWN_WINDOW s of them."""


class LifecycleManager:
    """Brings a set of lifecycle nodes to active in order and keeps them there.

    ``names`` name the nodes in data-flow order, as the messages show them: a full name
    (``/medic/belief_node``) or one without its leading slash; ``children``, when given,
    are their processes in the same order, which ``watch`` respawns. ``timeout`` bounds
    each wait and transition. Trouble is reported through ``log``, progress through ``say``.
    """

    def __init__(self, node: object, executor: object, names: Sequence[str], timeout: float, *,
                 log: Callable[[str], None], say: Callable[[str], None] | None = None,
                 children: Sequence[Child] = ()) -> None:
        from .lifecycle_client import LifecycleClient

        if children and [c.name for c in children] != list(names):
            raise ValueError('children must be the processes of names, in their order')
        self.timeout = timeout
        self.log = log
        self.say = say or log
        processes = list(children) or [None] * len(names)
        self.nodes = [Managed(name, LifecycleClient(node, executor, '/' + name.lstrip('/')),
                              child) for name, child in zip(names, processes, strict=True)]
        self.trouble: dict[str, str] = {}

    # -- a graph of processes of our own -----------------------------------------------------
    def bring_up(self, stopping: Sequence[str] = ()) -> None:
        """Wait for every node's services, configure all, then activate all; LifecycleError."""
        for managed in self.nodes:
            child = managed.child
            managed.client.wait(self.timeout, alive=lambda c=child: (
                c is None or c.alive()) and not stopping)
        for managed in self.nodes:
            managed.client.configure(self.timeout)
        for managed in self.nodes:
            managed.client.activate(self.timeout)

    def watch(self, respawn: bool, stopping: Sequence[str] = ()) -> bool:
        """Whether every node process runs (after respawning the dead ones, if ``respawn``).

        A dead process without ``respawn``, or one that could not be brought back, is logged
        and gives False.
        """
        dead = [m for m in self.nodes if m.child is not None and not m.child.alive()]
        if dead and not respawn:
            self.log(f'{dead[0].name} exited with status {dead[0].child.process.returncode}')
            return False
        return all(self.respawn(managed, stopping) for managed in dead)

    def respawn(self, managed: Managed, stopping: Sequence[str] = ()) -> bool:
        """Start a dead node again and bring it to active; False (logged) if that failed.

        The dead process's lifecycle services stay in the ROS graph until its DDS lease
        expires, so ``wait`` may return at once: the new process counts as up when its
        ``get_state`` answers (a dead one cannot). ``LifecycleClient.change`` re-sends a
        request that reached only the dead one.
        """
        from .lifecycle_client import LifecycleError

        child, client = managed.child, managed.client
        status = child.process.returncode
        now = time.monotonic()
        recent = [t for t in managed.respawns if now - t < RESPAWN_WINDOW]
        if len(recent) >= RESPAWN_LIMIT:
            self.log(f'{managed.name} exited with status {status}: respawned {len(recent)} '
                     f'times within {RESPAWN_WINDOW:g} s already, giving up')
            return False
        managed.respawns = [*recent, now]
        self.log(f'{managed.name} exited with status {status}: respawning')
        child.start()

        def alive() -> bool:
            return child.alive() and not stopping

        try:
            client.wait(self.timeout, alive)
            deadline = time.monotonic() + self.timeout
            while True:
                try:
                    client.state(timeout=0.5)
                    break
                except LifecycleError:
                    if not alive() or time.monotonic() > deadline:
                        raise
            client.configure(self.timeout)
            client.activate(self.timeout)
        except LifecycleError as err:
            if stopping:
                return True  # the run ends anyway
            self.log(f'{managed.name}: respawned but not active: {err}')
            return False
        self.log(f'{managed.name} respawned (pid {child.process.pid}), active')
        return True

    def bring_down(self, log: Callable[[str], None] | None = None) -> None:
        """Shut down every node whose process lives; failures are logged, not raised."""
        from .lifecycle_client import LifecycleError

        for managed in self.nodes:
            if managed.child is not None and not managed.child.alive():
                continue
            try:
                managed.client.shutdown(timeout=self.timeout)
            except LifecycleError as err:
                (log or self.log)(f'shutdown: {err}')

    # -- nodes started by someone else (launch, containers) ----------------------------------
    def note(self, name: str, trouble: str) -> None:
        """Report a node's trouble when it differs from the last one reported."""
        if self.trouble.get(name) != trouble:
            self.trouble[name] = trouble
            self.log(f'{name}: {trouble}')

    def advance(self, managed: Managed) -> bool:
        """One node one step toward active; whether it is active now."""
        from lifecycle_msgs.msg import State

        from .lifecycle_client import LifecycleError

        name, client = managed.name, managed.client
        try:
            try:
                client.wait(min(self.timeout, 1.0))
            except LifecycleError:
                self.note(name, 'no lifecycle services yet')
                return False
            state, label = client.state(min(self.timeout, 5.0))
            if state == State.PRIMARY_STATE_UNCONFIGURED:
                client.configure(self.timeout)
                self.say(f'{name}: configured')
                state = State.PRIMARY_STATE_INACTIVE
            if state == State.PRIMARY_STATE_INACTIVE:
                client.activate(self.timeout)
                self.say(f'{name}: activated')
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
        return all(self.advance(managed) for managed in self.nodes)

    def supervise(self, executor: object, stopping: Sequence[str], period: float,
                  once: bool, wait: float) -> int:
        """The ``bringup`` command: walk every ``period`` s; the exit status.

        Until a signal (0), or with ``once`` until all are active (0) or ``wait`` s have
        passed (1).
        """
        deadline = time.monotonic() + wait
        all_active = False
        while not stopping:
            if self.walk():
                if not all_active:
                    names = ' '.join(m.name for m in self.nodes)
                    self.say(f'all {len(self.nodes)} nodes active: {names}')
                all_active = True
                if once:
                    return 0
            else:
                all_active = False
                if once and time.monotonic() > deadline:
                    self.log(f'not every node active after {wait:g} s')
                    return 1
            pause_until = time.monotonic() + period
            while not stopping and time.monotonic() < pause_until:
                executor.spin_once(timeout_sec=min(0.1, max(0.0, pause_until - time.monotonic())))
        self.say(f'{stopping[0]}: stopping (the nodes stay as they are)')
        return 0


# -- the executable ---------------------------------------------------------------------------
def say(text: str, stream: TextIO | None = None) -> None:
    """One line of ours, flushed (docker logs shows it as it happens)."""
    write_line(stream or sys.stdout, f'{PROG}: {text}')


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


def check(args: argparse.Namespace, node: object, executor: object) -> int:
    """The ``check`` command; its exit status."""
    from .lifecycle_client import LifecycleClient, LifecycleError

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
        manager = LifecycleManager(node, executor, args.nodes, args.wait,
                                   log=lambda text: say(text, sys.stderr), say=say)
        return manager.supervise(executor, stopping, args.period, args.once, args.wait)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())
