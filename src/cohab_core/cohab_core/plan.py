"""A solved plan: steps, status, objective terms, and the negotiation requests (section 3).

Core types shared by the planner, which makes them, the node-side conversions, the
executive, the simulated humans and the scene: ``Step`` is one plan step by name (as a
RobotPlan or PredictedPlan carries it), ``NegotiationRequest`` and ``NegotiationAnswer``
the negotiation of section 3.3.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from cohab_core.task import Operator
from cohab_core.transition import NOOP

STATUSES = ('OPTIMAL', 'FEASIBLE', 'INFEASIBLE', 'UNKNOWN', 'MODEL_INVALID')


@dataclass(frozen=True, slots=True)
class Step:
    """One plan step by name: ``index`` (1-based from the plan's origin), schema, arguments.

    ``cost``: the action's cost C (a RobotPlan's; 0 for NOOP and where none is known).
    """

    index: int
    action: str
    args: tuple[str, ...] = ()
    cost: float = 0.0

    @property
    def noop(self) -> bool:
        """Whether the step does nothing."""
        return self.action in ('', NOOP)

    @property
    def label(self) -> str:
        """The action as text, e.g. ``(move robot room1 hall1)``, or ``noop``."""
        return NOOP if self.noop else '(' + ' '.join((self.action, *self.args)) + ')'


@dataclass(frozen=True)
class StepInterval:
    """Inclusive range of plan steps."""

    first: int
    last: int


@dataclass(frozen=True)
class NegotiationRequest:
    """What the robot asks of a human: leave ``resource`` alone during ``intervals``."""

    resource: str
    intervals: tuple[StepInterval, ...]
    agent: str = ''

    @property
    def sentence(self) -> str:
        """E.g. "Can you please not use mk1 from step 7 to 9?" (section 3.3)."""
        spans = [f'at step {i.first}' if i.first == i.last else f'from step {i.first} to {i.last}'
                 for i in self.intervals]
        return f'Can you please not use {self.resource} {" and ".join(spans)}?'

    @property
    def promise(self) -> str:
        """What accepting it promises, e.g. "not use mk1 in step(s) 7 to 9"."""
        spans = ', '.join(f'{i.first}' if i.first == i.last else f'{i.first} to {i.last}'
                          for i in self.intervals)
        return f'not use {self.resource} in step(s) {spans}'

    def covers(self, step: int) -> bool:
        """Whether ``step`` is in one of the intervals (inclusive)."""
        return any(i.first <= step <= i.last for i in self.intervals)


@dataclass(frozen=True, slots=True)
class NegotiationAnswer:
    """A human's answer to a NegotiationRequest."""

    accepted: bool
    reason: str = ''


def intervals(steps: list[int]) -> tuple[StepInterval, ...]:
    """Maximal runs of consecutive steps."""
    out: list[StepInterval] = []
    for t in sorted(set(steps)):
        if out and out[-1].last == t - 1:
            out[-1] = StepInterval(out[-1].first, t)
        else:
            out.append(StepInterval(t, t))
    return tuple(out)


@dataclass(frozen=True)
class PlanResult:
    """The outcome of one solve. ``steps[t-1]`` is the action at step t (None = NOOP)."""

    status: str
    steps: tuple[Operator | None, ...] = ()
    objective: float = float('nan')
    terms: dict[str, float] = field(default_factory=dict)
    seconds: float = 0.0
    horizon: int = 0
    behaviour: str = 'custom'
    encoding: str = ''
    reason: str = ''
    requests: tuple[NegotiationRequest, ...] = ()
    origin: int = 0
    """Profiles' origin step the plan was made at (step t of the plan = origin + t)."""

    @property
    def cost(self) -> float:
        """Σ C_a over the plan's actions."""
        return float(sum(op.cost for op in self.steps if op is not None))

    @property
    def summary(self) -> str:
        """E.g. ``OPTIMAL T=12 compromise cost 9``."""
        return f'{self.status} T={self.horizon} {self.behaviour} cost {self.cost:g}'

    @property
    def solved(self) -> bool:
        """Whether a plan was found."""
        return self.status in ('OPTIMAL', 'FEASIBLE')

    def listing(self) -> list[str]:
        """The paper's listing: ``01 MOVE_ROBOT_ROOM1_HALL1``, NOOP as ``NOOP``."""
        width = max(2, len(str(len(self.steps))))
        return [f'{t:0{width}d} {"NOOP" if op is None else op.listing_name}'
                for t, op in enumerate(self.steps, start=1)]
