"""Re-planning from where the robot really is: the closed loop's planner side.

The robot's plan is made at absolute step ``origin`` of the shared step clock from the
robot's state at that step (``PlanInEffect``). When the robot reports its state after a
step (``RobotStatus``), the plan still holds if the state is the one the plan predicts for
that step; otherwise (an action failed, the world changed the robot's state) the planner
re-plans from the reported state and step (``replan_reason``). A re-plan keeps the goal,
starts at the current step and so never redoes executed actions.

Perceived resource fluents. The robot's demands on ξ fluents are read against the humans'
predicted world (problem.py): a medkit the predictions put in room3 is "there" for the
planner. When the robot's action failed because such a fluent did not hold, the fluent is
*lost*: its profile is taken as 0 from now on (``forget_fluents``) until the robot perceives
it true again, so the re-plan does not repeat the failed action.

Agreements. A human who accepted a negotiation request leaves the resource free in the asked
steps: his usage profile is taken as 0 there (``keep_agreements``), so the re-plans that follow
keep the negotiated plan instead of planning around his predicted use again.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from cohab_core.execution import RobotStatus
from cohab_core.plan import PlanResult
from cohab_core.profile import ProfileKind, ProfileSet
from cohab_core.scenario import ResourceSpec
from cohab_core.task import Fact, GroundTask, State
from cohab_core.transition import run_plan


@dataclass(frozen=True)
class PlanInEffect:
    """The robot's current plan and the state it starts from (at step ``result.origin``)."""

    result: PlanResult
    start: State

    def expected(self, step: int) -> State | None:
        """The state the plan predicts after absolute ``step`` (None: before it, or broken)."""
        k = step - self.result.origin
        if k < 0:
            return None
        run = run_plan(self.result.steps[:k], self.start)
        return run.final if run.ok else None


def replan_reason(plan: PlanInEffect | None, task: GroundTask, status: RobotStatus,
                  state: State) -> str:
    """Why the reported robot state leaves the plan in effect ('' if it follows it)."""
    if plan is None or not plan.result.solved:
        return 'no plan in effect'
    if status.failed:
        label = '(' + ' '.join((status.action, *status.args)) + ')'
        return f'{label} failed at step {status.step}: {status.reason or "no reason given"}'
    expected = plan.expected(status.step)
    if expected is None:
        return f'step {status.step} is before the plan made at step {plan.result.origin}'
    if expected != state:
        missing = task.facts_of(expected & ~state)
        extra = task.facts_of(state & ~expected)
        parts = ([f'expected {", ".join(map(str, missing))}'] if missing else []) + \
                ([f'unexpected {", ".join(map(str, extra))}'] if extra else [])
        return f'state at step {status.step} differs from the plan: ' + '; '.join(parts)
    return ''


def lost_fluents(task: GroundTask, resources: ResourceSpec, status: RobotStatus,
                 state: State) -> set[Fact]:
    """ξ fluents the failed action needed and the robot perceives false."""
    if not status.failed:
        return set()
    op = task.operator(status.action, status.args)
    if op is None:
        return set()
    return {task.facts[i] for i in op.pre
            if not state >> i & 1 and resources.influenced(task.facts[i]) is not None}


def perceived(lost: Iterable[Fact], task: GroundTask, state: State) -> set[Fact]:
    """The lost fluents the robot does not yet perceive true again."""
    return {f for f in lost if not state >> task.index[f] & 1} if lost else set()


def forget_fluents(profiles: ProfileSet, lost: Iterable[Fact]) -> ProfileSet:
    """``profiles`` with G^f = 0 at every step for each lost fluent f."""
    lost = set(lost)
    if not lost:
        return profiles
    return ProfileSet(profiles.origin_step, tuple(
        dataclasses.replace(p, values=(0.0,) * len(p.values))
        if p.kind is ProfileKind.FLUENT and p.fluent in lost else p
        for p in profiles.profiles))


def keep_agreements(profiles: ProfileSet,
                    granted: Mapping[tuple[str, str], Iterable[int]]) -> ProfileSet:
    """``profiles`` with G^λ = 0 where a human agreed to leave λ free (section 3.3).

    ``granted`` maps (human, resource) to the absolute steps of the accepted requests: his
    usage profile of that resource is 0 there, so later re-plans keep the negotiated plan.
    """
    if not granted:
        return profiles
    origin = profiles.origin_step
    out = []
    for p in profiles.profiles:
        steps = set(granted.get((p.source_agent, p.resource), ()))
        if p.kind is ProfileKind.USAGE and steps:
            p = dataclasses.replace(p, values=tuple(
                0.0 if origin + i in steps else v for i, v in enumerate(p.values)))
        out.append(p)
    return ProfileSet(origin, tuple(out))
