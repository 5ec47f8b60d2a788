"""graph: run the cohab node graph without the ros2 CLI (``./cohab graph SCENARIO``).

Starts belief_node, recognition_node and planner_node (and viz_node, see below) as separate
processes, each with
``--ros-args --params-file FILE --params-file OVERRIDES`` (OVERRIDES: a temporary file
with ``scenario``, the ``--param`` values and the node's own ``agent``, keyed by the
node's full name so that they win over FILE's ``/**/NODE`` sections), brings them
through configure and activate via their lifecycle services (``lifecycle_manager``, as the
launch file and the docker deployment do), prints ``graph active``
(flushed) when all are active, and on Ctrl-C, SIGTERM, an error, ``--exit-after-plans``
or ``--timeout`` deactivates and shuts them down, then ends their processes (SIGINT,
SIGTERM, SIGKILL, in that order, as needed). The children die with the runner even if it is killed.

A node process that dies ends the run (status 1), unless ``--respawn``: then it is started
again with the same command, brought back to active (``graph: NODE exited with status S:
respawning``, then ``graph: NODE respawned (pid P), active``), and the graph converges to
the plan it had, from the latched topics. A node that dies ``RESPAWN_LIMIT`` times within
``RESPAWN_WINDOW`` seconds, or does not come back to active, ends the run (status 1).

Several humans (section 2.3): one belief_node per human of the scenario (``--agents a,b``
chooses some), each as ``/<agent>/belief_node`` with ``agent: <agent>`` and
``-r belief/state:=/belief/state -r human/observations:=/human/observations``, all
feeding the one recognition_node (see ``humans.py``). A scenario with one human and no
``--agents`` runs a single ``/belief_node`` in the root namespace.

With ``--print`` it subscribes to the graph's outputs and prints every goal posterior,
a compact view of every profile set and every robot plan in the paper's listing format.

Every runner (``graph``, ``sim``) also starts ``viz_node`` (cohab_viz) after the nodes of its
graph, unless ``--no-viz``: the scene as a latched MarkerArray on ``/cohab/markers`` for RViz2
or Foxglove (``run_command`` adds it, ``VIZ``).

Before any node starts, when ``--params`` or ``-p`` is given, every node's parameters are
checked as the node itself will check them (``preflight``, about 2-5 s): a value out of its
range, of another type or refused by the node, and a ``-p NAME`` that no node of the run
declares, each get one line and status 2.

Exit status: 0 after a clean stop (signal, --exit-after-plans reached, --timeout without
--exit-after-plans), 1 if a node failed, died (without --respawn) or too few plans arrived,
2 on bad usage (including a scenario that cannot be read, ``--agents`` naming no human of
it and a refused parameter).

The machinery is shared with ``sim`` (``cohab_bringup.sim``, a closed-loop episode): a
``NodeSpec`` list, ``run_graph(args, specs, RunnerClass)`` (spawn, bring up, ``Runner.run``,
bring down, terminate; signals handled) and ``add_graph_arguments`` / ``check_graph_arguments``
for the options both take (``--params``, ``-p``, ``--timeout``, ``--wait``, ``--log``,
``--log-level``, ``--no-viz``). A subclass of ``Runner`` sets ``prog``, subscribes what it
needs, decides when to stop (``stop_reason``) and what a timeout means (``timed_out``).
"""

from __future__ import annotations

import argparse
import contextlib
import signal
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

import yaml
from cohab_core.errors import CohabError
from cohab_core.textfile import check_path

from .humans import belief_nodes, parse_agents, scenario_humans
from .lifecycle_manager import (
    RESPAWN_LIMIT,
    RESPAWN_WINDOW,
    Child,
    LifecycleManager,
    executable,
    terminate,
    write_line,
)
from .preflight import check_parameters

# Node name = executable, package; in data-flow order (activation order).
NODES = (('belief_node', 'cohab_belief'), ('recognition_node', 'cohab_recognition'),
         ('planner_node', 'cohab_planner'))


def default_params_file() -> Path | None:
    """share/cohab_bringup/config/params.yaml of the installed package, if any."""
    try:
        from ament_index_python.packages import get_package_share_directory
        path = Path(get_package_share_directory('cohab_bringup')) / 'config' / 'params.yaml'
    except (ImportError, LookupError):
        return None
    return path if path.is_file() else None


