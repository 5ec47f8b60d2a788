"""A VAL-style plan validator: the first failing step and the unmet condition."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from .errors import BeliefModelError
from .task import Goal, GroundTask, Literal, Operator, State

NOOP = 'noop'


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


def resolve(task: GroundTask, step: Operator | str | tuple[str, Sequence[str]],
            state: State | None = None) -> Operator | None:
    """An operator from an Operator, ``'(move a b c)'`` or ``('move', ['a', 'b', 'c'])``.

    Of several variants of a name, the first applicable in ``state`` (``GroundTask.operator``).
    Returns None for NOOP; raises BeliefModelError for an unknown action.
    """
    if isinstance(step, Operator):
        return step
    if isinstance(step, str):
        words = step.strip().strip('()').lower().split()
        if not words:
            raise BeliefModelError(f'empty plan step {step!r}')
        schema, args = words[0], words[1:]
    else:
        schema, args = step[0].lower(), [a.lower() for a in step[1]]
    if schema == NOOP and not args:
        return None
    op = task.operator(schema, args, state)
    if op is None:
        raise BeliefModelError(f'unknown or unreachable action ({" ".join([schema, *args])}) '
                               f'in task {task.name!r}')
    return op


def unmet_preconditions(task: GroundTask, op: Operator, state: State) -> tuple[Literal, ...]:
    """Preconditions of ``op`` that do not hold in ``state``."""
    missing = [Literal(task.facts[i]) for i in sorted(op.pre) if not state >> i & 1]
    missing += [Literal(task.facts[i], False) for i in sorted(op.pre_neg) if state >> i & 1]
    return tuple(missing)


def validate_plan(task: GroundTask, plan: Sequence[Operator | str | tuple[str, Sequence[str]]],
                  goal: Goal | None = None, state: State | None = None) -> PlanValidation:
    """Execute ``plan`` (NOOPs allowed) and check every precondition and then the goal."""
    state = task.init if state is None else state
    for number, step in enumerate(plan, start=1):
        op = resolve(task, step, state)
        if op is None:
            continue
        missing = unmet_preconditions(task, op, state)
        if missing:
            text = ', '.join(str(m) for m in missing)
            return PlanValidation(False, state, number, missing,
                                  f'step {number} {op.label}: unmet precondition {text}')
        state = op.apply(state)
    goal = task.goal if goal is None else goal
    unmet = tuple(lit for lit in goal if not task.holds(lit, state))
    if unmet:
        text = ', '.join(str(m) for m in unmet)
        return PlanValidation(False, state, None, unmet, f'goal not reached: {text}')
    return PlanValidation(True, state)
