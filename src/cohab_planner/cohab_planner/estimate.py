"""How ``auto`` chooses an encoding: each one's predicted solve time, from its model size.

The state graph's work is its DP over T x |E| (edge, step) pairs, plus exploring the
space the first time; the factored model's time to proven optimality grows about as
T^3 sqrt(|A_R| + |F|), the horizon dominating. The constants are fits (least squares on
logarithms for the factored model) of solve times measured on USAR (T = 10..40, 2 and 4
medkits, every behaviour) and on generated buildings (9..29 locations, T = 20..40); see
the README's planner section. On buildings the factored model is slower than its fit
says (past T = 30 it rarely proves optimality within 30 s), so there the prediction errs
in its favour. The state graph is chosen while its predicted time is at most the factored
model's. The comparison needs |E|, which only exploring the reachable composite states
tells: the exploration stops as soon as |E| passes the break-even point ``edge_budget``,
so a task the factored model solves faster costs little to reject; an explored space
stays in the graph cache for the solve that follows, whose later re-plans then pay only
the DP. The same budget bounds the graph a solve grows by tracking locks and demands.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import sqrt

from .deadline import Deadline
from .problem import PlanningProblem
from .timegraph import MAX_EDGE_STEPS, MAX_STATES, GraphCache, explore, is_explored

STATEGRAPH_FIXED_S = 0.01
"""Seconds of a state-graph solve besides the DP (CP-SAT on the kept edges, bookkeeping)."""
STATEGRAPH_S_PER_EDGE_STEP = 4.5e-8
"""Seconds per (edge, step) pair, T x |E|: edge costs, forward and backward DP, kept edges."""
STATEGRAPH_S_PER_NEW_EDGE = 8.0e-6
"""Seconds per edge of a space not explored yet (successors, arrays): a task's first solve."""
FACTORED_FIXED_S = 0.05
"""Seconds of a factored solve besides its size-dependent part (CP-SAT start, presolve)."""
FACTORED_SCALE_S = 9.0e-6
"""Seconds per T^3 sqrt(|A_R| + |F|) of the factored model, building and search."""
FACTORED_NEGOTIATION_FACTOR = 1.2
"""How much slower the factored model proves optimality when negotiating ((5a), n)."""


@dataclass(frozen=True)
class Choice:
    """The encoding ``auto`` uses and why: both predictions and the explored size."""

    encoding: str
    stategraph_s: float
    """Predicted seconds of the state graph (inf: its exploration passed the budget)."""
    factored_s: float
    edges: int | None
    """|E| of the explored space (None: not explored to the end)."""


def factored_seconds(problem: PlanningProblem) -> float:
    """Predicted seconds of the factored encoding."""
    size = problem.horizon ** 3 * sqrt(len(problem.operators) + len(problem.task.facts))
    factor = FACTORED_NEGOTIATION_FACTOR if problem.weights.negotiate else 1.0
    return FACTORED_FIXED_S + FACTORED_SCALE_S * factor * size


def stategraph_seconds(horizon: int, edges: int, explored: bool) -> float:
    """Predicted seconds of the state graph with ``edges`` edges (``explored``: cached)."""
    new = 0.0 if explored else STATEGRAPH_S_PER_NEW_EDGE * edges
    return STATEGRAPH_FIXED_S + new + STATEGRAPH_S_PER_EDGE_STEP * horizon * edges


def edge_budget(problem: PlanningProblem, explored: bool = False) -> int:
    """The largest |E| at which the state graph is predicted no slower than the factored model.

    ``explored``: the space is cached (no exploration to pay for).
    """
    spare = factored_seconds(problem) - STATEGRAPH_FIXED_S
    per_edge = STATEGRAPH_S_PER_EDGE_STEP * problem.horizon
    if not explored:
        per_edge += STATEGRAPH_S_PER_NEW_EDGE
    return max(1, min(int(spare / per_edge), MAX_EDGE_STEPS // problem.horizon))


def choose(problem: PlanningProblem, cache: GraphCache, deadline: Deadline) -> Choice:
    """The encoding predicted fastest for ``problem`` (see the module docstring)."""
    factored = factored_seconds(problem)
    explored = is_explored(problem, cache)
    edges = explore(problem, cache, MAX_STATES, edge_budget(problem, explored), deadline)
    if edges is None and any(cache.tracked(problem)):
        cache.forget(problem)  # a warm start only (stategraph.py): try nothing tracked
        explored = is_explored(problem, cache)
        edges = explore(problem, cache, MAX_STATES, edge_budget(problem, explored), deadline)
    if edges is None:
        return Choice('factored', float('inf'), factored, None)
    return Choice('stategraph', stategraph_seconds(problem.horizon, edges, explored), factored,
                  edges)
