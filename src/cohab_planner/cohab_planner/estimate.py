"""How ``auto`` chooses an encoding: each one's predicted solve time, from its model size.

The state graph's work is its DP over T x |E| (edge, step) pairs, plus exploring the
space the first time; the factored model's grows with its variables, about T x (|A_R| +
|F|) before reduction, and with negotiation. The constants are rough linear fits of solve
times to proven optimality measured by ``bench/planner.py`` (USAR and ``--world
building``; see the README's planner section): the state graph is chosen while its
predicted time is at most the factored model's. The comparison needs |E|, which only
exploring the reachable composite states tells: the exploration stops as soon as |E|
passes the break-even point ``edge_budget``, so a task the factored model solves faster
costs little to reject; an explored space stays in the graph cache for the solve that
follows, whose later re-plans then pay only the DP.
"""

from __future__ import annotations

from dataclasses import dataclass

from .deadline import Deadline
from .problem import PlanningProblem
from .timegraph import MAX_EDGE_STEPS, MAX_STATES, GraphCache, explore, is_explored

STATEGRAPH_FIXED_S = 0.004
"""Seconds of a state-graph solve besides the DP (CP-SAT on the kept edges, bookkeeping)."""
STATEGRAPH_S_PER_EDGE_STEP = 1.5e-7
"""Seconds per (edge, step) pair, T x |E|: edge costs, forward and backward DP, kept edges."""
STATEGRAPH_S_PER_NEW_EDGE = 2.0e-5
"""Seconds per edge of a space not explored yet (successors, arrays): a task's first solve."""
FACTORED_FIXED_S = 0.05
"""Seconds of a factored solve besides its size-dependent part (CP-SAT start, presolve)."""
FACTORED_S_PER_UNIT = 3.0e-5
"""Seconds per step x (operator or fact) of the factored model, building and search."""
FACTORED_NEGOTIATION_FACTOR = 15.0
"""How much slower the factored model proves optimality when negotiating ((5a), n)."""
TRACKED_GROWTH = 2
"""The state graph a solve tracks (lock and demand bits) may grow to this many times the
break-even |E| before ``auto`` turns to the factored model, whose prediction is its time
when it proves optimality, which it often does not outside the corridor world. Measured
(``eval`` on a 52-location building, T = 27, k1/k3 = 0.05, 16 solves): at 1x, 13 went to
the factored model and ended FEASIBLE at the 20 s limit; at 2x, all 16 were OPTIMAL with
the state graph in 0.7-2.3 s. USAR negotiation: T = 20 went from the factored model (1.7 s)
to the state graph (1.4 s); T = 30 and 40 still fall back, 3.7 and 9.4 s (were 3.6, 8.9)."""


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
    size = problem.horizon * (len(problem.operators) + len(problem.task.facts))
    factor = FACTORED_NEGOTIATION_FACTOR if problem.weights.negotiate else 1.0
    return FACTORED_FIXED_S + FACTORED_S_PER_UNIT * factor * size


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


def tracked_budget(problem: PlanningProblem) -> int:
    """The largest |E| a state-graph solve chosen by ``auto`` may explore (``TRACKED_GROWTH``)."""
    return min(TRACKED_GROWTH * edge_budget(problem), MAX_EDGE_STEPS // problem.horizon)


def choose(problem: PlanningProblem, cache: GraphCache, deadline: Deadline) -> Choice:
    """The encoding predicted fastest for ``problem`` (see the module docstring)."""
    factored = factored_seconds(problem)
    explored = is_explored(problem, cache)
    edges = explore(problem, cache, MAX_STATES, edge_budget(problem, explored), deadline)
    if edges is None:
        return Choice('factored', float('inf'), factored, None)
    return Choice('stategraph', stategraph_seconds(problem.horizon, edges, explored), factored,
                  edges)
