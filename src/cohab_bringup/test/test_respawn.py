"""Supervision: ``graph --respawn`` restarts a dead node; lifecycle requests are never lost.

``./cohab graph usar`` runs as a process in a free ROS domain (with ``--print``: its plan
blocks are compared); its node processes are found among its children and one is killed
with SIGKILL (a crash). With ``--respawn`` the node comes back to active and the graph
converges to the plan it had (latched topics); without, the run ends with status 1 and the
other nodes are shut down. Then 20 LifecycleClients ask one node process for its state at
once while it configures: every request is answered. The waits are hang guards. The launch
file's ``respawn:=true`` is checked in test_launch_file.
"""

from __future__ import annotations

import os
import re
import signal
import threading
import time

import pytest
from cohab_bringup.harness import Probe, Proc, free_domain, params_yaml, spawn
from cohab_bringup.lifecycle_client import LifecycleClient, LifecycleError

pytestmark = [pytest.mark.ros, pytest.mark.slow]

GRAPH = ('usar', '--print', '--no-viz')
PLAN_HEAD = re.compile(r'^(plan at step \d+: .*) \([\d.]+ s\)( reason: .*)?$')
STEP = re.compile(r'^\d{2,} \S+$')


def plans(lines: list[str]) -> list[tuple[str, ...]]:
    """The plan blocks ``--print`` wrote: header (without the solve time), then the steps."""
    found = []
    for i, line in enumerate(lines):
        head = PLAN_HEAD.match(line)
        if head:
            steps = []
            for step in lines[i + 1:]:
                if not STEP.match(step):
                    break
                steps.append(step)
            found.append((head.group(1), *steps))
    return found


def child_pid(graph: Proc, executable: str) -> int:
    """The pid of the runner's child running ``executable``."""
    pids = [pid for pid, cmd in graph.children().items()
            if any(arg.endswith(f'/{executable}') for arg in cmd.split(' ')[:2])]
    assert len(pids) == 1, graph.children()
    return pids[0]


def state(client: LifecycleClient) -> str:
    """The node's state label; '' while no answer comes (the dead process's endpoints)."""
    try:
        return client.state(timeout=1.0)[1]
    except LifecycleError:
        return ''


def test_respawn_restarts_a_killed_node_and_the_plan_comes_back() -> None:
    with free_domain() as domain, spawn('graph', 'graph', *GRAPH, '--respawn',
                                        domain=domain) as graph:
        graph.wait_for_line(r'^graph active$', 90.0)
        graph.wait_for_line(r'^plan at step 0: ', 90.0)  # waiting (INFEASIBLE) at first
        before = plans(graph.lines)
        old = child_pid(graph, 'recognition_node')
        mark = len(graph.lines)
        os.kill(old, signal.SIGKILL)
        graph.wait_for_line(r'^graph: recognition_node exited with status -9: respawning$',
                            30.0, mark)
        graph.wait_for_line(r'^graph: recognition_node respawned \(pid \d+\), active$',
                            90.0, mark)
        new = child_pid(graph, 'recognition_node')
        assert new != old
        with Probe(domain) as probe:
            client = probe.lifecycle('recognition_node')
            client.wait(30.0)
            assert probe.spin_until(lambda: state(client), 30.0, 'get_state') == 'active'
        respawned = next(i for i in range(mark, len(graph.lines))
                         if 'respawned (pid' in graph.lines[i])
        graph.wait_for_line(r'^plan at step 0: ', 90.0, respawned)
        after = plans(graph.lines[respawned:])
        assert after[0] == before[-1]
        graph.popen.send_signal(signal.SIGINT)
        assert graph.wait(60.0) == 0, graph.tail()


def test_without_respawn_a_dead_node_ends_the_run() -> None:
    with free_domain() as domain, spawn('graph', 'graph', *GRAPH, domain=domain) as graph:
        graph.wait_for_line(r'^graph active$', 90.0)
        others = [child_pid(graph, exe) for exe in ('belief_node', 'planner_node')]
        os.kill(child_pid(graph, 'recognition_node'), signal.SIGKILL)
        graph.wait_for_line(r'^graph: recognition_node exited with status -9$', 30.0)
        assert graph.wait(60.0) == 1, graph.tail()
        assert not graph.children()
        for pid in others:
            assert not os.path.exists(f'/proc/{pid}/cmdline') or not (
                open(f'/proc/{pid}/cmdline', 'rb').read())  # gone (or a zombie being reaped)


def answered(client: LifecycleClient, timeout: float = 30.0) -> None:
    """Ask ``get_state`` until an answer comes: the node has matched the client's reader.

    ``wait`` sees the node's request reader only; an answer sent before the node's DDS
    participant matched the client's response reader is lost (ROS 2 services have no
    handshake), which says nothing about the lifecycle services under load.
    """
    deadline = time.monotonic() + timeout
    while True:
        try:
            client.state(timeout=2.0)
            return
        except LifecycleError:  # no answer: not matched yet, ask again
            if time.monotonic() > deadline:
                raise


def test_concurrent_lifecycle_requests_are_all_answered(tmp_path) -> None:
    callers = 20
    params = tmp_path / 'params.yaml'
    params.write_text(params_yaml({'/planner_node': {'scenario': 'usar'}}))
    with free_domain() as domain, Probe(domain) as probe, spawn(
            'planner_node', 'planner_node', '--ros-args', '--params-file', str(params),
            domain=domain) as node:
        probes = [Probe(domain, f'caller_{i}') for i in range(callers)]
        try:
            clients = [p.lifecycle('planner_node') for p in probes]
            for client in clients:
                client.wait(30.0, alive=lambda: node.alive)
                answered(client)  # discovery done both ways before the burst
            answers: list[object] = [None] * callers
            barrier = threading.Barrier(callers + 1)

            def ask(i: int) -> None:
                barrier.wait()
                try:
                    answers[i] = clients[i].state(timeout=30.0)
                except Exception as err:  # noqa: BLE001 - the test reports every failure
                    answers[i] = err

            threads = [threading.Thread(target=ask, args=(i,)) for i in range(callers)]
            for thread in threads:
                thread.start()
            configuring = probe.lifecycle('planner_node')
            configuring.wait(30.0)
            barrier.wait()
            configuring.configure(30.0)  # the node is busy while the requests arrive
            for thread in threads:
                thread.join(40.0)
        finally:
            for p in probes:
                p.close()
        lost = [a for a in answers if not isinstance(a, tuple)]
        assert not lost, lost
        assert {label for _, label in answers} <= {'unconfigured', 'configuring', 'inactive'}
