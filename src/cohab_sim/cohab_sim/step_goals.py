"""Node-side: world_node serves ExecutePlanStep goals (the plan executive's) on its own clock.

A goal is an agent's submission for one step, like an AgentAction on ``/world/actions``: the
world applies it at the step it belongs to, on either clock, and the goal ends then with the
agent's outcome and its view of the world (``holds`` = the true fluents of its own task,
``complete``) at ``clock_step`` = that step. The world owns the clock: a goal for another
step than the pending one ends at once, failed, reporting the world's step (the executive
takes it). A newer goal or AgentAction for the same agent and step replaces a goal (it ends
failed, superseded); a goal canceled before its step is applied withdraws its submission;
one canceled later is refused (its result comes with the step). The goals are held, not
awaited (``cohab_ros.held_goals``).
"""

from __future__ import annotations

from collections.abc import Callable

from cohab_core.errors import CohabError, clipped
from cohab_core.execution import StepGoal, StepResult
from cohab_core.task import Fact
from cohab_ros.convert.robot import feedback_to_msg, step_goal_from_msg, step_result_to_msg
from cohab_ros.held_goals import HeldGoals
from rclpy.action.server import ServerGoalHandle
from rclpy.node import Node

from cohab_msgs.action import ExecutePlanStep

Key = tuple[str, int]
"""(agent, step) of a submission."""


class StepGoals:
    """The world's ExecutePlanStep server (module docstring).

    ``submit(goal)`` stores a goal's action as the agent's submission for its step and
    returns '' (it may apply the step at once, lockstep), or why the goal cannot be taken;
    ``withdraw(agent, step)`` drops the submission of a canceled goal; ``clock()`` is the
    world's current step, ``view(agent)`` the agent's true fluents.
    """

    def __init__(self, node: Node, name: str, *, submit: Callable[[StepGoal], str],
                 withdraw: Callable[[str, int], None], clock: Callable[[], int],
                 view: Callable[[str], tuple[Fact, ...]]) -> None:
        self._submit, self._withdraw, self._clock, self._view = submit, withdraw, clock, view
        self._waiting: dict[Key, ServerGoalHandle] = {}
        self._goals = HeldGoals(node, ExecutePlanStep, name, on_goal=self._on_goal,
                                on_cancel=self._on_cancel)

    def destroy(self) -> None:
        """End every waiting goal (aborted) and destroy the server."""
        for key in list(self._waiting):
            self._end(key, StepResult(False, 'the world was shut down', self._clock()))
        self._goals.destroy()

    def _on_goal(self, handle: ServerGoalHandle) -> None:
        try:
            goal = step_goal_from_msg(handle.request)
        except CohabError as err:
            self._finish(handle, self._failure(f'goal rejected: {clipped(str(err))}'))
            return
        key = (goal.agent, goal.step)
        self.supersede(*key, by=f'a newer goal for step {goal.step}')
        self._waiting[key] = handle
        reason = self._submit(goal)  # may apply the step and end the goal at once
        if self._waiting.get(key) is not handle:
            return
        if reason:
            self._end(key, self._failure(reason))
        else:
            handle.publish_feedback(feedback_to_msg(f'waiting for step {goal.step}'))

    def supersede(self, agent: str, step: int, by: str) -> None:
        """A newer submission for (agent, step) arrived ``by``: that goal ends failed."""
        if (agent, step) in self._waiting:
            self._end((agent, step), self._failure(f'superseded by {by}'))

    def applied(self, step: int, outcomes: dict[str, tuple[bool, str]]) -> None:
        """Step ``step`` was applied: each goal for it ends with its agent's outcome.

        ``outcomes`` maps agent -> (succeeded, reason); a goal of an earlier step (none is
        left normally) ends failed.
        """
        for key in sorted(k for k in self._waiting if k[1] <= step):
            agent, at = key
            ok, reason = outcomes.get(agent, (False, 'no outcome')) if at == step else \
                (False, f'step {at} was applied without this goal')
            self._end(key, StepResult(ok, reason, step, self._view(agent), (), True))

    def _on_cancel(self, handle: ServerGoalHandle) -> ExecutePlanStep.Result | None:
        key = next((k for k, h in self._waiting.items() if h is handle), None)
        if key is None:
            return None  # its step is applied: the result says how it went
        del self._waiting[key]
        self._withdraw(*key)
        return step_result_to_msg(self._failure('canceled'))

    def _failure(self, reason: str) -> StepResult:
        """A failed result at the world's current step."""
        return StepResult(False, reason, self._clock())

    def _end(self, key: Key, result: StepResult) -> None:
        self._finish(self._waiting.pop(key), result)

    def _finish(self, handle: ServerGoalHandle, result: StepResult) -> None:
        self._goals.end(handle, 'succeed' if result.success else 'abort',
                        step_result_to_msg(result))
