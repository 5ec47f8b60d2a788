"""Node-side: one ExecutePlanStep goal through an rclpy ActionClient, from send to its end.

A ``GoalRunner`` waits for the server (at most ``server_timeout`` s), sends the goal, asks
for its result and reports how it ended, exactly once, to ``on_end``:

- ``done``: the server's result (SUCCEEDED; ABORTED and a result that says ``success`` false
  are failures with the server's reason);
- ``failed``: no result, for a reason the executive names: no server, the goal rejected, no
  result within ``timeout`` s (the goal is then canceled on the server), a result that is no
  valid ExecutePlanStep result, or a cancel the executive did not ask for;
- ``canceled``: the executive canceled it (``cancel``) and the server accepted: the step's
  action did not happen. A server that refuses the cancel (the action is done or finishing)
  reports its result instead.

``abandon`` stops following the goal without an end (deactivation, shutdown, the end of a
fixed step period): a goal the server accepted is canceled there, never left running.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from action_msgs.msg import GoalStatus
from cohab_core.errors import CohabError, clipped
from cohab_core.execution import StepGoal, StepResult
from cohab_ros.convert.robot import step_goal_to_msg, step_result_from_msg
from rclpy.action import ActionClient
from rclpy.node import Node
from rclpy.task import Future

POLL = 0.02
"""Seconds between two checks for the action server while waiting for it."""


@dataclass(frozen=True)
class GoalEnd:
    """How a goal ended: ``done`` / ``failed`` (with a result) or ``canceled`` (none)."""

    kind: str
    result: StepResult | None = None


class GoalRunner:
    """One goal of the plan executive (module docstring)."""

    def __init__(self, node: Node, client: ActionClient, server: str, goal: StepGoal, *,
                 timeout: float, server_timeout: float,
                 on_end: Callable[[GoalRunner, GoalEnd], None],
                 on_feedback: Callable[[StepGoal, Any], None] | None = None) -> None:
        self.node, self.client, self.server, self.goal = node, client, server, goal
        self.timeout, self.server_timeout = timeout, server_timeout
        self.canceling = False
        """A cancel was asked (the executive no longer wants this goal's action)."""
        self.sent_at: float | None = None
        self._on_end, self._on_feedback = on_end, on_feedback
        self._ended = False
        self._handle = None
        self._sent = False
        self._result_in = False
        self._poll = self._deadline = None
        self._wait_until = 0.0
        self._abandoned: Future | None = None  # answered once an abandoned goal is canceled

    # -- the goal's course ----------------------------------------------------------------
    def start(self) -> None:
        """Send the goal now, or as soon as the server is there (``server_timeout``)."""
        if self.client.server_is_ready():
            self._send()
            return
        self._wait_until = time.monotonic() + self.server_timeout
        self._poll = self.node.create_timer(POLL, self._poll_server)

    def _poll_server(self) -> None:
        if self._ended:
            return
        if self.client.server_is_ready():
            self._drop_timer('_poll')
            self._send()
        elif time.monotonic() >= self._wait_until:
            self._fail(f'no action server {self.server} (waited {self.server_timeout:g} s)')

    def _send(self) -> None:
        self._sent = True
        self.sent_at = time.monotonic()
        self._deadline = self.node.create_timer(self.timeout, self._on_timeout)
        future = self.client.send_goal_async(step_goal_to_msg(self.goal),
                                             feedback_callback=self._feedback)
        future.add_done_callback(self._on_response)

    def _on_response(self, future: Future) -> None:
        handle = self._future_value(future, 'goal request')
        if handle is None:
            return
        if self._ended:  # abandoned while the request was on its way: cancel it now
            if self._abandoned is not None:
                self._chain_cancel(handle if handle.accepted else None)
            return
        if not handle.accepted:
            self._fail(f'goal rejected by {self.server}')
            return
        self._handle = handle
        handle.get_result_async().add_done_callback(self._on_result)
        if self.canceling:
            self._request_cancel()

    def _on_result(self, future: Future) -> None:
        response = self._future_value(future, 'result request')
        if response is None or self._ended:
            return
        self._result_in = True
        status = response.status
        if status == GoalStatus.STATUS_CANCELED:
            if self.canceling:
                self._end(GoalEnd('canceled'))
            else:
                self._fail(f'canceled by {self.server}')
            return
        if status not in (GoalStatus.STATUS_SUCCEEDED, GoalStatus.STATUS_ABORTED):
            self._fail(f'{self.server} ended the goal with status {status}')
            return
        try:
            result = step_result_from_msg(response.result)
        except CohabError as err:
            self._fail(f'result rejected: {clipped(str(err))}')
            return
        if status == GoalStatus.STATUS_ABORTED and result.success:
            result = StepResult(False, f'aborted by {self.server}', result.clock_step,
                                result.holds, result.absent, result.complete)
        self._end(GoalEnd('done', result))

    def _feedback(self, msg: Any) -> None:
        if not self._ended and self._on_feedback is not None:
            self._on_feedback(self.goal, msg.feedback)

    def _on_timeout(self) -> None:
        if self._ended:
            return
        self.abandon()
        self._end_now(GoalEnd('failed', StepResult(
            False, f'timeout: no result from {self.server} within {self.timeout:g} s')))

    # -- the executive's requests ---------------------------------------------------------
    def cancel(self) -> None:
        """Cancel the goal (a re-plan changed the step's action); the end says how it went."""
        if self._ended or self.canceling:
            return
        self.canceling = True
        if not self._sent:
            self._end(GoalEnd('canceled'))  # still waiting for the server: nothing was sent
        elif self._handle is not None:
            self._request_cancel()
        # else: sent, no answer yet; _on_response cancels once the goal is accepted

    def _request_cancel(self) -> None:
        self._handle.cancel_goal_async().add_done_callback(self._on_cancel_response)

    def _on_cancel_response(self, future: Future) -> None:
        response = self._future_value(future, 'cancel request')
        if response is not None and not self._ended and response.goals_canceling:
            self._end(GoalEnd('canceled'))
        # refused: the server is finishing the action; its result ends the goal

    def abandon(self) -> Future | None:
        """Stop following the goal, no end reported; cancel it on the server if it runs there.

        Returns a future done once the server has answered the cancel (None if nothing was
        left to cancel); a goal whose request is still on its way is canceled once accepted.
        """
        self._ended = True
        self._drop_timer('_poll')
        self._drop_timer('_deadline')
        if self._result_in or not self._sent:
            return None
        self._abandoned = Future()
        if self._handle is not None:
            self._chain_cancel(self._handle)
        return self._abandoned

    def _chain_cancel(self, handle: Any) -> None:
        """Cancel ``handle`` (None: nothing to cancel); ``_abandoned`` is done with the answer."""
        done = self._abandoned
        if handle is None:
            done.set_result(None)
            return
        handle.cancel_goal_async().add_done_callback(
            lambda future: done.set_result(future.exception() or future.result()))

    # -- ending -----------------------------------------------------------------------------
    def _fail(self, reason: str) -> None:
        self._end(GoalEnd('failed', StepResult(False, reason)))

    def _end(self, end: GoalEnd) -> None:
        if self._ended:
            return
        self._ended = True
        self._drop_timer('_poll')
        self._drop_timer('_deadline')
        self._end_now(end)

    def _end_now(self, end: GoalEnd) -> None:
        self._on_end(self, end)

    def _drop_timer(self, name: str) -> None:
        timer = getattr(self, name)
        if timer is not None:
            self.node.destroy_timer(timer)
            setattr(self, name, None)

    def _future_value(self, future: Future, what: str) -> Any:
        """A future's value; None (the goal failed, unless already ended) if it raised."""
        try:
            return future.result()
        except Exception as err:  # noqa: BLE001 - rclpy raises RCLError and others here
            if not self._ended:
                self._fail(f'{what} to {self.server} failed: {type(err).__name__}: {err}')
            return None
