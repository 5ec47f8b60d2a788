r"""Applying an action or a plan to a state: δ(a, s) with one meaning for NOOP and failure.

The transition function of section 2.1, delta(a, s) = (s \\ eff-(a)) U eff+(a), is defined
only where every precondition of a holds. A plan here is a sequence of steps, each one of

- an ``Operator``: that action;
- a tuple of operators: the variants of one action name (a domain may define a name several
  times); the first variant applicable in the state is taken, and none applicable is a
  failure. The empty tuple is an action the task does not contain: always a failure;
- ``None``: NOOP, the agent does nothing for one step; the state is unchanged and the step
  still counts (one step of the shared step clock). As text, NOOP is ``noop``.

A step fails when its action does not apply in the state it is taken in: the plan's run
stops there (``Run.failed``), and nothing of that step or the later ones is applied.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from .errors import BeliefModelError
from .task import GroundTask, Literal, Operator, State

NOOP = 'noop'
"""The text of the NOOP action; in a sequence of operators NOOP is ``None``."""

PlanStep = Operator | tuple[Operator, ...] | None
"""One step of a plan: an operator, the variants of one action name, or None (NOOP)."""


def choose(step: PlanStep, state: State) -> Operator | None:
    """The operator a non-NOOP step takes in ``state``: itself, or its first applicable variant.

    None if it does not apply there (for a tuple of variants: none of them does).
    """
    if isinstance(step, Operator):
        return step if step.applicable(state) else None
    return next((op for op in step if op.applicable(state)), None)


def apply(state: State, step: PlanStep) -> State | None:
    """The state after one step: δ(a, s), ``state`` itself for NOOP, None if a fails to apply."""
    if step is None:
        return state
    op = choose(step, state)
    return None if op is None else op.apply(state)


@dataclass(frozen=True, slots=True)
class Run:
    """The states s_0..s_k a plan goes through, and the step that stopped it if one did.

    ``states`` has one state per step applied after s_0 (NOOPs included). ``failed``: the
    index in the plan of the first step that does not apply (None: every step applied);
    ``blocked``: that step's operator (its first variant; None for an action the task
    lacks).
    """

    states: tuple[State, ...]
    failed: int | None = None
    blocked: Operator | None = None

    @property
    def ok(self) -> bool:
        """Whether every step applied."""
        return self.failed is None

    @property
    def final(self) -> State:
        """The last state reached (where the plan stopped, if a step failed)."""
        return self.states[-1]

    def unmet(self, task: GroundTask) -> tuple[Literal, ...]:
        """The preconditions of the failed step that do not hold where it was taken."""
        if self.blocked is None:
            return ()
        return unmet_preconditions(task, self.blocked, self.final)


def run_plan(plan: Iterable[PlanStep], state: State) -> Run:
    """Apply a plan's steps in order from ``state`` (module docstring: NOOP and failure)."""
    states = [state]
    for number, step in enumerate(plan):
        after = apply(state, step)
        if after is None:
            first = step if isinstance(step, Operator) else next(iter(step), None)
            return Run(tuple(states), number, first)
        state = after
        states.append(state)
    return Run(tuple(states))


def unmet_preconditions(task: GroundTask, op: Operator, state: State) -> tuple[Literal, ...]:
    """Preconditions of ``op`` that do not hold in ``state``."""
    missing = [Literal(task.facts[i]) for i in sorted(op.pre) if not state >> i & 1]
    missing += [Literal(task.facts[i], False) for i in sorted(op.pre_neg) if state >> i & 1]
    return tuple(missing)


def parse_step(task: GroundTask, step: Operator | str | tuple[str, Sequence[str]]) -> PlanStep:
    """A plan step from an Operator, ``'(move a b c)'``, ``('move', ['a', 'b', 'c'])`` or NOOP.

    A named action is the tuple of its variants; raises BeliefModelError for an unknown one.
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
    variants = task.variants(schema, args)
    if not variants:
        raise BeliefModelError(f'unknown or unreachable action ({" ".join([schema, *args])}) '
                               f'in task {task.name!r}')
    return variants
