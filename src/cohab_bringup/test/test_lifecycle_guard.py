"""An invalid transition request never kills a node: it is refused, the node lives on.

In-process: each node and a probe share one rclpy context in a free ROS domain (localhost
only, set before rclpy.init); the probe calls the node's real ``change_state`` and
``get_state`` services, as ``LifecycleClient`` does when it re-sends a request.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest
import rclpy
from cohab_bringup.harness import free_domain
from cohab_bringup.lifecycle_client import LifecycleClient
from cohab_core.scenario import resolve
from cohab_ros.rclpy_internals import state_machine
from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rclpy.executors import SingleThreadedExecutor
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.node import Node
from rclpy.parameter import Parameter

pytestmark = pytest.mark.ros

USAR = str(resolve('usar').parent)
NODES = [('cohab_belief.belief_node', 'BeliefNode'),
         ('cohab_recognition.recognition_node', 'RecognitionNode'),
         ('cohab_planner.planner_node', 'PlannerNode')]


class Ros:
    """A context, its executor and a probe node; ``start`` adds a node of a class."""

    def __init__(self, context: rclpy.Context) -> None:
        self.context = context
        self.executor = SingleThreadedExecutor(context=context)
        self.probe = rclpy.create_node('guard_probe', context=context)
        self.executor.add_node(self.probe)
        self.nodes = [self.probe]

    def start(self, module: str, cls: str) -> Node:
        node_cls = getattr(pytest.importorskip(module), cls)
        node = node_cls(context=self.context,
                        parameter_overrides=[Parameter('scenario', value=USAR)])
        self.nodes.append(node)
        self.executor.add_node(node)
        return node

    def call(self, srv_type: type, name: str, request: object) -> object:
        """Call a service of the graph, spinning the executor (and so the node) meanwhile."""
        client = self.probe.create_client(srv_type, name)
        assert client.wait_for_service(timeout_sec=10.0), f'{name} not up'
        future = client.call_async(request)
        self.executor.spin_until_future_complete(future, timeout_sec=10.0)
        assert future.done(), f'{name} did not answer'
        return future.result()

    def close(self) -> None:
        self.executor.shutdown()
        for node in self.nodes:
            node.destroy_node()


@pytest.fixture
def ros(monkeypatch: pytest.MonkeyPatch) -> Iterator[Ros]:
    with free_domain() as free:
        monkeypatch.setenv('ROS_DOMAIN_ID', str(free))
        monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        context = rclpy.Context()
        rclpy.init(context=context)
        graph = Ros(context)
        try:
            yield graph
        finally:
            graph.close()
            rclpy.try_shutdown(context=context)


def change(transition: int) -> ChangeState.Request:
    return ChangeState.Request(transition=Transition(id=transition))


@pytest.mark.parametrize(('module', 'cls'), NODES)
def test_duplicate_configure_is_refused_and_the_node_lives(ros: Ros, module: str, cls: str,
                                                           capfd: pytest.CaptureFixture) -> None:
    node = ros.start(module, cls)
    name = f'/{node.get_name()}'
    configure = change(Transition.TRANSITION_CONFIGURE)
    assert ros.call(ChangeState, f'{name}/change_state', configure).success
    assert not ros.call(ChangeState, f'{name}/change_state', configure).success
    state = ros.call(GetState, f'{name}/get_state', GetState.Request()).current_state
    assert (state.id, state.label) == (State.PRIMARY_STATE_INACTIVE, 'inactive')
    assert 'transition 1 (configure) is not valid in state inactive' in capfd.readouterr().err
    # still a working lifecycle node: valid transitions go through
    assert ros.call(ChangeState, f'{name}/change_state',
                    change(Transition.TRANSITION_ACTIVATE)).success
    assert not ros.call(ChangeState, f'{name}/change_state',
                        change(Transition.TRANSITION_CLEANUP)).success  # active: deactivate first
    state = ros.call(GetState, f'{name}/get_state', GetState.Request()).current_state
    assert state.id == State.PRIMARY_STATE_ACTIVE


def test_refused_trigger_returns_failure_instead_of_raising(ros: Ros) -> None:
    node = ros.start(*NODES[0])
    assert node.trigger_activate() == TransitionCallbackReturn.FAILURE
    assert state_machine(node).current_state == (State.PRIMARY_STATE_UNCONFIGURED,
                                                 'unconfigured')


def test_client_counts_a_repeated_transition_as_done(ros: Ros) -> None:
    node = ros.start(*NODES[0])
    client = LifecycleClient(ros.probe, ros.executor, f'/{node.get_name()}')
    client.wait()
    client.configure()
    client.configure()  # refused by the node, but the node is where it should be
    assert client.state() == (State.PRIMARY_STATE_INACTIVE, 'inactive')
    client.shutdown()
    assert client.state()[0] == State.PRIMARY_STATE_FINALIZED
