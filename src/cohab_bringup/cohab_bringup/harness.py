"""The headless graph harness: cohab nodes as separate processes, driven and watched.

``make demo`` (``scripts/demo.py``), the ``bench/`` scripts and the integration tests run the
graph through it; it imports no test framework (pytest fixtures are in cohab_testing).

The discipline of launch_testing without launch: every process runs in a ROS domain of its
own (``free_domain``: domain_coordinator's scheme, a TCP port 32768 + id held while the id is
in use) with localhost-only discovery, in its own process group with the ``./cohab``
environment; a test waits for readiness (a line of output, lifecycle services, a message)
and tears everything down even when it fails (``Proc.stop`` ends the whole process group,
SIGINT first, SIGKILL last; an atexit hook catches what a crashed test left behind).

    with free_domain() as domain, Probe(domain) as probe, NodeGraph(domain, probe) as graph:
        graph.start_all()
        plans = probe.inbox('/robot/plan', RobotPlan)
        ...

``Probe`` is an rclpy node of the test process in that domain; it never spins in the
background: ``spin_until`` runs its executor in the caller's thread until a condition holds.
COHAB_TEST_ECHO=1 passes the nodes' output through (with ``pytest -s``).
"""

from __future__ import annotations

import atexit
import contextlib
import os
import random
import re
import signal
import socket
import subprocess
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

PORT_BASE = 32768
"""domain_coordinator's scheme: domain id N is taken while TCP port PORT_BASE + N is bound."""

NODES = {'belief': 'belief_node', 'recognition': 'recognition_node', 'planner': 'planner_node',
         'viz': 'viz_node'}
"""Graph role -> executable = node name."""


def cohab_argv(command: str, *args: str) -> list[str]:
    """The argv running a workspace executable, found where ``ros2 run`` looks.

    Every cohab package's ``lib/<package>/<command>`` on the ament index is searched (names
    are unique across packages); a command that is none of them is run from PATH.
    """
    from ament_index_python.packages import get_packages_with_prefixes

    for package, prefix in sorted(get_packages_with_prefixes().items()):
        path = Path(prefix) / 'lib' / package / command
        if package.startswith('cohab_') and os.access(path, os.X_OK):
            return [str(path), *args]
    return [command, *args]


@contextlib.contextmanager
def free_domain() -> Iterator[int]:
    """Reserve a free ROS_DOMAIN_ID (1..100) for the duration of the block."""
    start = random.randrange(100)
    for i in range(100):
        candidate = (start + i) % 100 + 1
        sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        try:
            sock.bind(('', PORT_BASE + candidate))
        except OSError:
            sock.close()
            continue
        try:
            yield candidate
        finally:
            sock.close()
        return
    raise RuntimeError('no free ROS domain id (ports 32769..32868 all taken)')


def ros_env(domain: int, **extra: str) -> dict[str, str]:
    """Environment of a child process: this one's, in ``domain``, localhost-only, unbuffered."""
    env = dict(os.environ)
    env.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1', RCUTILS_COLORIZED_OUTPUT='0')
    env.pop('ROS_STATIC_PEERS', None)
    env.update(extra)
    return env


# -- processes -------------------------------------------------------------------------------
_LIVE: set[Proc] = set()


@atexit.register
def _kill_leftovers() -> None:
    for proc in list(_LIVE):
        proc.kill()


