"""The parameters of every node of a run, checked before a runner starts any (graph, sim).

``check_parameters(specs, ros_args, assignments)`` builds each node of the run as its
process will (``cohab_ros.lifecycle.checked_node``: the node's own declarations, ranges and
checks) from the same parameter files and per-node arguments, in a process of its own with
ROS discovery off: no node of it appears in any ROS graph, and the runner still forks its
nodes from a process without DDS threads. It returns one line per problem:

- a value a node refuses (out of its declared range, of another type, refused by the node's
  own check): ``-p beta:=-1: /recognition_node: parameter beta: -1.0 refused: expected a
  number in [0, 1000]``;
- a ``-p NAME:=VALUE`` whose NAME no node of the run declares (it would do nothing):
  ``-p nosuch:=1: no node of this run declares a parameter 'nosuch'``, with the closest
  declared names.

Run as ``python -m cohab_bringup.preflight``, it reads the request as JSON on stdin and
writes the problems as a JSON list on stdout.
"""

from __future__ import annotations

import difflib
import importlib
import json
import os
import subprocess
import sys
from collections.abc import Sequence
from importlib.metadata import entry_points
from typing import Any

CHECK_SECONDS = 120.0
"""The longest the check may take (it builds every node once: about 2 s)."""


def check_parameters(specs: Sequence[Any], ros_args: Sequence[str],
                     assignments: Sequence[str]) -> list[str]:
    """The problems of the run's parameters (module docstring); [] if there are none.

    ``specs``: the run's ``graph.NodeSpec``s; ``ros_args``: the arguments every node gets
    (``--ros-args --params-file ...``); ``assignments``: the ``-p NAME:=VALUE`` texts.
    """
    request = {'nodes': [[s.name, s.package, s.executable, list(s.ros_args)] for s in specs],
               'ros_args': list(ros_args),
               'assignments': {a.partition(':=')[0].strip(): a for a in assignments}}
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='OFF')
    try:
        done = subprocess.run([sys.executable, '-m', 'cohab_bringup.preflight'],
                              input=json.dumps(request), capture_output=True, text=True,
                              env=env, timeout=CHECK_SECONDS, check=False)
        if done.returncode == 0:
            return json.loads(done.stdout)
    except subprocess.TimeoutExpired:
        return [f'the parameter check took more than {CHECK_SECONDS:g} s']
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    return [f'the parameter check failed (exit {done.returncode}): '
            f'{lines[-1] if lines else "no output"}']


def node_class(package: str, executable: str) -> type:
    """The node class that ``executable`` of ``package`` runs (its entry point's module)."""
    from rclpy.node import Node

    for point in entry_points(group='console_scripts', name=executable):
        if point.module.split('.')[0] == package:
            module = importlib.import_module(point.module)
            found = [c for c in vars(module).values() if isinstance(c, type)
                     and issubclass(c, Node) and c.__module__ == module.__name__]
            if len(found) == 1:
                return found[0]
    raise LookupError(f'{package} {executable}: no node class found')


def _problems(request: dict[str, Any]) -> list[str]:
    """Build every node of the request in one context; the problems found."""
    import rclpy
    from cohab_ros.lifecycle import checked_node
    from cohab_ros.params import ParameterValueError

    assignments: dict[str, str] = request['assignments']
    context = rclpy.Context()
    try:
        rclpy.init(args=['preflight', *request['ros_args']], context=context)
    except Exception as err:  # noqa: BLE001 - rcl refusing a parameters file, say
        return [f'parameters: {err}']
    problems: list[str] = []
    declared: set[str] = set()
    try:
        for name, package, executable, node_args in request['nodes']:
            try:
                node = checked_node(node_class(package, executable), context=context,
                                    cli_args=['--ros-args', *node_args])
            except ParameterValueError as err:
                given = assignments.get(err.parameter)
                problems.append(f'-p {given}: {err}' if given else str(err))
                continue
            except Exception as err:  # noqa: BLE001 - reported, the run does not start
                problems.append(f'{name}: cannot be built: {type(err).__name__}: {err}')
                continue
            declared |= set(node.get_parameters_by_prefix(''))
            node.destroy_node()
        if not problems:
            for key, given in assignments.items():
                if key not in declared:
                    close = difflib.get_close_matches(key, sorted(declared), n=3)
                    problems.append(f'-p {given}: no node of this run declares a parameter '
                                    f'{key!r}' + (f' (did you mean {", ".join(close)}?)'
                                                  if close else ''))
    finally:
        rclpy.try_shutdown(context=context)
    return list(dict.fromkeys(problems))


def main() -> int:
    """Read the request on stdin, print the problems as JSON."""
    print(json.dumps(_problems(json.load(sys.stdin))), flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
