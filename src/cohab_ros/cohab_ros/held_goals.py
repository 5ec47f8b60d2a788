"""Node-side: an action server whose goals are held and ended later, without a coroutine.

rclpy ends a goal when its execute callback returns; an ``async`` execute callback awaiting a
future is resumed by every iteration of the executor until the future is done (Jazzy's
``Executor._wait_for_ready_callbacks`` yields in-progress tasks before it waits), a busy loop
for as long as the goal runs. ``HeldGoals`` instead keeps each accepted goal unexecuted;
``end`` stores the goal's status and result and executes it, and the execute callback only
applies them. The node decides when: at a world step, when a robot's own action (e.g. Nav2's
NavigateToPose) answers, after a timer.

``accept(goal)`` (optional) says whether to accept a goal message (rejected: the client hears
no reason); ``on_goal(handle)`` is called for each accepted goal (``handle.request`` is the
goal message); ``on_cancel(handle)`` returns the result of a goal it lets be canceled, or None
to refuse the cancel (the goal ends later as it would have).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from action_msgs.msg import GoalStatus
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.action.server import ServerGoalHandle
from rclpy.node import Node

STATUSES = ('succeed', 'abort')
"""How ``end`` may end a goal (a canceled one ends canceled whatever is asked)."""


class HeldGoals:
    """An ActionServer whose accepted goals wait for ``end`` (module docstring)."""

    def __init__(self, node: Node, action_type: Any, name: str, *,
                 on_goal: Callable[[ServerGoalHandle], None],
                 on_cancel: Callable[[ServerGoalHandle], Any],
                 accept: Callable[[Any], bool] | None = None) -> None:
        self._action_type = action_type
        self._on_goal, self._on_cancel, self._accept = on_goal, on_cancel, accept
        self._ends: dict[bytes, tuple[str, Any]] = {}
        self.server = ActionServer(node, action_type, name, self._execute,
                                   goal_callback=self._request,
                                   handle_accepted_callback=self._accepted,
                                   cancel_callback=self._cancel)

    def end(self, handle: ServerGoalHandle, status: str, result: Any) -> None:
        """End a held goal: ``status`` succeed or abort, ``result`` its Result message."""
        if status not in STATUSES:
            raise ValueError(f'status {status!r} is not one of {", ".join(STATUSES)}')
        self._ends[bytes(handle.goal_id.uuid)] = (status, result)
        handle.execute()

    def destroy(self) -> None:
        """Destroy the server (goals not ended are dropped with it)."""
        self.server.destroy()

    def _request(self, goal: Any) -> GoalResponse:
        ok = self._accept is None or self._accept(goal)
        return GoalResponse.ACCEPT if ok else GoalResponse.REJECT

    def _accepted(self, handle: ServerGoalHandle) -> None:
        self._on_goal(handle)

    def _cancel(self, handle: ServerGoalHandle) -> CancelResponse:
        if bytes(handle.goal_id.uuid) in self._ends:
            return CancelResponse.REJECT  # already ended: its result is on its way
        result = self._on_cancel(handle)
        if result is None:
            return CancelResponse.REJECT
        self.end(handle, 'abort', result)  # executed after rclpy marks it CANCELING
        return CancelResponse.ACCEPT

    def _execute(self, handle: ServerGoalHandle) -> Any:
        status, result = self._ends.pop(bytes(handle.goal_id.uuid),
                                        ('abort', self._action_type.Result()))
        if handle.status == GoalStatus.STATUS_CANCELING:
            handle.canceled()
        elif status == 'succeed':
            handle.succeed()
        else:
            handle.abort()
        return result
