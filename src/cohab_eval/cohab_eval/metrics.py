"""The plan-quality metrics of section 4.2, computed as docs/evaluation.md defines them.

For a robot plan π_R (operator indices, None = NOOP) of a planning problem over horizon T:

- C, the plan's cost: Σ_t C_a over its actions (NOOP costs 0);
- U, the expected usage conflict per step the robot holds a resource: the mean of G^λ(t)
  over the pairs (λ, t), t = 1..T, with g_{λ,t} = 1 (constraint (10): λ is locked from its
  pick-up step to the step before its drop-off); undefined (None) if the robot never holds one;
- S, the expected success of the robot's demands: the mean of G^f(t-1) over the demands
  h_{f,t-1} = 1 (constraint (5): a ξ precondition f of the action at step t); None without
  demands;
- F, whether execution met an actual conflict (``cohab_eval.execute``); the tables report
  the percentage of instances where it did.

``paper=True`` computes U and S as the authors' evaluation code does (their
``resource_plan.print_plan``; C is the same): U = Σ g_{λ,t} G^λ(t) / Σ g_{λ,t} over
t = 1..T, and 0 (not undefined) when the robot never holds a resource; S the sum of the
terms h_{f,t-1} G^f(t-1) over the number of those that are positive (a demand whose profile
reads 0 adds nothing to either; (11) keeps them above ε in a solved plan).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from cohab_planner.problem import PlanningProblem


@dataclass(frozen=True, slots=True)
class Expected:
    """C, U and S of one plan (U, S: None where undefined)."""

    C: float
    U: float | None
    S: float | None


def _mean(values: Sequence[float]) -> float | None:
    return math.fsum(values) / len(values) if values else None


def expected(problem: PlanningProblem, plan: Sequence[int | None],
             paper: bool = False) -> Expected:
    """C, U and S of ``plan`` under ``problem``'s profiles (module docstring)."""
    cost = math.fsum(problem.operators[k].cost for k in plan if k is not None)
    held = problem.held(plan)
    usage = [problem.usage[lam][t] for t in range(1, len(plan) + 1) for lam in held[t]]
    demands = [problem.fluent[i][t - 1] for t, k in enumerate(plan, start=1)
               if k is not None for i in sorted(problem.demands(k))]
    if not paper:
        return Expected(cost, _mean(usage), _mean(demands))
    positive = [v for v in demands if v > 0.0]
    return Expected(cost, _mean(usage) or 0.0, _mean(positive))
