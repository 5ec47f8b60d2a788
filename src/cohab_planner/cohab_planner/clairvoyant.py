"""The clairvoyant robot: the best plan there was, given what the humans actually did.

After an episode the humans' actions are known (``cohab_sim.actual``: their demands and the
resource fluents they made true, as 0/1 zero-conflict profiles from the robot's first step).
The clairvoyant robot plans once, from the robot's initial state, against those profiles:

1. the cheapest plan that causes no actual conflict: cost Σ C_a only (k1 = 1, k2 = k3 = 0),
   holding λ forbidden wherever a human demands it, a demand only on a fluent that holds
   (ε = 0.5 on 0/1 profiles), within the behaviour's horizon T (or the first longer one that
   has a plan, up to ``max_horizon``);
2. among the plans of that cost, the one that reaches the goal earliest: the smallest
   horizon T' <= T with a plan of that cost (found by bisection, which assumes that a plan
   of T' steps padded with NOOPs is a plan of T' + 1 steps: the robot's goal leaves it
   holding nothing a human later needs).

Regret of an episode (``regret``): the robot's goal step minus the clairvoyant's
(``regret_steps``) and its executed cost minus the clairvoyant's (``regret_cost``); an
episode whose robot missed its goal has none (a miss).
"""

from __future__ import annotations

from dataclasses import dataclass

from cohab_core.plan import PlanResult
from cohab_core.profile import ProfileSet
from cohab_core.scenario import ResourceSpec
from cohab_core.task import GroundTask

from .problem import MAX_HORIZON, PlanningProblem, Weights
from .solve import Planner

CLAIRVOYANT_WEIGHTS = Weights(k1=1.0, k2=0.0, k3=0.0, epsilon=0.5)
"""Cost only; conflicts are hard constraints (zero-conflict profiles), demands need G^f = 1."""


@dataclass(frozen=True)
class Clairvoyant:
    """The clairvoyant robot's plan: its cost and the plan step its goal first holds at."""

    result: PlanResult
    horizon: int
    """The horizon it was found within (the behaviour's T, or longer when T had no plan)."""

    @property
    def cost(self) -> float:
        """Σ C_a of its actions."""
        return self.result.cost

    @property
    def goal_step(self) -> int:
        """Plan steps until its goal first holds (its last non-NOOP action; 0: at once)."""
        return max((t for t, op in enumerate(self.result.steps, start=1) if op is not None),
                   default=0)


@dataclass(frozen=True, slots=True)
class Regret:
    """How far an episode's robot was from the clairvoyant one (None: it missed its goal)."""

    steps: int | None
    cost: float | None


def clairvoyant(task: GroundTask, resources: ResourceSpec, robot: str, profiles: ProfileSet,
                horizon: int, *, max_horizon: int = MAX_HORIZON, planner: Planner | None = None,
                time_limit: float = 30.0) -> Clairvoyant | None:
    """The clairvoyant plan from ``task``'s initial state (module docstring); None if none.

    ``profiles`` start at the robot's first step (``cohab_sim.actual.actual_profiles``) and
    must cover ``max_horizon`` + 1 steps or keep their last values beyond.
    """
    planner = planner or Planner()

    def solve(T: int) -> PlanResult:
        problem = PlanningProblem(task, T, profiles, resources, robot, CLAIRVOYANT_WEIGHTS,
                                  'custom')
        return planner.solve(problem, time_limit=time_limit, workers=1)

    T = max(1, horizon)
    best = solve(T)
    while not best.solved and T < max_horizon:  # the first longer horizon with a plan
        T += 1
        best = solve(T)
    if not best.solved:
        return None
    low, high, found = 0, T, best
    while high - low > 1:  # a plan of the best cost exists within `high`, none within `low`
        mid = (low + high) // 2
        result = solve(mid)
        if result.solved and result.cost <= best.cost + 1e-9:
            high, found = mid, result
        else:
            low = mid
    return Clairvoyant(found, high)


def regret(goal_step: int | None, cost: float, best: Clairvoyant | None) -> Regret:
    """``goal_step`` (plan steps from the same start as the clairvoyant's) and cost vs it."""
    if goal_step is None or best is None:
        return Regret(None, None)
    return Regret(goal_step - best.goal_step, cost - best.cost)