class Proc:
    """A child process in its own process group; its output is collected line by line."""

    def __init__(self, name: str, argv: Sequence[str], env: dict[str, str],
                 echo: bool = False) -> None:
        self.name = name
        self.argv = list(argv)
        self.lines: list[str] = []
        self._cond = threading.Condition()
        self._echo = echo
        self.popen = subprocess.Popen(
            self.argv, env=env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT, text=True, bufsize=1, start_new_session=True)
        self.pgid = self.popen.pid  # start_new_session: the child leads its group
        _LIVE.add(self)
        self._reader = threading.Thread(target=self._read, name=f'{name}-output', daemon=True)
        self._reader.start()

    def _read(self) -> None:
        assert self.popen.stdout is not None
        for line in self.popen.stdout:
            line = line.rstrip('\n')
            if self._echo:
                print(line, flush=True)
            with self._cond:
                self.lines.append(line)
                self._cond.notify_all()
        with self._cond:
            self._cond.notify_all()

    @property
    def alive(self) -> bool:
        """Whether the process is still running."""
        return self.popen.poll() is None

    @property
    def output(self) -> str:
        """Everything the process printed so far."""
        with self._cond:
            return '\n'.join(self.lines)

    def tail(self, n: int = 40) -> str:
        """The last n lines of output, for failure messages."""
        with self._cond:
            return '\n'.join(self.lines[-n:])

    def wait_for_line(self, pattern: str, timeout: float, start: int = 0) -> str:
        """The first line (from index ``start``) matching the regex; TimeoutError otherwise."""
        regex = re.compile(pattern)
        deadline = time.monotonic() + timeout
        seen = start
        with self._cond:
            while True:
                for line in self.lines[seen:]:
                    if regex.search(line):
                        return line
                seen = len(self.lines)
                left = deadline - time.monotonic()
                if left <= 0 or (not self.alive and not self._reader.is_alive()):
                    state = 'running' if self.alive else f'exited {self.popen.returncode}'
                    raise TimeoutError(f'{self.name} ({state}): no line matching {pattern!r} '
                                       f'within {timeout:g} s; output:\n{self.tail()}')
                self._cond.wait(min(left, 0.2))

    def wait(self, timeout: float) -> int:
        """Wait for exit; return the exit code (TimeoutError if still running)."""
        try:
            code = self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            raise TimeoutError(f'{self.name} still running after {timeout:g} s; output:\n'
                               f'{self.tail()}') from None
        self._reader.join(timeout=2.0)
        return code

    def cpu_seconds(self) -> float:
        """CPU time the process has used so far (user + system, its threads included)."""
        fields = Path(f'/proc/{self.popen.pid}/stat').read_text().rsplit(')', 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')

    def group(self) -> dict[int, tuple[str, float]]:
        """The live processes of its group now: pid -> (command line, CPU seconds).

        CPU seconds count the process's own and those of its children it has reaped, so
        the sum over the group grows while short-lived children (Fast Downward) come and go.
        Zombies (ended, not yet reaped) are left out.
        """
        found = {}
        tick = os.sysconf('SC_CLK_TCK')
        for stat in Path('/proc').glob('[0-9]*/stat'):
            with contextlib.suppress(OSError, IndexError, ValueError):
                fields = stat.read_text().rsplit(')', 1)[1].split()
                if int(fields[2]) == self.pgid and fields[0] != 'Z':
                    argv = (stat.parent / 'cmdline').read_bytes().split(b'\0')
                    cpu = sum(int(f) for f in fields[11:15]) / tick
                    found[int(stat.parent.name)] = (b' '.join(argv).decode(errors='replace'),
                                                    cpu)
        return found

    def group_cpu(self) -> float:
        """CPU seconds of its process group so far (see ``group``)."""
        return sum(cpu for _, cpu in self.group().values())

    def children(self) -> dict[int, str]:
        """The process's children now: pid -> command line (arguments joined by spaces)."""
        found = {}
        for stat in Path('/proc').glob('[0-9]*/stat'):
            with contextlib.suppress(OSError, IndexError, ValueError):
                if int(stat.read_text().rsplit(')', 1)[1].split()[1]) == self.popen.pid:
                    argv = (stat.parent / 'cmdline').read_bytes().split(b'\0')
                    found[int(stat.parent.name)] = b' '.join(argv).decode(errors='replace')
        return found

    def signal_group(self, signum: int) -> None:
        """Send a signal to the whole process group (ignored if it is gone)."""
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(self.pgid, signum)

    def stop(self, timeout: float = 8.0) -> int | None:
        """Ctrl-C (SIGINT to the leader), then SIGTERM to the group, then SIGKILL to the group.

        The leader gets SIGINT alone first so a runner can shut its children down in
        order; whatever is left of the group is killed in the end, always.
        """
        code = None
        try:
            for signum, wait in ((signal.SIGINT, timeout), (signal.SIGTERM, 3.0)):
                if not self.alive:
                    break
                if signum == signal.SIGINT:
                    with contextlib.suppress(ProcessLookupError):
                        self.popen.send_signal(signum)
                else:
                    self.signal_group(signum)
                with contextlib.suppress(subprocess.TimeoutExpired):
                    self.popen.wait(wait)
            code = self.popen.poll()
        finally:
            self.kill()
        return code

    def kill(self) -> None:
        """SIGKILL the whole group at once (children included) and reap the leader."""
        self.signal_group(signal.SIGKILL)
        with contextlib.suppress(subprocess.TimeoutExpired):
            self.popen.wait(5.0)
        if self.popen.stdout is not None:
            self._reader.join(timeout=2.0)
        _LIVE.discard(self)

    def __enter__(self) -> Proc:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


def spawn(name: str, command: str, *args: str, domain: int, echo: bool = False,
          env: dict[str, str] | None = None) -> Proc:
    """Start ``./cohab command args`` in ``domain`` (own process group, localhost-only)."""
    return Proc(name, cohab_argv(command, *args), env or ros_env(domain), echo)


# -- the test process's own node ---------------------------------------------------------------
@dataclass
class Inbox:
    """Messages received on one topic, each with its receive time (time.monotonic())."""

    topic: str
    items: list[tuple[float, Any]] = field(default_factory=list)

    @property
    def messages(self) -> list[Any]:
        """The messages, oldest first."""
        return [m for _, m in self.items]

    @property
    def last(self) -> Any:
        """The newest message (None if nothing arrived)."""
        return self.items[-1][1] if self.items else None

    def clear(self) -> None:
        """Forget what arrived so far."""
        self.items.clear()

    def __len__(self) -> int:
        return len(self.items)


class Probe:
    """An rclpy node in a given domain, in a context of its own, spun by the caller."""

    def __init__(self, domain: int, name: str = 'probe') -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor

        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        self.domain = domain
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def close(self) -> None:
        """Destroy the node and shut the context down."""
        import rclpy

        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)

    def __enter__(self) -> Probe:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def spin_for(self, seconds: float) -> None:
        """Process callbacks for a while."""
        deadline = time.monotonic() + seconds
        while (left := deadline - time.monotonic()) > 0:
            self.executor.spin_once(timeout_sec=min(left, 0.05))

    def spin_until(self, condition: Callable[[], object], timeout: float,
                   what: str = 'condition') -> Any:
        """Spin until condition() is truthy; return its value, TimeoutError after timeout."""
        deadline = time.monotonic() + timeout
        while True:
            value = condition()
            if value:
                return value
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError(f'{what}: not reached within {timeout:g} s')
            self.executor.spin_once(timeout_sec=min(left, 0.05))

    def inbox(self, topic: str, msg_type: type, latched: bool = True, depth: int = 100) -> Inbox:
        """Subscribe a topic (reliable; transient_local when latched) and collect messages."""
        from cohab_ros.qos import event_qos, state_qos

        box = Inbox(topic)
        qos = state_qos(depth) if latched else event_qos(depth)
        self.node.create_subscription(
            msg_type, topic, lambda msg: box.items.append((time.monotonic(), msg)), qos)
        return box

    def call(self, srv_type: type, name: str, request: Any, timeout: float = 10.0) -> Any:
        """Call a service (waiting for it to appear first); TimeoutError on no answer."""
        client = self.node.create_client(srv_type, name)
        try:
            self.spin_until(client.service_is_ready, timeout, f'service {name}')
            future = client.call_async(request)
            self.spin_until(future.done, timeout, f'answer of {name}')
            return future.result()
        finally:
            self.node.destroy_client(client)

    def lifecycle(self, node_name: str):
        """A LifecycleClient of ``/node_name`` driven by this probe's executor."""
        from .lifecycle_client import LifecycleClient

        return LifecycleClient(self.node, self.executor, '/' + node_name.lstrip('/'))


