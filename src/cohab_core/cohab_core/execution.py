"""The robot's execution as core values: where it is on the shared step clock.

Step clock (README, "The step clock"): every agent does one action or NOOP per step; step k
is the execution of the agents' k-th actions, from the world state s_{k-1} to s_k. The
humans' observations, the profiles' origin and the robot's state are all on this clock.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from .plan import Step
from .task import Fact
from .transition import NOOP


class Outcome(Enum):
    """How the robot's last action went."""

    NONE = 0
    SUCCEEDED = 1
    FAILED = 2


@dataclass(frozen=True, slots=True)
class RobotStatus:
    """The robot's state s_step, perceived after ``step`` steps, and its last action."""

    agent: str
    step: int
    state: tuple[Fact, ...]
    action: str = ''
    args: tuple[str, ...] = ()
    outcome: Outcome = Outcome.NONE
    reason: str = ''

    @property
    def failed(self) -> bool:
        """Whether the last action failed (its preconditions did not hold in the world)."""
        return self.outcome is Outcome.FAILED

RUNNABLE = ('OPTIMAL', 'FEASIBLE')
"""Plan statuses the robot follows; under any other it does NOOP."""


def action_text(action: str, args: tuple[str, ...]) -> str:
    """``(move robot room1 hall1)``, or ``noop``."""
    return action if action == NOOP else '(' + ' '.join((action, *args)) + ')'


@dataclass(frozen=True, slots=True)
class StepGoal:
    """One plan step's action for the robot at clock step ``step`` (an ExecutePlanStep goal)."""

    agent: str
    action: str
    args: tuple[str, ...]
    step: int

    @property
    def label(self) -> str:
        """The action as text, e.g. ``(move robot room1 hall1)`` or ``noop``."""
        return action_text(self.action, self.args)

    def same_action(self, other: StepGoal | None) -> bool:
        """Whether ``other`` asks for the same action at the same step."""
        return other is not None and (self.agent, self.action, self.args, self.step) == (
            other.agent, other.action, other.args, other.step)


@dataclass(frozen=True, slots=True)
class StepResult:
    """How a StepGoal went (an ExecutePlanStep result, or a failure the executive saw).

    ``holds`` / ``absent``: atoms the robot perceived true / false after the action;
    ``complete``: ``holds`` is its whole state. ``clock_step``: the step the robot is at,
    when the server owns the clock (the simulated world); None: the goal's step.
    """

    success: bool
    reason: str = ''
    clock_step: int | None = None
    holds: tuple[Fact, ...] = ()
    absent: tuple[Fact, ...] = ()
    complete: bool = False


@dataclass(frozen=True, slots=True)
class PlanView:
    """What the robot executes of a RobotPlan: its steps by index from ``origin_step``.

    ``steps``: index 1..T, plan step i is executed at clock step ``origin_step + i``;
    ``awaiting``: negotiation requests not answered yet (0: settled); ``seconds``: the
    solve's wall time.
    """

    status: str
    origin_step: int
    steps: tuple[Step, ...]
    awaiting: int = 0
    seconds: float = 0.0

    @property
    def runnable(self) -> bool:
        """Whether the robot follows it (OPTIMAL or FEASIBLE)."""
        return self.status in RUNNABLE

    def action_at(self, step: int) -> tuple[str, tuple[str, ...]]:
        """The action (name, args) for clock step ``step``; NOOP outside it or if not runnable."""
        if not self.runnable:
            return NOOP, ()
        index = step - self.origin_step
        for step in self.steps:
            if step.index == index:
                return (NOOP, ()) if step.noop else (step.action, step.args)
        return NOOP, ()