@dataclass(frozen=True)
class NodeSpec:
    """One node to start: full name (no leading slash), executable, own arguments."""

    name: str
    package: str
    executable: str
    ros_args: tuple[str, ...] = ()
    parameters: tuple[tuple[str, object], ...] = ()
    """Parameters of this node alone (they win over ``-p``), any YAML value."""


VIZ = NodeSpec('viz_node', 'cohab_viz', 'viz_node')
"""The markers node (``/cohab/markers``) every runner starts after its graph's nodes."""


def with_viz(args: argparse.Namespace, specs: list[NodeSpec]) -> list[NodeSpec]:
    """``specs`` and the viz node last, unless ``--no-viz`` (or it is there already)."""
    if not getattr(args, 'viz', True) or any(s.name == VIZ.name for s in specs):
        return list(specs)
    return [*specs, VIZ]


def scenario_name(args: argparse.Namespace) -> str:
    """The scenario the nodes get: SCENARIO, unless a ``-p scenario:=`` overrides it."""
    name = args.scenario
    for assignment in args.param:
        key, _, value = assignment.partition(':=')
        if key.strip() == 'scenario':
            name = value
    return name


def node_specs(args: argparse.Namespace) -> list[NodeSpec]:
    """The graph's nodes: one belief node per chosen human, then recognition and planner.

    ValueError if the scenario cannot be read or ``--agents`` names no human of it.
    """
    humans = scenario_humans(scenario_name(args))
    specs = [NodeSpec(b.name, 'cohab_belief', 'belief_node', tuple(b.ros_args()),
                      tuple(b.parameters.items()))
             for b in belief_nodes(humans, args.agents)]
    specs += [NodeSpec(name, package, name) for name, package in NODES[1:]]
    return specs


def _param_value(text: str) -> object:
    """A ``-p`` value as rcl reads it: YAML (``16`` is an integer), else the text."""
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError:
        return text
    return text if value is None or isinstance(value, dict) else value


def overrides_yaml(args: argparse.Namespace, specs: list[NodeSpec]) -> str:
    """The parameters file passed after ``--params``: scenario, ``--param``s, per-node values.

    Keyed by each node's full name, e.g. ``/medic/belief_node``. rcl applies the sections
    matching a node in the order they first appear, ``-p`` overrides belonging to ``/**``
    (the first section of params.yaml), so ``-p horizon:=16`` would lose against
    ``/**/planner_node: horizon: 12``; a section that appears last wins.
    """
    common: dict[str, object] = {'scenario': args.scenario}
    for assignment in args.param:
        key, _, value = assignment.partition(':=')
        common[key.strip()] = _param_value(value)
    doc = {f'/{spec.name}': {'ros__parameters': {**common, **dict(spec.parameters)}}
           for spec in specs}
    return yaml.safe_dump(doc, sort_keys=False)


def node_arguments(args: argparse.Namespace, specs: list[NodeSpec], overrides: Path,
                   ) -> list[str]:
    """The ROS arguments every node gets; writes the ``overrides`` parameters file."""
    ros_args = ['--ros-args']
    if args.params:
        ros_args += ['--params-file', str(args.params)]
    overrides.write_text(overrides_yaml(args, specs))
    ros_args += ['--params-file', str(overrides)]
    if args.log_level:
        ros_args += ['--log-level', args.log_level]
    return ros_args


def spawn(specs: list[NodeSpec], ros_args: list[str], log: TextIO | None) -> list[Child]:
    """Start the node processes (before rclpy.init: no threads exist at fork time)."""
    return [Child(spec.name, (str(executable(spec.package, spec.executable)), *ros_args,
                              *spec.ros_args), log).start() for spec in specs]


# -- printing -------------------------------------------------------------------------------
def _bar(values: list[float]) -> str:
    """One character a step: '.' ~0, '1'..'9' tenths, '#' ~1."""
    out = []
    for v in values:
        tenth = round(v * 10)
        out.append('.' if tenth <= 0 else '#' if tenth >= 10 else str(tenth))
    return ''.join(out)


def format_goals(msg: object, top: int = 5) -> str:
    """GoalDistribution -> a header line and the ``top`` most probable goals."""
    goals = sorted(msg.goals, key=lambda g: -g.probability)
    lines = [f'goals {msg.agent} after {msg.observation_count} observations '
             f'({msg.method}, beta {msg.beta:g}):']
    lines += [f'  {g.probability:6.3f}  {g.name}' for g in goals[:top]]
    if len(goals) > top:
        lines.append(f'  ({len(goals) - top} more, each <= {goals[top].probability:.3f})')
    return '\n'.join(lines)


