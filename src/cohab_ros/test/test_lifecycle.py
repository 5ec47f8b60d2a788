"""GuardedLifecycleNode: invalid transitions are refused through public rclpy API only.

In-process, no ROS graph: the node's change_state callback is called directly. The node
still needs an rclpy context; run under ``scripts/free_domain_id.py`` (``make test``) so it
gets a ROS domain of its own.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest
import rclpy
from cohab_core.errors import SimulationError
from cohab_ros.lifecycle import GuardedLifecycleNode
from cohab_ros.node_setup import ScenarioLifecycleNode
from cohab_ros.rclpy_internals import state_machine
from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import ChangeState
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn
from std_msgs.msg import String

pytestmark = pytest.mark.ros

SUCCESS, FAILURE = TransitionCallbackReturn.SUCCESS, TransitionCallbackReturn.FAILURE


class Recorder(GuardedLifecycleNode):
    """Records the transitions whose callbacks ran."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__('guard_test', **kwargs)
        self.ran: list[str] = []

    def on_configure(self, state: object) -> TransitionCallbackReturn:
        self.ran.append('configure')
        return SUCCESS

    def teardown(self) -> None:
        self.ran.append('teardown')


@pytest.fixture
def node(context: rclpy.Context) -> Iterator[Recorder]:
    node = Recorder(context=context)
    try:
        yield node
    finally:
        node.destroy_node()


def change_state(node: GuardedLifecycleNode, transition_id: int = 0,
                 label: str = '') -> bool:
    request = ChangeState.Request(transition=Transition(id=transition_id, label=label))
    service = next(s for s in node.services if s.srv_type is ChangeState)
    return service.callback(request, ChangeState.Response()).success


def state(node: GuardedLifecycleNode) -> int:
    return state_machine(node).current_state[0]


def test_the_change_state_service_answers_through_the_guard(node: Recorder) -> None:
    services = [s for s in node.services if s.srv_type is ChangeState]
    assert [s.service_name for s in services] == ['/guard_test/change_state']
    assert services[0].callback == node._on_change_state


def test_invalid_requests_are_refused_and_the_state_kept(node: Recorder) -> None:
    assert not change_state(node, Transition.TRANSITION_ACTIVATE)
    assert not change_state(node, label='activate')
    assert not change_state(node, label='no-such-transition')
    assert not change_state(node, 99)
    assert state(node) == State.PRIMARY_STATE_UNCONFIGURED
    assert change_state(node, Transition.TRANSITION_CONFIGURE)
    assert not change_state(node, Transition.TRANSITION_CONFIGURE)
    assert node.ran == ['configure']
    assert state(node) == State.PRIMARY_STATE_INACTIVE


def test_valid_requests_by_id_and_label_take_the_transition(node: Recorder) -> None:
    assert change_state(node, label='configure')
    assert change_state(node, Transition.TRANSITION_ACTIVATE)
    assert state(node) == State.PRIMARY_STATE_ACTIVE
    assert change_state(node, label='deactivate')
    assert change_state(node, Transition.TRANSITION_CLEANUP)
    assert state(node) == State.PRIMARY_STATE_UNCONFIGURED
    assert change_state(node, Transition.TRANSITION_UNCONFIGURED_SHUTDOWN)
    assert state(node) == State.PRIMARY_STATE_FINALIZED
    assert not change_state(node, label='shutdown')
    assert node.ran == ['configure', 'teardown', 'teardown']


@pytest.mark.parametrize('shutdown_from', ['unconfigured', 'inactive', 'active'])
def test_trigger_shutdown_from_every_primary_state(node: Recorder, shutdown_from: str) -> None:
    for trigger in {'unconfigured': [], 'inactive': [node.trigger_configure],
                    'active': [node.trigger_configure, node.trigger_activate]}[shutdown_from]:
        assert trigger() == SUCCESS
    assert node.trigger_shutdown() == SUCCESS
    assert state(node) == State.PRIMARY_STATE_FINALIZED
    assert node.trigger_shutdown() == FAILURE
    assert node.trigger_configure() == FAILURE


def test_invalid_triggers_return_failure(node: Recorder) -> None:
    assert node.trigger_activate() == FAILURE
    assert node.trigger_deactivate() == FAILURE
    assert node.trigger_cleanup() == FAILURE
    assert node.ran == []
    assert state(node) == State.PRIMARY_STATE_UNCONFIGURED


