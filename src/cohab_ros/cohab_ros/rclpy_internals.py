"""The rclpy internals cohab relies on, all of them, behind one wall (rclpy 7.1, Jazzy).

Node-side (imports rclpy). Each one has no public equivalent in Jazzy's rclpy:

- ``state_machine(node)``: ``LifecycleNode._state_machine``, rclpy's lifecycle state machine
  (``current_state``, ``available_states``, ``available_transitions``, ``transition_graph``:
  id/label tuples). rclpy has no public getter of a lifecycle node's state; the node's own
  lifecycle services (``lifecycle_interface``) and the transition guard (``lifecycle``) read
  it, never write it.
- ``parameter_overrides(node)``: ``Node._parameter_overrides``, the values given at start
  (``-p``, ``--params-file``) by name, which ``declare_parameter`` reads. rclpy exposes them
  nowhere else; ``GuardedLifecycleNode.declare_parameter`` turns an INTEGER override of a
  double parameter into that number as a DOUBLE there before declaring it.
- ``take_waiting(subscription)``: the next message waiting in a subscription's reader,
  without waiting (``Subscription.handle.take_message``, what rclpy's executor and
  ``rclpy.wait_for_message`` call); rclpy has no public non-blocking take.

``problems()`` checks each against the installed rclpy (test_rclpy_internals runs it): after
an rclpy release, a name that moved is reported with the rclpy version, before a node meets it.
"""

from __future__ import annotations

import importlib.metadata
from typing import Any

from rclpy.lifecycle import LifecycleNode
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.subscription import Subscription

MACHINE_QUERIES = ('current_state', 'available_states', 'available_transitions',
                   'transition_graph')
"""What is read of rclpy's lifecycle state machine."""


def rclpy_version() -> str:
    """The installed rclpy's version (its wheel's, or the ROS package's), or 'unknown'."""
    for name in ('rclpy', 'ros-jazzy-rclpy', 'ros-rclpy'):
        try:
            return importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            continue
    return 'unknown'


def state_machine(node: LifecycleNode) -> Any:
    """Rclpy's state machine of ``node`` (read only: its ``MACHINE_QUERIES``)."""
    return node._state_machine


def parameter_overrides(node: Node) -> dict[str, Parameter]:
    """The start values of ``node``'s parameters by name; ``declare_parameter`` reads them."""
    overrides = getattr(node, '_parameter_overrides', None)
    return overrides if isinstance(overrides, dict) else {}


def take_waiting(subscription: Subscription) -> Any | None:
    """The next message waiting in the subscription's reader, if any (None once destroyed)."""
    try:
        with subscription.handle:
            taken = subscription.handle.take_message(subscription.msg_type, subscription.raw)
    except RuntimeError:  # rclpy's InvalidHandle (destroyed) or RCLError
        return None
    return taken[0] if taken is not None else None


def problems(lifecycle_node: LifecycleNode, subscription: Subscription) -> list[str]:
    """What of the internals above the installed rclpy lacks, one line each ([] = all there).

    ``lifecycle_node`` is any LifecycleNode (its ``_parameter_overrides`` must be a dict of
    Parameters), ``subscription`` any subscription of it.
    """
    where = f'rclpy {rclpy_version()}'
    found = []
    machine = getattr(lifecycle_node, '_state_machine', None)
    if machine is None:
        found.append(f'{where}: LifecycleNode._state_machine is gone '
                     '(cohab_ros.rclpy_internals.state_machine)')
    else:
        for query in MACHINE_QUERIES:
            if not hasattr(machine, query):
                found.append(f'{where}: LifecycleNode._state_machine.{query} is gone '
                             '(cohab_ros.rclpy_internals.state_machine)')
    overrides = getattr(lifecycle_node, '_parameter_overrides', None)
    if not isinstance(overrides, dict) or not all(
            isinstance(p, Parameter) for p in overrides.values()):
        found.append(f'{where}: Node._parameter_overrides is not a dict of Parameters '
                     f'({type(overrides).__name__}; cohab_ros.rclpy_internals.'
                     'parameter_overrides)')
    handle = getattr(subscription, 'handle', None)
    if not callable(getattr(handle, 'take_message', None)):
        found.append(f'{where}: Subscription.handle.take_message is gone '
                     '(cohab_ros.rclpy_internals.take_waiting)')
    for name in ('msg_type', 'raw'):
        if not hasattr(subscription, name):
            found.append(f'{where}: Subscription.{name} is gone '
                         '(cohab_ros.rclpy_internals.take_waiting)')
    return found