def format_profiles(msg: object) -> str:
    """ResourceProfiles -> one line per profile with a character per step (zero rows left out)."""
    n = max((len(p.probability) for p in msg.profiles), default=0)
    shown = [p for p in msg.profiles if any(v > 0.0 for v in p.probability)]
    lines = [f'profiles at step {msg.origin_step} (steps 0..{max(0, n - 1)}; . = 0, 1-9 = '
             f'tenths, # = 1; {len(msg.profiles) - len(shown)} all-zero profiles not shown):']
    for p in shown:
        what = ('usage ' + p.resource if p.kind == p.USAGE else
                '(' + ' '.join((p.fluent.predicate, *p.fluent.arguments)) + ')')
        lines.append(f'  {p.source_agent:<10} {what:<22} {_bar(list(p.probability))}')
    return '\n'.join(lines)


def format_plan(msg: object) -> str:
    """RobotPlan -> a header line and the paper's listing (``01 MOVE_ROBOT_ROOM1_HALL1``)."""
    width = max(2, len(str(len(msg.steps))))
    head = (f'plan at step {msg.origin_step}: {msg.status} {msg.behaviour} T={msg.horizon} '
            f'cost {msg.total_cost:g} objective {msg.objective:.3f} ({msg.solve_time:.3f} s)')
    if msg.reason:
        head += f' reason: {msg.reason}'
    return '\n'.join([head, *(f'{s.index:0{width}d} {s.name}' for s in msg.steps)])


# -- runner ---------------------------------------------------------------------------------
class Runner:
    """The runner's own (plain) node: lifecycle clients and the --print subscriptions.

    Subclasses (``sim``) override ``prog``, ``subscribe``, ``announce`` and ``timed_out``.
    """

    prog = 'graph'
    """Prefix of the runner's messages; its node is ``cohab_<prog>``."""

    def __init__(self, args: argparse.Namespace, children: list[Child],
                 stopping: list[str]) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        self.args = args
        self.children = children
        self.node = rclpy.create_node(f'cohab_{self.prog}')
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.manager = LifecycleManager(self.node, self.executor, [c.name for c in children],
                                        args.wait, log=self.log, children=children)
        self.plans = 0
        self.stop_reason = ''
        self.stopping = stopping  # names of the signals received (main's handler appends)

    def out(self, text: str) -> None:
        """Print a block to stdout in one write (scripts wait for lines).

        The children share this stream; one ``write`` of the text and its newline
        keeps their log lines from landing inside ours (print writes the two apart).
        """
        write_line(sys.stdout, text)

    def bring_up(self) -> None:
        """Wait for the lifecycle services, configure all, activate all (data-flow order)."""
        self.manager.bring_up(self.stopping)

    def subscribe(self) -> None:
        """Subscriptions for --print and --exit-after-plans."""
        from cohab_ros.qos import NEGOTIATION_QOS, state_qos

        from cohab_msgs.msg import (
            GoalDistribution,
            NegotiationRequest,
            ResourceProfiles,
            RobotPlan,
        )

        latched = state_qos(10)  # /recognition/goals has one latched sample per human
        self.node.create_subscription(RobotPlan, '/robot/plan', self._on_plan, latched)
        if self.args.print:
            self.node.create_subscription(GoalDistribution, '/recognition/goals',
                                          lambda m: self.out(format_goals(m)), latched)
            self.node.create_subscription(ResourceProfiles, '/recognition/profiles',
                                          lambda m: self.out(format_profiles(m)), latched)
            self.node.create_subscription(NegotiationRequest, '/robot/negotiation',
                                          lambda m: self.out(f'negotiation: {m.sentence}'),
                                          NEGOTIATION_QOS)

    def _on_plan(self, msg: object) -> None:
        self.plans += 1
        if self.args.print:
            self.out(format_plan(msg))
        if self.args.exit_after_plans and self.plans >= self.args.exit_after_plans:
            self.stop_reason = f'{self.plans} plans received'

    def announce(self) -> None:
        """Say that every node is active (graph: ``graph active`` on stdout)."""
        self.out('graph active')

    def timed_out(self) -> int:
        """Log the ``--timeout`` and return the exit status it means."""
        if self.args.exit_after_plans:
            self.log(f'timeout after {self.args.timeout:g} s with {self.plans} of '
                     f'{self.args.exit_after_plans} plans')
            return 1
        self.log(f'timeout after {self.args.timeout:g} s: shutting down')
        return 0

    def run(self) -> int:
        """Spin until a signal, a stop condition or a dead child; the exit status."""
        deadline = time.monotonic() + self.args.timeout if self.args.timeout else None
        while True:
            self.executor.spin_once(timeout_sec=0.1)
            if self.stopping:
                self.log(f'{self.stopping[0]}: shutting down')
                return 0
            if self.stop_reason:
                self.log(f'{self.stop_reason}: shutting down')
                return 0
            if not self.manager.watch(getattr(self.args, 'respawn', False), self.stopping):
                return 1
            if deadline is not None and time.monotonic() > deadline:
                return self.timed_out()

    def bring_down(self) -> None:
        """Deactivate and shut down every live node; failures are reported, not raised."""
        self.manager.bring_down()

    def log(self, text: str) -> None:
        """A runner message on stderr."""
        write_line(sys.stderr, f'{self.prog}: {text}')

    def close(self) -> None:
        """Destroy the runner's node."""
        self.executor.shutdown()
        self.node.destroy_node()


