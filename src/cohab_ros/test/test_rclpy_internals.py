"""The rclpy internals ``cohab_ros.rclpy_internals`` reads are there and mean what it assumes.

These are the only private rclpy names cohab uses. After an rclpy release that moves one,
these tests fail with the attribute and the installed rclpy's version in the message, and
``rclpy_internals`` is the one module to change. In-process (one node, its own context): run
under ``scripts/free_domain_id.py`` like the other ROS tests.
"""

from __future__ import annotations

import re
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
import rclpy
from cohab_ros.lifecycle import TRANSITION_CALLBACKS
from cohab_ros.rclpy_internals import (
    parameter_overrides,
    problems,
    rclpy_version,
    state_machine,
    take_waiting,
)
from lifecycle_msgs.msg import State, Transition
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn
from rclpy.parameter import Parameter
from std_msgs.msg import String

pytestmark = pytest.mark.ros

RCLPY = f'rclpy {rclpy_version()}'


@pytest.fixture
def node(context: rclpy.Context) -> Iterator[LifecycleNode]:
    node = LifecycleNode('internals_test', context=context,
                         parameter_overrides=[Parameter('beta', value=10)])
    try:
        yield node
    finally:
        node.destroy_node()


def test_every_internal_is_there(node: LifecycleNode) -> None:
    subscription = node.create_subscription(String, 'internals_topic', lambda msg: None, 10)
    found = problems(node, subscription)
    assert not found, 'rclpy internals changed:\n' + '\n'.join(found)


def test_the_state_machine_reads_the_lifecycle_state(node: LifecycleNode) -> None:
    machine = state_machine(node)
    assert machine.current_state == (State.PRIMARY_STATE_UNCONFIGURED, 'unconfigured'), \
        f'{RCLPY}: LifecycleNode._state_machine.current_state is {machine.current_state!r}'
    assert {t[0] for t in machine.available_transitions} == {
        Transition.TRANSITION_CONFIGURE, Transition.TRANSITION_UNCONFIGURED_SHUTDOWN}, \
        f'{RCLPY}: LifecycleNode._state_machine.available_transitions changed meaning'
    assert any(t[:2] == (Transition.TRANSITION_ACTIVATE, 'activate') and len(t) == 6
               for t in machine.transition_graph), \
        f'{RCLPY}: LifecycleNode._state_machine.transition_graph changed shape'
    assert (State.PRIMARY_STATE_ACTIVE, 'active') in machine.available_states, \
        f'{RCLPY}: LifecycleNode._state_machine.available_states changed shape'
    assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS
    assert machine.current_state[0] == State.PRIMARY_STATE_INACTIVE, \
        f'{RCLPY}: LifecycleNode._state_machine does not follow the transitions'


def test_declare_parameter_reads_the_overrides(node: LifecycleNode) -> None:
    overrides = parameter_overrides(node)
    assert overrides.get('beta') is not None and overrides['beta'].value == 10, \
        f'{RCLPY}: Node._parameter_overrides does not hold the start values ({overrides!r})'
    overrides['beta'] = Parameter('beta', Parameter.Type.DOUBLE, 10.0)
    declared = node.declare_parameter('beta', 1.0)
    assert declared.value == 10.0 and declared.type_ is Parameter.Type.DOUBLE, \
        f'{RCLPY}: Node.declare_parameter no longer reads Node._parameter_overrides'


def test_take_waiting_takes_a_message_without_waiting(node: LifecycleNode) -> None:
    subscription = node.create_subscription(String, 'internals_topic', lambda msg: None, 10)
    publisher = node.create_publisher(String, 'internals_topic', 10)
    assert take_waiting(subscription) is None, f'{RCLPY}: a message before any was published'
    publisher.publish(String(data='waiting'))
    deadline = time.monotonic() + 10.0
    taken = None
    while taken is None and time.monotonic() < deadline:
        taken = take_waiting(subscription)
        time.sleep(0.01)
    assert isinstance(taken, String) and taken.data == 'waiting', \
        f'{RCLPY}: Subscription.handle.take_message gave {taken!r}'
    node.destroy_subscription(subscription)
    assert take_waiting(subscription) is None, \
        f'{RCLPY}: take_waiting of a destroyed subscription gave a message'


def test_rclpy_registers_the_transition_callbacks_found_on_the_instance(
        context: rclpy.Context) -> None:
    """The public path of GuardedLifecycleNode's logged callbacks (no ``_callbacks``)."""
    ran: list[str] = []

    class Probe(LifecycleNode):
        def __init__(self) -> None:
            for name in TRANSITION_CALLBACKS:
                setattr(self, name, lambda state, n=name: ran.append(n) or
                        TransitionCallbackReturn.SUCCESS)
            super().__init__('callbacks_test', context=context)

    probe = Probe()
    try:
        probe.trigger_configure()
        probe.trigger_activate()
        probe.trigger_deactivate()
        probe.trigger_cleanup()
        probe.trigger_shutdown()
    finally:
        probe.destroy_node()
    assert ran == ['on_configure', 'on_activate', 'on_deactivate', 'on_cleanup',
                   'on_shutdown'], \
        f'{RCLPY}: LifecycleNode no longer registers self.on_* as found at construction'


def test_a_moved_internal_is_named_with_the_rclpy_version() -> None:
    """What the first test prints when an rclpy release moves the internals."""

    class Moved:
        handle = None

    found = problems(Moved(), Moved())
    assert found == [
        f'{RCLPY}: LifecycleNode._state_machine is gone (cohab_ros.rclpy_internals.state_machine)',
        f'{RCLPY}: Node._parameter_overrides is not a dict of Parameters (NoneType; '
        'cohab_ros.rclpy_internals.parameter_overrides)',
        f'{RCLPY}: Subscription.handle.take_message is gone '
        '(cohab_ros.rclpy_internals.take_waiting)',
        f'{RCLPY}: Subscription.msg_type is gone (cohab_ros.rclpy_internals.take_waiting)',
        f'{RCLPY}: Subscription.raw is gone (cohab_ros.rclpy_internals.take_waiting)']
    assert rclpy_version() != 'unknown'


PRIVATE = re.compile(r'\._state_machine\b|\._parameter_overrides\b|\._callbacks\b|'
                     r'\.take_message\(|\b_rclpy\b|_LifecycleNode__')
"""The private rclpy names cohab uses (or could reach for): in rclpy_internals only."""


def test_no_other_module_touches_rclpy_internals() -> None:
    src = Path(__file__).resolve().parents[2]
    modules = sorted(src.glob('cohab_*/cohab_*/*.py'))
    assert len(modules) > 50, f'{src}: not the source tree'
    users = sorted(str(path.relative_to(src)) for path in modules
                   if path.name != 'rclpy_internals.py' and PRIVATE.search(path.read_text()))
    assert users == [], f'private rclpy names outside cohab_ros/rclpy_internals.py: {users}'
