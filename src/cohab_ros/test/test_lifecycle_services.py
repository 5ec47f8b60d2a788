"""The lifecycle services of a GuardedLifecycleNode answer every request, however many at once.

In-process: the node, spun by an executor thread of its own, and its clients share one rclpy
context (run under ``scripts/free_domain_id.py``, as ``make test`` does, for a ROS domain of
its own). rcl's own lifecycle services keep the last 10 requests: 20 ``change_state`` calls
sent at once while the node configured left about half of them unanswered.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator

import pytest
import rclpy
from cohab_ros.lifecycle import GuardedLifecycleNode
from cohab_ros.lifecycle_interface import LIFECYCLE_SERVICE_QOS
from cohab_ros.node_setup import own_context
from cohab_ros.rclpy_internals import state_machine
from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import ChangeState, GetAvailableStates, GetAvailableTransitions, GetState
from rclpy.executors import SingleThreadedExecutor
from rclpy.lifecycle import TransitionCallbackReturn
from std_msgs.msg import String

pytestmark = pytest.mark.ros

CALLERS = 20
ANSWER_GUARD = 30.0
"""Seconds a caller waits for its answer before the test counts it as lost (a hang guard)."""


class SlowConfigure(GuardedLifecycleNode):
    """Configures as a cohab node does: a while of work, then new entities."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__('slow', **kwargs)

    def on_configure(self, state: object) -> TransitionCallbackReturn:
        time.sleep(0.5)
        self.pub = self.create_lifecycle_publisher(String, 'out', 10)
        return TransitionCallbackReturn.SUCCESS


@pytest.fixture
def served() -> Iterator[tuple[rclpy.Context, SlowConfigure]]:
    """The node, spun in a thread of its own until the test ends."""
    with own_context() as context:
        node = SlowConfigure(context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        stop = threading.Event()

        def spin() -> None:
            while not stop.is_set():
                executor.spin_once(timeout_sec=0.05)

        spinner = threading.Thread(target=spin, daemon=True)
        spinner.start()
        try:
            yield context, node
        finally:
            stop.set()
            spinner.join(5.0)
            executor.shutdown()
            node.destroy_node()


class Caller:
    """A client node with its own executor, to call from a thread of its own."""

    def __init__(self, context: rclpy.Context, name: str, srv_type: type, service: str) -> None:
        self.node = rclpy.create_node(name, context=context)
        self.client = self.node.create_client(srv_type, service,
                                              qos_profile=LIFECYCLE_SERVICE_QOS)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        assert self.client.wait_for_service(timeout_sec=10.0), f'{service} not up'

    def call(self, request: object) -> object:
        future = self.client.call_async(request)
        self.executor.spin_until_future_complete(future, timeout_sec=ANSWER_GUARD)
        return future.result() if future.done() else None

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()


def configure() -> ChangeState.Request:
    return ChangeState.Request(transition=Transition(id=Transition.TRANSITION_CONFIGURE))


def test_concurrent_change_state_calls_are_all_answered(served, capfd) -> None:
    context, node = served
    callers = [Caller(context, f'caller_{i}', ChangeState, '/slow/change_state')
               for i in range(CALLERS)]
    answers: list[object] = [None] * CALLERS
    barrier = threading.Barrier(CALLERS)

    def call(i: int) -> None:
        barrier.wait()
        answers[i] = callers[i].call(configure())

    threads = [threading.Thread(target=call, args=(i,)) for i in range(CALLERS)]
    try:
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join(ANSWER_GUARD + 10.0)
    finally:
        for caller in callers:
            caller.close()
    assert sum(a is None for a in answers) == 0, 'requests left unanswered'
    assert sum(a.success for a in answers) == 1  # one configures, the others are refused
    assert state_machine(node).current_state[0] == State.PRIMARY_STATE_INACTIVE
    assert capfd.readouterr().err.count('(configure) is not valid in state inactive') == 19


def test_a_burst_from_one_client_is_all_answered(served) -> None:
    context, _ = served
    caller = Caller(context, 'burst', GetState, '/slow/get_state')
    try:
        futures = [caller.client.call_async(GetState.Request()) for _ in range(CALLERS)]
        deadline = time.monotonic() + ANSWER_GUARD
        while not all(f.done() for f in futures) and time.monotonic() < deadline:
            caller.executor.spin_once(timeout_sec=0.05)
        assert all(f.done() for f in futures)
        assert {f.result().current_state.label for f in futures} == {'unconfigured'}
    finally:
        caller.close()


def test_the_query_services_answer_from_the_state_machine(served) -> None:
    context, node = served
    get_state = Caller(context, 'q1', GetState, '/slow/get_state')
    states = Caller(context, 'q2', GetAvailableStates, '/slow/get_available_states')
    transitions = Caller(context, 'q3', GetAvailableTransitions,
                         '/slow/get_available_transitions')
    graph = Caller(context, 'q4', GetAvailableTransitions, '/slow/get_transition_graph')
    try:
        assert get_state.call(GetState.Request()).current_state.label == 'unconfigured'
        labels = {s.label for s in states.call(GetAvailableStates.Request()).available_states}
        assert {'unconfigured', 'inactive', 'active', 'finalized', 'configuring'} <= labels
        available = transitions.call(GetAvailableTransitions.Request()).available_transitions
        assert {(t.transition.label, t.start_state.label, t.goal_state.label)
                for t in available} == {('configure', 'unconfigured', 'configuring'),
                                        ('shutdown', 'unconfigured', 'shuttingdown')}
        edges = graph.call(GetAvailableTransitions.Request()).available_transitions
        assert len(edges) == len(state_machine(node).transition_graph)
        assert ('activate', 'inactive', 'activating') in {
            (t.transition.label, t.start_state.label, t.goal_state.label) for t in edges}
    finally:
        for caller in (get_state, states, transitions, graph):
            caller.close()
