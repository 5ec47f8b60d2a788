"""Drive a lifecycle node through its transitions via ``<node>/change_state`` and ``get_state``.

The client never spins on its own: every call runs the given executor until the answer
arrives or the timeout passes, so it must be used from the thread that owns the executor.
Its service clients keep every response (``LIFECYCLE_SERVICE_QOS``, KEEP_ALL): a client's
response reader receives the answers to every client of the service, and with the default
depth of 10 its own answer was overwritten when many clients asked at once. A request that
gets no answer in time is an error (``LifecycleError``), never dropped silently.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from cohab_core.errors import NodeError
from cohab_ros.lifecycle_interface import LIFECYCLE_SERVICE_QOS
from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rclpy.executors import Executor
from rclpy.node import Node

# Transition to take to reach "finalized" from each primary state (id -> transition id).
SHUTDOWN_FROM = {
    State.PRIMARY_STATE_UNCONFIGURED: Transition.TRANSITION_UNCONFIGURED_SHUTDOWN,
    State.PRIMARY_STATE_INACTIVE: Transition.TRANSITION_INACTIVE_SHUTDOWN,
    State.PRIMARY_STATE_ACTIVE: Transition.TRANSITION_ACTIVE_SHUTDOWN,
}


TRANSITION_NAMES = {
    Transition.TRANSITION_CONFIGURE: 'configure', Transition.TRANSITION_CLEANUP: 'cleanup',
    Transition.TRANSITION_ACTIVATE: 'activate', Transition.TRANSITION_DEACTIVATE: 'deactivate',
    **{t: 'shutdown' for t in SHUTDOWN_FROM.values()},
}


GOAL_OF = {
    Transition.TRANSITION_CONFIGURE: State.PRIMARY_STATE_INACTIVE,
    Transition.TRANSITION_CLEANUP: State.PRIMARY_STATE_UNCONFIGURED,
    Transition.TRANSITION_ACTIVATE: State.PRIMARY_STATE_ACTIVE,
    Transition.TRANSITION_DEACTIVATE: State.PRIMARY_STATE_INACTIVE,
    **{t: State.PRIMARY_STATE_FINALIZED for t in SHUTDOWN_FROM.values()},
}
ATTEMPT = 1.0
"""Seconds before a change_state request is re-sent (see LifecycleClient.change)."""


class LifecycleError(NodeError):
    """A lifecycle service that is missing, timed out or refused a transition."""


class _NoAnswerError(LifecycleError):
    """A service call that got no answer in time."""


class LifecycleClient:
    """Client of one lifecycle node's ``change_state`` and ``get_state`` services."""

    def __init__(self, node: Node, executor: Executor, target: str) -> None:
        self.target = target.rstrip('/') or '/'
        self._executor = executor
        self._change = node.create_client(ChangeState, f'{self.target}/change_state',
                                          qos_profile=LIFECYCLE_SERVICE_QOS)
        self._get = node.create_client(GetState, f'{self.target}/get_state',
                                       qos_profile=LIFECYCLE_SERVICE_QOS)

    def wait(self, timeout: float = 10.0, alive: Callable[[], bool] = lambda: True) -> None:
        """Wait until both services are up; LifecycleError after ``timeout`` seconds.

        ``alive`` is polled while waiting: returning False (the node's process died)
        ends the wait early with a LifecycleError.
        """
        deadline = time.monotonic() + timeout
        while not (self._change.service_is_ready() and self._get.service_is_ready()):
            if not alive():
                raise LifecycleError(f'{self.target}: process exited before its lifecycle '
                                     'services came up')
            if time.monotonic() > deadline:
                raise LifecycleError(f'{self.target}: no lifecycle services after {timeout:g} s')
            self._executor.spin_once(timeout_sec=0.05)

    def _call(self, client: object, request: object, timeout: float) -> object:
        future = client.call_async(request)
        self._executor.spin_until_future_complete(future, timeout_sec=timeout)
        if not future.done():
            client.remove_pending_request(future)
            raise _NoAnswerError(f'{self.target}: {client.srv_name} did not answer within '
                                 f'{timeout:g} s')
        if future.exception() is not None:
            raise LifecycleError(f'{self.target}: {client.srv_name}: {future.exception()}')
        return future.result()

    def state(self, timeout: float = 5.0) -> tuple[int, str]:
        """The primary state (id, label), e.g. (3, 'active')."""
        current = self._call(self._get, GetState.Request(), timeout).current_state
        return current.id, current.label

    def change(self, transition: int, timeout: float = 15.0) -> None:
        """Request a transition; LifecycleError if the node refuses or fails it.

        The request is re-sent every ``ATTEMPT`` seconds until ``timeout``: a node that
        was killed and restarted under the same name leaves stale service endpoints
        behind (until its DDS lease expires), so a first request may reach only the dead
        server. Before each re-send the state is read: a node already in the transition's
        goal state (the answer, not the request, was lost) counts as done, and a node
        between states (the request arrived, the transition runs) is waited for, not asked
        again. A request that still arrives twice is refused by the node
        (``cohab_ros.lifecycle.GuardedLifecycleNode``); then the state decides.
        """
        request = ChangeState.Request()
        request.transition.id = transition
        name = TRANSITION_NAMES.get(transition, f'transition {transition}')
        goal = GOAL_OF.get(transition)
        deadline = time.monotonic() + timeout
        while True:
            remaining = deadline - time.monotonic()
            try:
                success = self._call(self._change, request, max(0.05, min(ATTEMPT,
                                                                          remaining))).success
            except _NoAnswerError:
                if deadline - time.monotonic() <= 0:
                    raise _NoAnswerError(f'{self.target}: {name}: change_state did not answer '
                                         f'within {timeout:g} s') from None
                if self._reached(goal, deadline):
                    return
                continue
            if success:
                return
            state, label = self.state()
            if state == goal:
                return
            raise LifecycleError(f'{self.target}: {name} failed (now {label}); see the '
                                 'node log for the reason')

    def _reached(self, goal: int | None, deadline: float) -> bool:
        """Whether the node is in ``goal``, waiting while it is between states.

        False if it is in another primary state or does not answer: the request is to be
        sent (again).
        """
        while True:
            try:
                state = self.state(timeout=min(ATTEMPT, 0.5))[0]
            except _NoAnswerError:
                return False
            if state == goal:
                return True
            if state < State.TRANSITION_STATE_CONFIGURING or time.monotonic() > deadline:
                return False
            self._executor.spin_once(timeout_sec=0.05)  # a transition runs: ask again

    def configure(self, timeout: float = 15.0) -> None:
        """Unconfigured -> inactive."""
        self.change(Transition.TRANSITION_CONFIGURE, timeout)

    def activate(self, timeout: float = 15.0) -> None:
        """Inactive -> active."""
        self.change(Transition.TRANSITION_ACTIVATE, timeout)

    def deactivate(self, timeout: float = 15.0) -> None:
        """Active -> inactive."""
        self.change(Transition.TRANSITION_DEACTIVATE, timeout)

    def cleanup(self, timeout: float = 15.0) -> None:
        """Inactive -> unconfigured."""
        self.change(Transition.TRANSITION_CLEANUP, timeout)

    def shutdown(self, timeout: float = 15.0) -> None:
        """Any primary state -> finalized (deactivating an active node first)."""
        state, _ = self.state()
        if state == State.PRIMARY_STATE_ACTIVE:
            self.deactivate(timeout)
            state = State.PRIMARY_STATE_INACTIVE
        if state in SHUTDOWN_FROM:
            self.change(SHUTDOWN_FROM[state], timeout)
