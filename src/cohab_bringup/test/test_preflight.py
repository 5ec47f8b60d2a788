"""A parameter a node refuses is one line before any node starts (graph, sim, a node alone).

``graph`` and ``sim`` check every node's parameters as the node will (``preflight``): a value
out of the declared range, of another type, refused by the node's own check, or a ``-p`` name
no node declares, is one line and status 2, and no node is started (no node's output). A
node started alone with such a value says the same in one line and exits 2. ``sim`` also
refuses a ``--faults`` text and a ``--real-goal`` the simulated human cannot pursue before
it starts anything. The runner's own rclpy gets no arguments (``-p NAME:=VALUE`` would be
read as a deprecated remapping).
"""

from __future__ import annotations

import pytest
from cohab_bringup.harness import free_domain, run

BEFORE_START = 60.0
"""Hang guard of a command refused before it starts any node."""

REFUSED = [
    ('beta:=-1', '-p beta:=-1: /recognition_node: parameter beta: -1.0 refused: expected a '
                 'number in [0, 1000]'),
    ('beta:=abc', "-p beta:=abc: /recognition_node: parameter beta: 'abc' refused: expected "
                  'a number in [0, 1000]'),
    ('horizon:=4294967295', '-p horizon:=4294967295: /planner_node: parameter horizon: '
                            '4294967295 refused: expected an integer in 0..200'),
    ('method:=nosuch', "-p method:=nosuch: /recognition_node: parameter method: 'nosuch' "
                       "refused: 'nosuch' is not one of"),
    ('nosuch:=1', "-p nosuch:=1: no node of this run declares a parameter 'nosuch'"),
    ('beta_:=2', "-p beta_:=2: no node of this run declares a parameter 'beta_' (did you "
                 'mean beta?)'),
]


def refusal(result: object, prog: str) -> str:
    """The one output line of a refused run (status 2, no node started, no traceback)."""
    lines = [line for line in result.stdout.splitlines() if line.strip()]
    assert result.returncode == 2, result.stdout
    assert 'Traceback' not in result.stdout
    assert len(lines) == 1 and lines[0].startswith(f'{prog}: '), result.stdout
    return lines[0][len(prog) + 2:]


@pytest.mark.parametrize('prog', ['graph', 'sim'])
@pytest.mark.parametrize(('assignment', 'message'), REFUSED, ids=[a for a, _ in REFUSED])
def test_a_refused_parameter_is_one_line_before_any_node_starts(prog, assignment, message):
    with free_domain() as domain:
        result = run(prog, 'usar', '-p', assignment, domain=domain, timeout=BEFORE_START)
    assert refusal(result, prog).startswith(message)


@pytest.mark.parametrize(('args', 'message'), [
    (['--faults', 'garbage'], "error: --faults: fault 'garbage': expected"),
    (['--real-goal', '(has commander mk1) & (has commander mk2)'],
     "--real-goal '(has commander mk1) & (has commander mk2)': no plan of commander reaches "
     'it from his initial state'),
    (['--real-goal', '(flies commander)'],
     "--real-goal '(flies commander)': goal of commander: unknown predicate 'flies'"),
    (['--seed', '99999999999999999999'], '--seed 99999999999999999999: must be a 64-bit'),
], ids=['faults', 'unreachable-goal', 'unknown-predicate', 'seed'])
def test_sim_refuses_what_its_nodes_would_before_starting_them(args, message):
    with free_domain() as domain:
        result = run('sim', 'usar', *args, domain=domain, timeout=BEFORE_START)
    assert result.returncode == 2, result.stdout
    assert message in result.stdout
    assert '[world_node]' not in result.stdout and 'Traceback' not in result.stdout


def test_a_node_started_alone_refuses_a_bad_value_in_one_line():
    with free_domain() as domain:
        result = run('recognition_node', '--ros-args', '-p', 'beta:=-1', domain=domain,
                     timeout=BEFORE_START)
    assert result.returncode == 2, result.stdout
    assert result.stdout.strip() == ('/recognition_node: parameter beta: -1.0 refused: '
                                     'expected a number in [0, 1000]')


def test_the_runner_reads_no_remapping_from_its_own_arguments():
    with free_domain() as domain:
        result = run('graph', 'usar', '-p', 'method:=fast', '--no-viz', '--timeout', '1',
                     domain=domain, timeout=120.0)
    assert result.returncode == 0, result.stdout
    assert 'graph active' in result.stdout
    assert 'deprecated' not in result.stdout
