"""A VAL-style plan validator: the first failing step and the unmet condition."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from .task import Goal, GroundTask, Literal, Operator, State
from .transition import parse_step, run_plan


@dataclass(frozen=True)
class PlanValidation:
    """Outcome of executing a plan from the task's initial state."""

    valid: bool
    final_state: State
    failed_step: int | None = None
    unmet: tuple[Literal, ...] = ()
    message: str = 'plan valid'

    def __bool__(self) -> bool:
        return self.valid


def validate_plan(task: GroundTask, plan: Sequence[Operator | str | tuple[str, Sequence[str]]],
                  goal: Goal | None = None, state: State | None = None) -> PlanValidation:
    """Execute ``plan`` (NOOPs allowed) and check every precondition and then the goal.

    Raises BeliefModelError for a step that names no action of the task.
    """
    run = run_plan([parse_step(task, step) for step in plan],
                   task.init if state is None else state)
    if not run.ok:
        number, missing = run.failed + 1, run.unmet(task)
        text = ', '.join(str(m) for m in missing)
        return PlanValidation(False, run.final, number, missing,
                              f'step {number} {run.blocked.label}: unmet precondition {text}')
    goal = task.goal if goal is None else goal
    unmet = tuple(lit for lit in goal if not task.holds(lit, run.final))
    if unmet:
        text = ', '.join(str(m) for m in unmet)
        return PlanValidation(False, run.final, None, unmet, f'goal not reached: {text}')
    return PlanValidation(True, run.final)
