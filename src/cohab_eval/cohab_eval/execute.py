"""Execution in the simulation core: F of section 4.2, an actual conflict or not.

The human really follows his plan (the observed prefix, then an optimal continuation for
his real goal), the robot its plan, one action each per step of ``cohab_sim.world.World``,
from the robot's start step on (the paper protocol: step 0, with the human's first
observed action; the live protocol: after the observations). Neither re-plans: the
evaluation measures the plan the robot made (the ``closed`` protocol's re-planning robot,
``cohab_eval.closed``, is judged by the same ``Recorder``). An *actual conflict* is, at
some step,

- a ``Conflict`` of the world between the robot and another agent: both demand one medkit
  at one step (one holds it while the other reaches for it, or both reach for it); or
- a robot action on a resource that fails because a resource fluent it needs held earlier
  in the episode and no longer does: its pick-up finds the medkit *gone* (the human took
  it, or took it elsewhere).

A pick-up that fails because the medkit was never there (the robot waited for the human to
bring it, and he did not) is a failed plan, not a conflict: it is counted in ``failures``
and ``robot_goal``, not in F.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from cohab_core.task import Operator
from cohab_core.world_step import ActionOutcome, Conflict, StepRecord
from cohab_sim.world import World


@dataclass(frozen=True)
class Execution:
    """What executing one robot plan beside the human's plan did."""

    steps: int
    conflicts: tuple[Conflict, ...]
    """The world's conflicts involving the robot."""
    gone: tuple[ActionOutcome, ...]
    """The robot's failed resource actions that found a resource fluent gone."""
    failures: tuple[ActionOutcome, ...]
    """Every failed robot action."""
    robot_goal: bool
    human_goal: bool

    @property
    def actual_conflict(self) -> bool:
        """Section 4.2's F for this instance: a conflict, or a medkit found gone."""
        return bool(self.conflicts or self.gone)


class Recorder:
    """F's evidence over one episode of the world, fed each StepRecord as it is applied.

    The one conflict rule of the module docstring, shared by ``execute`` (open loop) and
    ``cohab_eval.closed`` (closed loop): call ``add`` right after each ``World.step`` (the
    world's state is then the one the record led to), from ``World.reset`` on.
    """

    def __init__(self, world: World, agent: str) -> None:
        self.world = world
        self.agent = agent
        self.steps = 0
        self.conflicts: list[Conflict] = []
        self.gone: list[ActionOutcome] = []
        self.failures: list[ActionOutcome] = []
        self._seen = world.state  # every fluent that held at some step so far

    def add(self, record: StepRecord) -> None:
        """Count the step's conflicts and the agent's failure, if any."""
        self.steps += 1
        self.conflicts += [c for c in record.conflicts
                           if self.agent in c.agents and len(c.agents) > 1]
        out = record.outcome(self.agent)
        if not out.succeeded:  # a NOOP never fails
            self.failures.append(out)
            if _found_gone(self.world, out, self._seen):
                self.gone.append(out)
        self._seen |= self.world.state

    def execution(self, human: str) -> Execution:
        """The record so far; the goals as the world's state has them now."""
        return Execution(self.steps, tuple(self.conflicts), tuple(self.gone),
                         tuple(self.failures), self.world.reached(self.agent),
                         self.world.reached(human))


def execute(world: World, human: str, human_plan: Sequence[Operator],
            robot_plan: Sequence[Operator | None], robot_start: int = 0) -> Execution:
    """Run both plans from the world's initial state (``World.reset``); the record.

    The robot's action i (0-based) runs at world step ``robot_start + i + 1``; the run
    lasts until both plans are done. Operators may be of any task of the world's domain:
    they are submitted by schema and arguments.
    """
    robot = world.robot
    if robot is None:
        raise ValueError('the world has no robot')
    world.reset()
    recorder = Recorder(world, robot)
    for t in range(1, max(len(human_plan), robot_start + len(robot_plan)) + 1):
        actions: dict[str, tuple[str, tuple[str, ...]]] = {}
        if t <= len(human_plan):
            actions[human] = (human_plan[t - 1].schema, human_plan[t - 1].args)
        i = t - robot_start - 1
        robot_op = robot_plan[i] if 0 <= i < len(robot_plan) else None
        if robot_op is not None:
            actions[robot] = (robot_op.schema, robot_op.args)
        recorder.add(world.step(actions))
    return recorder.execution(human)


def _found_gone(world: World, out: ActionOutcome, seen: int) -> bool:
    """Whether an unmet precondition of ``out`` is a resource fluent that held before."""
    for literal in out.unmet:
        i = world.task.index.get(literal.fact)
        if (literal.positive and i is not None and seen >> i & 1
                and world.resources.influenced(literal.fact) is not None):
            return True
    return False