# -- the node graph as separate processes -------------------------------------------------------
class NodeGraph:
    """belief, recognition and planner nodes as separate processes, activated by a Probe."""

    def __init__(self, domain: int, probe: Probe, params: dict[str, dict[str, Any]] | None = None,
                 echo: bool | None = None) -> None:
        self.domain = domain
        self.probe = probe
        self.echo = bool(os.environ.get('COHAB_TEST_ECHO')) if echo is None else echo
        self.procs: dict[str, Proc] = {}
        self._tmp = tempfile.TemporaryDirectory(prefix='cohab-graph-')
        self.params_file = Path(self._tmp.name) / 'params.yaml'
        self.params_file.write_text(params_yaml(params or {}))

    def start(self, role: str, name: str | None = None, *ros_args: str,
              timeout: float = 30.0) -> Proc:
        """Start one node (role: belief/recognition/planner/viz) and bring it to active.

        ``name`` (default: the executable) renames the node; ``ros_args`` are extra ROS
        arguments such as ``-r`` remappings.
        """
        exe = NODES[role]
        node_name = name or exe
        args = ['--ros-args', '--params-file', str(self.params_file)]
        if name:
            args += ['-r', f'__node:={name}']
        # A node killed under this name leaves its participant (and lifecycle services) in
        # the graph until its DDS lease expires (~20 s): service_is_ready() is then true at
        # once. So: client endpoints first (the new node learns them with the probe's
        # participant), then wait until the probe sees one more node of that name. A request
        # that still reaches only the dead server is re-sent by LifecycleClient.change, and
        # one that arrives twice is refused by the node without harm (GuardedLifecycleNode).
        client = self.probe.lifecycle(node_name)
        before = self._count(node_name)
        proc = spawn(node_name, exe, *args, *ros_args, domain=self.domain, echo=self.echo)
        self.procs[node_name] = proc
        try:
            if before:
                self.probe.spin_until(lambda: self._count(node_name) > before or not proc.alive,
                                      timeout, f'restarted {node_name} discovered')
            client.wait(timeout, alive=lambda: proc.alive)
            client.configure(timeout)
            client.activate(timeout)
        except Exception as err:
            raise RuntimeError(f'{node_name} did not become active: {err}\n'
                               f'output:\n{proc.tail()}') from err
        return proc

    def _count(self, node_name: str) -> int:
        return sum(1 for name, ns in self.probe.node.get_node_names_and_namespaces()
                   if name == node_name and ns == '/')

    def start_all(self, timeout: float = 30.0) -> None:
        """Start belief, recognition and planner (downstream first: nothing published is lost)."""
        for role in ('planner', 'recognition', 'belief'):
            self.start(role, timeout=timeout)

    def kill(self, node_name: str) -> None:
        """SIGKILL one node's process (no clean shutdown: a crash)."""
        proc = self.procs.pop(node_name)
        proc.kill()

    def stop(self, node_name: str) -> int | None:
        """Stop one node's process cleanly."""
        return self.procs.pop(node_name).stop()

    def close(self) -> None:
        """Stop every process (always), then remove the parameters file."""
        try:
            for name in list(self.procs):
                self.procs.pop(name).stop()
        finally:
            self._tmp.cleanup()

    def __enter__(self) -> NodeGraph:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def params_yaml(params: dict[str, dict[str, Any]]) -> str:
    """A ROS parameters file: ``{node_name: {param: value}}``, plus ``/**`` for all nodes."""
    import yaml

    doc = {node: {'ros__parameters': values} for node, values in params.items()}
    if not doc:
        doc = {'/**': {'ros__parameters': {'scenario': 'usar'}}}
    return yaml.safe_dump(doc, sort_keys=True)


