"""The robot's execution as core values: where it is on the shared step clock.

Step clock (README, "The step clock"): every agent does one action or NOOP per step; step k
is the execution of the agents' k-th actions, from the world state s_{k-1} to s_k. The
humans' observations, the profiles' origin and the robot's state are all on this clock.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from .task import Fact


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