def add_graph_arguments(parser: argparse.ArgumentParser, timeout_help: str,
                        log_level: str = '') -> None:
    """The options of every runner: --params, -p, --timeout, --wait, --log(-level), --no-viz."""
    parser.add_argument('--params', type=Path, default=None,
                        help='ROS 2 parameters file for all nodes (default: the installed '
                        'cohab_bringup config/params.yaml)')
    parser.add_argument('-p', '--param', action='append', default=[], metavar='NAME:=VALUE',
                        help='parameter override passed to every node (repeatable)')
    parser.add_argument('--timeout', '--time-limit', dest='timeout', type=float, default=0.0,
                        metavar='S', help=timeout_help + ' (--time-limit: the same; counted '
                        'once the nodes are up)')
    parser.add_argument('--wait', type=float, default=15.0, metavar='S',
                        help='how long to wait for lifecycle services and transitions')
    parser.add_argument('--log', type=Path, default=None, metavar='FILE',
                        help="append the nodes' output to FILE instead of this terminal")
    parser.add_argument('--log-level', default=log_level,
                        help='ROS log level of the nodes' + (f' (default {log_level})'
                                                             if log_level else ''))
    parser.add_argument('--no-viz', dest='viz', action='store_false',
                        help='do not start viz_node (the scene as markers on /cohab/markers '
                        'for RViz2 or Foxglove)')


def unusable_path(path: Path) -> str:
    """Why no file can have ``path`` (a NUL byte, a name too long), or ''."""
    try:
        check_path(path)
    except CohabError as err:
        return str(err)
    return ''


MAX_SECONDS = 1e6
"""The longest --timeout / --wait (about 11 days)."""


