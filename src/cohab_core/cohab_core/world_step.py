"""One applied world step as core values (section 4.2): outcomes, holders, conflicts, faults.

What the true world (``cohab_sim.world``) records of each step, what a WorldStep message
carries (``cohab_ros.convert.world``) and what the evaluation counts: each agent's
``ActionOutcome``, the holder of each resource after the step, the actual conflicts
(``Conflict``: two or more agents demanding one resource at one step, F of section 4.2) and
the faults that fired.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .errors import SimulationError
from .execution import action_text
from .task import Literal
from .transition import NOOP

SOMEONE = 'someone'
"""Default taker of a fault: someone outside the world."""


@dataclass(frozen=True, slots=True)
class Fault:
    """A scheduled take of ``resource`` by ``by``: at the start of ``step``, or at random.

    ``step`` >= 1: the take happens at the start of that step, before the agents act.
    ``step`` == 0: at the start of every step the take happens with ``probability``
    (a draw from the world's seeded RNG), once.
    """

    resource: str
    by: str = SOMEONE
    step: int = 0
    probability: float = 1.0

    def __str__(self) -> str:
        when = f'at {self.step}' if self.step else f'with probability {self.probability:g}'
        return f'take {self.resource} by {self.by} {when}'


@dataclass(frozen=True, slots=True)
class FaultEvent:
    """A fault that fired at a step: applied, or not (and why)."""

    fault: Fault
    applied: bool
    reason: str = ''


@dataclass(frozen=True, slots=True)
class ActionOutcome:
    """What the world did with one agent's action at one step."""

    agent: str
    action: str
    args: tuple[str, ...] = ()
    succeeded: bool = True
    unmet: tuple[Literal, ...] = ()
    reason: str = ''

    @property
    def noop(self) -> bool:
        """Whether the agent did NOOP."""
        return self.action == NOOP

    @property
    def label(self) -> str:
        """PDDL form of the action (``noop`` for NOOP)."""
        return action_text(self.action, self.args)

    @property
    def submitted(self) -> tuple[str, tuple[str, ...]] | None:
        """The action as ``World.step`` takes it (None for NOOP)."""
        return None if self.noop else (self.action, self.args)


@dataclass(frozen=True, slots=True)
class Conflict:
    """An actual conflict: two or more agents demand one resource at one step."""

    step: int
    resource: str
    agents: tuple[str, ...]


@dataclass(frozen=True)
class StepRecord:
    """One applied step: every agent's outcome, demands, holders after it, conflicts, faults."""

    step: int
    outcomes: tuple[ActionOutcome, ...]
    holders: dict[str, str]
    conflicts: tuple[Conflict, ...] = ()
    demands: dict[str, tuple[str, ...]] = field(default_factory=dict)
    faults: tuple[FaultEvent, ...] = ()

    def outcome(self, agent: str) -> ActionOutcome:
        """The outcome of one agent's action."""
        for out in self.outcomes:
            if out.agent == agent:
                return out
        raise SimulationError(f'step {self.step}: no outcome for agent {agent!r}')

    @property
    def actions(self) -> dict[str, tuple[str, tuple[str, ...]] | None]:
        """The actions as submitted, per agent (what ``World.step`` took)."""
        return {o.agent: o.submitted for o in self.outcomes}
