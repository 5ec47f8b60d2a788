"""The lifecycle services of the cohab lifecycle nodes, in place of rcl's.

Node-side (imports rclpy). rcl's lifecycle services keep the last 10 requests (the services'
default QoS): of more requests sent at once, the older ones are dropped without a trace.
``LifecycleInterface`` serves the same five services, ``~/change_state``, ``~/get_state``,
``~/get_available_states``, ``~/get_available_transitions`` and ``~/get_transition_graph``,
with ``LIFECYCLE_SERVICE_QOS`` (KEEP_ALL: every request is queued, a sender held back by DDS
flow control rather than a request dropped). The node is created with
``enable_communication_interface=False``, which leaves out rcl's services only: rcl still
publishes ``~/transition_event``, and the state machine stays rclpy's (read here only,
through ``rclpy_internals.state_machine``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

from lifecycle_msgs.msg import State, Transition, TransitionDescription
from lifecycle_msgs.srv import ChangeState, GetAvailableStates, GetAvailableTransitions, GetState
from rclpy.lifecycle import LifecycleNode
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from .rclpy_internals import state_machine

LIFECYCLE_SERVICE_QOS = QoSProfile(history=HistoryPolicy.KEEP_ALL,
                                   reliability=ReliabilityPolicy.RELIABLE,
                                   durability=DurabilityPolicy.VOLATILE)
"""QoS of the lifecycle services and of their clients (``LifecycleClient``)."""

GraphEdge = tuple[int, str, int, str, int, str]
"""A transition of rclpy's state machine: id, label, start id, start label, goal id, goal label."""


class LifecycleInterface:
    """The lifecycle services of ``node``.

    ``change_state`` answers ``~/change_state`` (the node's guarded handler); the queries are
    answered from the state machine.
    """

    def __init__(self, node: LifecycleNode,
                 change_state: Callable[[ChangeState.Request, ChangeState.Response],
                                        ChangeState.Response]) -> None:
        self._node = node
        qos = LIFECYCLE_SERVICE_QOS
        node.create_service(ChangeState, '~/change_state', change_state, qos_profile=qos)
        node.create_service(GetState, '~/get_state', self._get_state, qos_profile=qos)
        node.create_service(GetAvailableStates, '~/get_available_states',
                            self._get_available_states, qos_profile=qos)
        node.create_service(GetAvailableTransitions, '~/get_available_transitions',
                            self._get_available_transitions, qos_profile=qos)
        node.create_service(GetAvailableTransitions, '~/get_transition_graph',
                            self._get_transition_graph, qos_profile=qos)

    @property
    def _machine(self) -> Any:
        return state_machine(self._node)

    # -- the queries -------------------------------------------------------------------------
    def _get_state(self, request: GetState.Request,
                   response: GetState.Response) -> GetState.Response:
        state_id, label = self._machine.current_state
        response.current_state = State(id=state_id, label=label)
        return response

    def _get_available_states(
            self, request: GetAvailableStates.Request,
            response: GetAvailableStates.Response) -> GetAvailableStates.Response:
        response.available_states = [State(id=i, label=label)
                                     for i, label in self._machine.available_states]
        return response

    def _get_available_transitions(
            self, request: GetAvailableTransitions.Request,
            response: GetAvailableTransitions.Response) -> GetAvailableTransitions.Response:
        response.available_transitions = descriptions(self._machine.available_transitions)
        return response

    def _get_transition_graph(
            self, request: GetAvailableTransitions.Request,
            response: GetAvailableTransitions.Response) -> GetAvailableTransitions.Response:
        response.available_transitions = descriptions(self._machine.transition_graph)
        return response


def descriptions(edges: Iterable[GraphEdge]) -> list[TransitionDescription]:
    """State-machine transitions as TransitionDescription messages."""
    return [TransitionDescription(transition=Transition(id=i, label=label),
                                  start_state=State(id=start_id, label=start),
                                  goal_state=State(id=goal_id, label=goal))
            for i, label, start_id, start, goal_id, goal in edges]