def check_graph_arguments(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """Check (parser.error: exit 2) and complete the options of ``add_graph_arguments``."""
    args.params_given = args.params is not None
    if args.params is None:
        args.params = default_params_file()
    elif problem := unusable_path(args.params):
        parser.error(f'--params: {problem}')
    elif not args.params.is_file():
        parser.error(f'--params: no such file: {args.params}')
    for assignment in args.param:
        if ':=' not in assignment:
            parser.error(f'--param {assignment!r}: expected NAME:=VALUE')
    if not 0 <= args.timeout <= MAX_SECONDS:  # False for nan too
        parser.error(f'--timeout {args.timeout:g}: must be in [0, {MAX_SECONDS:g}] s')
    if not 0 < args.wait <= MAX_SECONDS:
        parser.error(f'--wait {args.wait:g}: must be in (0, {MAX_SECONDS:g}] s')


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    """Command line of ``graph``."""
    parser = argparse.ArgumentParser(
        prog='graph', description='Run belief_node, recognition_node and planner_node as '
        'processes and bring them through their lifecycle.')
    parser.add_argument('scenario', help='scenario name (e.g. usar) or path to scenario.yaml')
    parser.add_argument('--agents', default=None, metavar='A,B',
                        help='humans to run a belief node for, comma-separated, each as '
                        '/<agent>/belief_node (default: every human of the scenario; a '
                        'scenario with one human then runs /belief_node)')
    parser.add_argument('--print', action='store_true',
                        help='print goal posteriors, profiles and robot plans')
    parser.add_argument('--exit-after-plans', type=int, default=0, metavar='N',
                        help='stop after N robot plans were received')
    parser.add_argument('--respawn', action='store_true',
                        help='restart a node whose process died and bring it back to active '
                        f'(at most {RESPAWN_LIMIT} times a node within {RESPAWN_WINDOW:g} s)')
    add_graph_arguments(parser, 'stop after S seconds (status 1 if --exit-after-plans is unmet)')
    args = parser.parse_args(argv)
    check_graph_arguments(parser, args)
    if args.exit_after_plans < 0 or args.timeout < 0:
        parser.error('--exit-after-plans and --timeout must be >= 0')
    if args.agents is not None:
        try:
            args.agents = parse_agents(args.agents)
        except ValueError as err:
            parser.error(f'--agents: {err}')
        if not args.agents:
            parser.error('--agents: no agent named')
    return args


def run_graph(args: argparse.Namespace, specs: list[NodeSpec],
              runner_class: type[Runner] = Runner,
              log: TextIO | None = None) -> tuple[int, Runner | None]:
    """Run the nodes of ``specs`` under a ``runner_class``; the exit status and the runner.

    Checks every node's parameters first if any were given (``preflight``: status 2 and one
    line per problem, no node started), spawns the processes (their output to ``--log``,
    else ``log``, else this terminal), brings them up in the order of ``specs``, announces,
    runs until the runner stops, then shuts the nodes down and ends their processes,
    whatever happened. SIGINT and SIGTERM stop the run (status 0). The runner is returned
    closed (its node destroyed) but with whatever it collected; None if it could not be
    created.
    """
    prog = runner_class.prog
    stopping: list[str] = []

    def on_signal(signum: int, frame: object) -> None:
        stopping.append(signal.Signals(signum).name)

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    log_file = open(args.log, 'a') if args.log else None  # noqa: SIM115 - closed in finally
    tmp = tempfile.TemporaryDirectory(prefix=f'cohab-{prog}-')
    children: list[Child] = []
    runner = None
    status = 1
    try:
        ros_args = node_arguments(args, specs, Path(tmp.name) / 'overrides.yaml')
        given = args.param or getattr(args, 'params_given', True)  # else nothing to check
        problems = check_parameters(specs, ros_args, args.param) if given else []
        if stopping:  # a Ctrl-C reached the check too: what it says is not a problem
            write_line(sys.stderr, f'{prog}: {stopping[0]}: shutting down')
            return 0, None
        for problem in problems:
            write_line(sys.stderr, f'{prog}: {problem}')
        if problems:
            return 2, None
        children = spawn(specs, ros_args, log_file or log)
        import rclpy
        from rclpy.signals import SignalHandlerOptions

        from .lifecycle_client import LifecycleError
        # no arguments of the runner's own: rcl would read its -p NAME:=VALUE as remappings
        rclpy.init(args=[], signal_handler_options=SignalHandlerOptions.NO)
        runner = runner_class(args, children, stopping)
        try:
            runner.subscribe()
            runner.bring_up()
            if stopping:
                raise LifecycleError(f'{stopping[0]} during bring-up')
            runner.announce()
            status = runner.run()
        except LifecycleError as err:
            runner.log(f'{stopping[0]}: shutting down' if stopping else str(err))
            status = 0 if stopping else 1
        finally:
            runner.bring_down()
    except FileNotFoundError as err:
        print(f'{prog}: {err}', file=sys.stderr)
        status = 1
    finally:
        terminate(children)
        if runner is not None:
            runner.close()
        with contextlib.suppress(Exception):
            import rclpy
            rclpy.try_shutdown()
        if log_file is not None:
            log_file.close()
        tmp.cleanup()
    return status, runner


def run_command(prog: str, args: argparse.Namespace,
                specs_of: Callable[[argparse.Namespace], list[NodeSpec]],
                runner_class: type[Runner] = Runner,
                log: TextIO | None = None) -> tuple[int, Runner | None]:
    """The node specs of ``args`` and the viz node (``with_viz``) run by ``run_graph``.

    Status 2 when the specs cannot be made.
    """
    try:
        specs = with_viz(args, specs_of(args))
    except ValueError as err:
        print(f'{prog}: {err}', file=sys.stderr)
        return 2, None
    return run_graph(args, specs, runner_class, log)


def main(argv: list[str] | None = None) -> int:
    """Run the graph; see the module docstring."""
    args = parse_args(sys.argv[1:] if argv is None else argv)
    return run_command('graph', args, node_specs)[0]


if __name__ == '__main__':
    sys.exit(main())
