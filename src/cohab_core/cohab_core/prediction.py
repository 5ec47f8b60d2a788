"""A human's predicted plan as the nodes exchange it (section 2.3).

Recognition predicts each plausible goal's plans as ground operators
(``cohab_recognition.prediction``); what it publishes, and what the scene and the tools read
back from a PredictedPlans message, is this: the plan's actions by name on the shared clock.
"""

from __future__ import annotations

from dataclasses import dataclass

from .plan import Step
from .task import Goal


@dataclass(frozen=True, slots=True)
class PredictedPlan:
    """One predicted plan of ``agent`` for ``goal``.

    ``posterior``: P(G | O) of the goal; ``weight``: the plan's likelihood l(π); ``steps``:
    its first actions, step i (1-based) executed at clock step ``origin_step + i``;
    ``length``: the whole plan's number of actions (>= len(steps) when they were capped).
    """

    agent: str
    goal: Goal
    posterior: float
    weight: float
    steps: tuple[Step, ...]
    length: int
    origin_step: int = 0
