"""The plan executive's rules without ROS: which goal for which step, the state after it.

The step clock (docs/closed_loop.md): the robot has completed ``step`` steps and is in
s_step; the goal it works on is its action for clock step ``step + 1``, the plan step of index
``step + 1 - origin_step`` of the plan it follows (``PlanView.action_at``; NOOP past the
plan's end, or for a plan that is not OPTIMAL or FEASIBLE).

Which plan (``Execution.wanted``):

- ``wall`` clock: the latest plan. The first action waits for the first plan, and after a
  FAILED step k the plan's actions wait for a re-plan made from that step (``origin_step``
  >= k): a failure leads to a re-plan. Meanwhile the robot waits out steps with NOOP when the
  server answered the failed goal (the clock goes on), and sends nothing when it did not (no
  server, rejected, timed out: a server that keeps refusing cannot run the clock);
- ``lockstep`` clock: only the *settled* plan of the current step (``origin_step`` = step,
  ``awaiting_answers`` = 0), so that the world, which waits for every agent's action, applies
  step k + 1 exactly when the planner has answered everything of step k.

The state after a goal (``Execution.finish``): on success, the action's effects applied to the
believed state (the robot's task, its problem file's state at step 0); on failure, the state
unchanged by it; then corrected by what the result reports the robot perceived (``holds`` true,
``absent`` false, or ``holds`` the whole state when ``complete``). The robot's step becomes the
goal's step, or the ``clock_step`` a server that owns the clock reports.

Server and timeout settings (``assignments``): ``schema=value`` texts, e.g.
``move=/robot/navigate`` or ``move=300``, one per schema, with a default for all others.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from typing import TypeVar

from cohab_core.errors import ExecutiveError
from cohab_core.execution import NOOP, Outcome, PlanView, RobotStatus, StepGoal, StepResult
from cohab_core.task import Fact, GroundTask, State

T = TypeVar('T')

MAX_ASSIGNMENTS = 1000
"""The most ``schema=value`` entries of one parameter."""


def assignments(entries: Iterable[str], what: str,
                value: Callable[[str], T]) -> dict[str, T]:
    """``schema=value`` texts -> {schema: value(text)}; ExecutiveError naming the bad entry.

    Schemas are lower-cased; ``value`` raises ValueError on a bad value.
    """
    found: dict[str, T] = {}
    for i, entry in enumerate(entries):
        if i >= MAX_ASSIGNMENTS:
            raise ExecutiveError(f'{what}: more than {MAX_ASSIGNMENTS} entries')
        schema, sep, text = (part.strip() for part in entry.partition('='))
        schema = schema.lower()
        if not sep or not schema or not text or any(c.isspace() or c in '()' for c in schema):
            raise ExecutiveError(f'{what}[{i}]: {entry!r} is not schema=value')
        if schema in found:
            raise ExecutiveError(f'{what}[{i}]: schema {schema!r} given twice')
        try:
            found[schema] = value(text)
        except ValueError as err:
            raise ExecutiveError(f'{what}[{i}]: {entry!r}: {err}') from None
    return found


def seconds(text: str) -> float:
    """A positive finite number of seconds, at most a day."""
    value = float(text)
    if not math.isfinite(value) or not 0 < value <= 86400:
        raise ValueError(f'{text} s is not in (0, 86400]')
    return value


class Execution:
    """Where the robot is on the step clock, what it believes, which plan it follows."""

    def __init__(self, task: GroundTask, agent: str, *, lockstep: bool = False) -> None:
        self.task = task
        self.agent = agent
        self.lockstep = lockstep
        self.step = 0
        self.state: State = task.init
        self.plan: PlanView | None = None
        self._replan_from: int | None = None  # after a FAILED step: a plan from that step
        self._idle = False  # meanwhile: NOOP steps (the server answered) or nothing
        self.status = RobotStatus(agent, 0, tuple(task.facts_of(task.init)))

    def take_plan(self, plan: PlanView) -> None:
        """The latest plan."""
        self.plan = plan

    def wanted(self) -> StepGoal | None:
        """The goal for the next step, or None while the robot must wait (module docstring)."""
        plan, step = self.plan, self.step
        if plan is None:
            return None
        if self.lockstep:
            if plan.origin_step != step or plan.awaiting:
                return None
        elif self._replan_from is not None and plan.origin_step < self._replan_from:
            return StepGoal(self.agent, NOOP, (), step + 1) if self._idle else None
        action, args = plan.action_at(step + 1)
        return StepGoal(self.agent, action, args, step + 1)

    def finish(self, goal: StepGoal, result: StepResult,
               answered: bool = True) -> tuple[RobotStatus, list[str]]:
        """The robot's status after ``goal`` ended with ``result``; notes on what was ignored.

        ``answered``: the result is the server's (not a failure the executive saw itself).
        """
        state, notes = self.state, []
        if result.success and goal.action != NOOP:
            op = self.task.operator(goal.action, goal.args)
            if op is None:
                notes.append(f'{goal.label} is not an action of the robot\'s task: its effects '
                             'are not applied')
            else:
                state = op.apply(state)
        state, ignored = perceived(self.task, state, result)
        if ignored:
            notes.append('perceived atoms that are not fluents of the robot\'s task ignored: '
                         + ', '.join(map(str, ignored[:5])) + (' ...' if len(ignored) > 5 else ''))
        step = goal.step if result.clock_step is None else result.clock_step
        outcome = Outcome.SUCCEEDED if result.success else Outcome.FAILED
        reason = '' if result.success else (result.reason or 'no reason given')
        self.step, self.state = step, state
        self._replan_from = None if result.success or self.lockstep else step
        self._idle = answered
        self.status = RobotStatus(self.agent, step, tuple(self.task.facts_of(state)),
                                  goal.action, goal.args, outcome, reason)
        return self.status, notes


def perceived(task: GroundTask, state: State, result: StepResult) -> tuple[State, list[Fact]]:
    """``state`` corrected by the result's perceived atoms; the atoms not of ``task``."""
    ignored = [f for f in (*result.holds, *result.absent) if f not in task.index]
    holds = task.state_of(f for f in result.holds if f in task.index)
    if result.complete:
        return holds, ignored
    absent = task.state_of(f for f in result.absent if f in task.index)
    return (state | holds) & ~absent, ignored