class Broken(GuardedLifecycleNode):
    """A node whose configure makes a publisher, then raises something it did not expect."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__('broken_test', **kwargs)
        self.pub = None
        self.teardowns = 0

    def on_configure(self, state: object) -> TransitionCallbackReturn:
        self.pub = self.create_lifecycle_publisher(String, 'half_made', 10)
        raise KeyError('x' * 10_000)

    def teardown(self) -> None:
        self.teardowns += 1
        self.destroy_entities(self.pub)
        self.pub = None


def topics(node: GuardedLifecycleNode) -> list[str]:
    """The topics of the node's publishers, one entry per publisher."""
    return [p.topic_name for p in node.publishers]


def test_an_exception_in_a_transition_callback_is_logged(context: rclpy.Context,
                                                          capfd) -> None:
    node = Broken(context=context)
    try:
        assert node.trigger_configure() == TransitionCallbackReturn.ERROR
        assert state(node) == State.PRIMARY_STATE_UNCONFIGURED  # on_error: back, unconfigured
        assert node.trigger_configure() == TransitionCallbackReturn.ERROR  # and again
        # on_error tore down what each configure had made: no publisher left, none doubled
        assert node.teardowns == 2 and '/half_made' not in topics(node)
    finally:
        node.destroy_node()
    err = capfd.readouterr().err
    assert err.count('on_configure: KeyError:') == 2
    assert 'test_lifecycle.py:' in err and 'transition result ERROR' in err
    assert 'x' * 10_000 not in err and '(10002 characters)' in err


class Refusing(ScenarioLifecycleNode):
    """A node whose configure makes a publisher, then finds the input bad (CohabError)."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__('refusing_test', **kwargs)
        self.pub = None

    def configure(self, scenario: str) -> str:
        self.pub = self.create_lifecycle_publisher(String, 'half_made', 10)
        raise SimulationError(f'nothing to simulate in {scenario!r}')

    def teardown(self) -> None:
        super().teardown()
        self.destroy_entities(self.pub)
        self.pub = None


def test_a_configure_refused_part_way_leaves_nothing_made(context: rclpy.Context,
                                                          capfd) -> None:
    node = Refusing(context=context)
    try:
        for _ in range(2):
            assert node.trigger_configure() == FAILURE
            assert state(node) == State.PRIMARY_STATE_UNCONFIGURED
            assert '/half_made' not in topics(node)
    finally:
        node.destroy_node()
    assert capfd.readouterr().err.count("configure: scenario 'usar': nothing to simulate") == 2


def test_rclpy_still_needs_the_guard(context: rclpy.Context) -> None:
    """The rclpy pieces the guard relies on, and the failure it prevents.

    Checked against rclpy 7.1.5 (Jazzy, the ros-rclpy 7.1.6 wheel). If this fails after an
    rclpy update, re-check the GuardedLifecycleNode docstring: a newer rclpy refuses
    invalid transitions itself (ros2/rclpy#1319) or renamed what the guard uses.
    """
    plain = LifecycleNode('unguarded', context=context)
    try:
        machine = state_machine(plain)
        assert {t[0] for t in machine.available_transitions} == {
            Transition.TRANSITION_CONFIGURE, Transition.TRANSITION_UNCONFIGURED_SHUTDOWN}
        assert machine.current_state == (State.PRIMARY_STATE_UNCONFIGURED, 'unconfigured')
        assert any(t[:2] == (Transition.TRANSITION_ACTIVATE, 'activate')
                   for t in machine.transition_graph)
        assert all(hasattr(s, 'callback') for s in plain.services)
        with pytest.raises(Exception, match='[Tt]ransition'):
            plain.trigger_activate()
    finally:
        plain.destroy_node()


def test_an_integer_override_of_a_double_parameter_is_coerced(context):
    """``-p beta:=10`` (an INTEGER override) declares the double parameter as 10.0."""
    from rclpy.parameter import Parameter

    node = Recorder(context=context, parameter_overrides=[Parameter('beta', value=10),
                                                          Parameter('name', value=3)])
    try:
        beta = node.declare_parameter('beta', 1.0)
        assert beta.type_ is Parameter.Type.DOUBLE and beta.value == 10.0
        with pytest.raises(Exception, match='name'):  # a string stays a string: refused
            node.declare_parameter('name', 'x')
    finally:
        node.destroy_node()
