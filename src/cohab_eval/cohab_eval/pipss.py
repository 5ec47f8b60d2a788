"""The authors' goal posterior and predicted plans, for the paper protocol (``--posterior pipss``).

The authors' evaluation code (``recsim.py`` in their repository) ranks Ψ with PIPSS, the
plan-graph recognizer of [7] (E-Martín, R-Moreno and Smith, IJCAI 2015; a .NET binary whose
source is not published), normalises the ranking over Ψ, and predicts one plan per goal: the
first plan Fast Downward's A* with LM-cut finds for the goal compiled with θ (pr2plan,
Ramírez and Geffner [12]). This module computes the same with our searches:

- the likelihood of θ given G is σ(βΔ), β = ``BETA`` = 1, Δ = min(0, C(G) − C(G+θ)): what θ
  costs G over its own optimal cost C(G) (A* ignoring θ);
- C(G+θ) is what θ cost (Σ of its actions' costs) plus the cheapest way on to G from a
  *resume state*: s_θ, or s_θ put back at an earlier observed step k (what o_k added and the
  later observations undid is restored, the facts those later observations added in undoing
  it go, every other effect of θ stays: ``resume_states``), and never more than the optimal
  plan embedding θ. In the USAR world this lets the human go on from any place θ took him,
  carrying what he picked up: a goal whose plan turns back along θ pays one step less than
  the exact detour. This is how PIPSS's plan-graph estimate, in which the places θ reached
  stay reached, reads the observations; the cap at 0 keeps a goal from being rewarded for it;
- P(G | θ) ∝ σ(βΔ) P(G), priors uniform (the authors' Ψ), normalised to 1;
- the predicted plan of G is one optimal plan embedding θ, from the human's initial
  state: among the optimal ones (up to ``MAX_TIES``) the smallest by its actions' PDDL text,
  a deterministic stand-in for Fast Downward's tie-breaking; an unreachable G or G+θ has no
  plan and posterior 0.

How it differs from the exact posterior of ``cohab_recognition`` (Ramírez and Geffner,
section 2.2.2): that Δ is C(G−θ) − C(G+θ), the optimal cost of *avoiding* θ against
embedding it, which rewards a goal for which θ is necessary (Δ > 0) and separates the goals
θ is consistent with; here every such goal ties at σ(0) = 1/2, only the detour θ forces
counts, and a detour that turns back along θ costs one step less. The costs come from A*
(h_max) on the ground task, not from PIPSS's cost and interaction propagation, which is not
re-implemented here (how [7] folds the observations into it is not specified closely enough
to reproduce its numbers); these rules reproduce the authors' rankings on the instances
measured (docs/evaluation.md: the agreement with their per-instance results).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

from cohab_core.errors import EvaluationError
from cohab_core.human import Hypothesis
from cohab_core.relaxed import INF
from cohab_core.search import DEFAULT_LIMITS, HmaxCache, ObservationMode, SearchLimits, astar
from cohab_core.task import Goal, GroundTask, Operator, State, goal_name
from cohab_core.transition import run_plan
from cohab_recognition.prediction import GoalPrediction, WeightedPlan

BETA = 1.0
"""β of the likelihood: the authors' ranking is PIPSS's σ(Δ), normalised."""
MAX_TIES = 32
"""Optimal plans of a goal compared for the tie-break."""


@dataclass(frozen=True)
class PipssGoal:
    """One goal of Ψ: C(G), C(G+θ), the posterior and the predicted plan (from s_0)."""

    goal: Goal
    cost: float
    cost_with: float
    posterior: float
    plan: tuple[Operator, ...]

    @property
    def name(self) -> str:
        """Canonical text of the goal."""
        return goal_name(self.goal)

    @property
    def delta(self) -> float:
        """Δ = min(0, C(G) − C(G+θ)) (−inf when G or G+θ is unreachable)."""
        if INF in (self.cost, self.cost_with):
            return -INF
        return min(0.0, self.cost - self.cost_with)


def sigmoid(x: float) -> float:
    """1 / (1 + e^(−x)) without overflow (0 at −inf)."""
    if x >= 0:
        return 1.0 / (1.0 + math.exp(-x))
    if x == -INF:
        return 0.0
    e = math.exp(x)
    return e / (1.0 + e)


def resume_states(task: GroundTask, observed: Sequence[Operator]) -> list[State]:
    """s_θ resumed at each earlier observed step k: what o_k added, later undone, restored.

    The facts o_k added that are false in s_θ come back, and so do not the facts that the
    later observations added in undoing them (transitively: a move away from where o_k
    led, then the moves after it); every other effect of θ stays (a medkit picked up later
    is still held). Empty if θ does not apply in order.
    """
    run = run_plan(observed, task.init)
    if not run.ok:
        return []
    final = run.final
    out = []
    for k, op in enumerate(observed[:-1]):
        undone = op.add_mask & ~final
        if not undone:
            continue
        chain = undone
        for later in observed[k + 1:]:
            if later.del_mask & chain:
                chain |= later.add_mask
        state = (final & ~(chain & ~undone)) | undone
        if state not in out:
            out.append(state)
    return out


def _searched(task: GroundTask, goal: Goal, observed: Sequence[Operator], mode: ObservationMode,
              limits: SearchLimits, cache: HmaxCache, plans: int = 1,
              start: State | None = None):
    found = astar(task, goal, observed, mode, init=start, limits=limits, max_plans=plans,
                  cache=cache)
    if not found.complete:
        raise EvaluationError(f'pipss: the search for {goal_name(goal)} hit its limits '
                              f'({limits.max_nodes} nodes, {limits.max_seconds:g} s)')
    return found


def pipss_posterior(task: GroundTask, hypotheses: Sequence[Hypothesis],
                    observed: Sequence[Operator], limits: SearchLimits = DEFAULT_LIMITS,
                    ) -> tuple[PipssGoal, ...]:
    """Each goal of Ψ with its costs, posterior and plan, in the order of Ψ."""
    if not hypotheses:
        raise EvaluationError('pipss: empty hypothesis goal set Ψ')
    cache = HmaxCache(task)
    resumes = resume_states(task, observed)
    spent = math.fsum(op.cost for op in observed)
    rows = []
    for h in hypotheses:
        alone = _searched(task, h.goal, (), ObservationMode.ANY, limits, cache)
        embedded = _searched(task, h.goal, observed, ObservationMode.EMBED, limits, cache,
                             MAX_TIES)
        plan = min(embedded.plans, key=lambda p: [op.label for op in p], default=())
        resumed = min((spent + _searched(task, h.goal, (), ObservationMode.ANY, limits, cache,
                                         start=state).cost for state in resumes),
                      default=INF)
        rows.append((h, alone.cost, min(embedded.cost, resumed), tuple(plan)))
    found = [PipssGoal(h.goal, c, w, 0.0, plan) for h, c, w, plan in rows]
    joint = [sigmoid(BETA * g.delta) * h.prior for h, g in zip(hypotheses, found, strict=True)]
    total = math.fsum(joint)
    if total <= 0.0:
        raise EvaluationError('pipss: no goal of Ψ has a plan that embeds the observations')
    return tuple(replace(g, posterior=j / total) for g, j in zip(found, joint, strict=True))


def pipss_predictions(task: GroundTask, goals: Sequence[PipssGoal]) -> list[GoalPrediction]:
    """One predicted plan per goal of positive posterior, from s_0, weighted by it."""
    return [GoalPrediction(g.goal, g.posterior,
                           (WeightedPlan(g.plan, task.init, g.posterior),) if g.posterior > 0
                           else ()) for g in goals]


def rank_of(goals: Sequence[PipssGoal], name: str) -> int | None:
    """1-based rank of the goal named ``name`` (ties counted optimistically)."""
    goal = next((g for g in goals if g.name == name), None)
    if goal is None:
        return None
    return 1 + sum(1 for g in goals if g.posterior > goal.posterior)