# -- long recognition updates ---------------------------------------------------------------
LONG_UPDATE = 300
"""Observations of the usar commander in ``long_update('fd')``."""
LONG_SEARCHES = {'fd': {'planner': 'fd'}, 'internal': {'planner': 'internal'},
                 'internal-jobs2': {'planner': 'internal', 'jobs': 2}}
"""Backends of ``long_update``: Fast Downward processes (the usar commander after
LONG_UPDATE observations), the in-process A* and two worker processes (a building)."""


def long_update(search: str, folder: Path) -> tuple[dict[str, Any], Any, str]:
    """A recognition update of tens of seconds on a backend of LONG_SEARCHES.

    Returns the recognition_node parameters (exact, searches of up to 600 s), the
    BeliefState to publish (the usar commander walking room8 -> room5 -> room8 ...
    LONG_UPDATE steps, or the human of a generated 200-room building written into
    ``folder``, before any observation) and the text the node logs when the update ends.
    """
    from cohab_belief.belief import load_beliefs
    from cohab_core.building import BuildingSpec, generate, write
    from cohab_core.human import Observation
    from cohab_core.scenario import load_scenario
    from cohab_ros.convert.observations import belief_to_msg

    params: dict[str, Any] = {'method': 'exact', 'search_seconds': 600.0,
                              **LONG_SEARCHES[search]}
    if search == 'fd':
        belief = load_beliefs(load_scenario('usar'))['commander']
        moves = (('move', ('commander', 'room8', 'room5')),
                 ('move_reverse', ('commander', 'room5', 'room8')))
        for step in range(1, LONG_UPDATE + 1):
            action, args = moves[(step - 1) % 2]
            belief.observe(Observation('commander', action, args, step))
        return params, belief_to_msg(belief.snapshot()), f'{LONG_UPDATE} observations'
    spec = BuildingSpec(rooms=200, resources=10, humans=1, seed=1)
    path = write(generate(spec), folder / spec.name)
    params['scenario'] = str(path)
    belief = load_beliefs(load_scenario(path))['human1']
    return params, belief_to_msg(belief.snapshot()), '0 observations'


def run(command: str, *args: str, domain: int,
        timeout: float = 60.0) -> subprocess.CompletedProcess:
    """Run ``./cohab command args`` to completion in ``domain``; output captured as text."""
    proc = Proc(command, cohab_argv(command, *args), ros_env(domain))
    try:
        code = proc.wait(timeout)
    finally:
        proc.stop()
    return subprocess.CompletedProcess(proc.argv, code, proc.output, '')
