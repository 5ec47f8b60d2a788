"""The compact state-graph encoding: CP-SAT over the time-expanded graph of section 2.4.

The graph, its edge costs and the exact DP pruning are in :mod:`cohab_planner.timegraph`;
this module adds the CP-SAT flow model and the loop that decides what the state tracks.
One boolean per kept (edge, step), exactly one per step (8), flow conservation at every
node; the objective is the edge costs' sum. CP-SAT proves optimality over the edges the
DP keeps and breaks ties; ``prune=False`` keeps every edge on some plan.

Lock (L) and demand (D) bits are added lazily (counterexample-guided): λ starts untracked,
its (9) is then a side constraint ``Σ lock edges <= 1`` in CP-SAT, and (5a) is checked on
the plan; a violated λ is tracked and the problem solved again. A relaxation whose
optimum is feasible is optimal, so the result is exact; the tracked set is remembered per
task in the :class:`~cohab_planner.timegraph.GraphCache` passed in. It is only a warm
start: what one configuration needed (a low k1/k3 tracking five locks) can make the graph
of another (a longer horizon that needs fewer) too large, so a remembered set that does
is dropped and the solve starts again from nothing tracked.

The time limit covers building the graph, its costs and the DP as well as CP-SAT: when the
deadline passes first the result is UNKNOWN (reason: where it stopped); when CP-SAT stops
without a plan but the DP's optimal plan already satisfies (9) and (5a), that plan is the
optimum and is returned.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from cohab_core.errors import OutOfTimeError
from cohab_core.plan import PlanResult
from ortools.sat.python import cp_model

from .cpsat import new_solver
from .deadline import Deadline, stopping_at
from .negotiation import asked_steps, requests
from .problem import PlanningProblem
from .timegraph import (
    FINITE,
    MAX_EDGE_STEPS,
    MAX_STATES,
    Costs,
    Graph,
    GraphCache,
    Space,
    dp_layers,
    dp_plan,
    edge_costs,
    infeasible_reason,
    kept_edges,
)

ENCODING = 'stategraph'

TOO_MANY_STATES = 'composite states; the state-graph encoding does not apply'
"""The reason's tail of an UNKNOWN result because the state graph is too large."""
OUT_OF_TIME = 'time limit reached while building the model'
"""The reason's head of an UNKNOWN result whose deadline passed before CP-SAT ran."""


def too_large(result: PlanResult) -> bool:
    """Whether ``result`` is UNKNOWN only because the state graph has too many states."""
    return result.status == 'UNKNOWN' and result.reason.endswith(TOO_MANY_STATES)


SMALL_MODEL = 2_000
"""Models with at most this many edge variables are solved with one CP-SAT worker."""


@dataclass(frozen=True)
class ModelSize:
    """How big the time-expanded graph and the CP-SAT model were."""

    states: int
    """Distinct composite states reached within T."""
    edges: int
    """(transition, step) pairs reachable forward and backward."""
    variables: int
    """Booleans in the CP-SAT model (edges left after reduced-cost fixing)."""
    rounds: int
    """Solves needed until (9) and (5a) held (lazy L / D bits)."""


def _violations(problem: PlanningProblem, plan: list[int | None]) -> tuple[set[str], set[str]]:
    """Resources whose (9) or (5a) the plan violates, in the real semantics.

    The plan is a path of the graph: only its effects are followed, from the initial state
    without ξ (no precondition is tested, unlike ``transition.run_plan``).
    """
    ops = problem.operators
    y = problem.task.init & ~problem.xi_mask
    counts: dict[str, int] = {}
    demanded: set[int] = set()
    for k in plan:
        if k is None:
            continue
        for lam, ks in problem.lock.items():
            if k in ks:
                counts[lam] = counts.get(lam, 0) + 1
        demanded |= problem.demands(k)
        y = ops[k].apply(y)
    bad_locks = {lam for lam, c in counts.items() if c > 1}
    bad_demands = set()
    if problem.weights.negotiate:
        bad_demands = {problem.xi[i] for i in demanded if not y >> i & 1}
    return bad_locks, bad_demands


def _hint_path(graph: Graph, space: Space,
               hint: Sequence[int | None] | None) -> set[tuple[int, int, int, int]]:
    """The (step, src, dst, op) edges of the hinted plan, as far as it stays in the space."""
    path: set[tuple[int, int, int, int]] = set()
    s = graph.start
    for t, k in enumerate(hint or (), start=1):
        if k is None:
            s2 = s
        else:
            pre, neg, clr, st, _ = graph.ops[k]
            if s & pre != pre or s & neg:
                break
            s2 = (s & ~clr) | st
        if s2 not in space.index:
            break
        path.add((t, space.index[s], space.index[s2], -1 if k is None else k))
        s = s2
    return path


def _cpsat(problem: PlanningProblem, graph: Graph, costs: Costs, kept: np.ndarray,
           locks_tracked: frozenset[str], deadline: Deadline, workers: int,
           hint: Sequence[int | None] | None) -> tuple[str, list[int | None], int]:
    """Solve the flow model over the kept edges; returns (status, plan, #variables)."""
    n_steps = problem.horizon
    sp = costs.space
    steps, edges = np.nonzero(kept)
    src = sp.src[edges].tolist()
    dst = sp.dst[edges].tolist()
    ops = sp.op[edges].tolist()
    cost = costs.edge_cost(steps, edges).tolist()
    steps = (steps + 1).tolist()
    hint_path = _hint_path(graph, sp, hint)
    model = cp_model.CpModel()
    xs = [model.new_bool_var('') for _ in steps]
    per_step: list[list] = [[] for _ in range(n_steps + 1)]
    out_of: dict[tuple[int, int], list] = {}
    into: dict[tuple[int, int], list] = {}
    untracked = [j for j, lam in enumerate(graph.lams) if lam not in locks_tracked]
    lock_edges: dict[int, list] = {}
    for n, (x, t, i, j, k) in enumerate(zip(xs, steps, src, dst, ops, strict=True)):
        if n % 4096 == 0:
            deadline.check('flow model', n)
        per_step[t].append(x)
        if t > 1:
            out_of.setdefault((t - 1, i), []).append(x)
        if t < n_steps:
            into.setdefault((t, j), []).append(x)
        if k >= 0:
            gl = graph.locks[k]
            for lj in untracked:
                if gl >> lj & 1:
                    lock_edges.setdefault(lj, []).append(x)
        if (t, i, j, k) in hint_path:
            model.add_hint(x, 1)
    for t in range(1, n_steps + 1):
        model.add_exactly_one(per_step[t])  # (8): one action (or NOOP) per step
    for node, ins in into.items():  # flow conservation
        outs = out_of.get(node, [])
        model.add(cp_model.LinearExpr.sum(ins) == cp_model.LinearExpr.sum(outs))
    for group in lock_edges.values():
        if len(group) > 1:
            model.add_at_most_one(group)  # (9) for untracked λ
    model.minimize(cp_model.LinearExpr.weighted_sum(xs, cost))
    solver = new_solver()
    deadline.check('flow model', len(xs))
    solver.parameters.max_time_in_seconds = deadline.search_limit()
    # One worker for small models: a second thread costs more than it saves there.
    solver.parameters.num_workers = max(1, workers if len(xs) > SMALL_MODEL else 1)
    with stopping_at(deadline, solver):
        status = solver.status_name(solver.solve(model))
    plan: list[int | None] = [None] * n_steps
    if status in ('OPTIMAL', 'FEASIBLE'):
        for x, t, k in zip(xs, steps, ops, strict=True):
            if solver.boolean_value(x):
                plan[t - 1] = None if k < 0 else k
    return status, plan, len(xs)


def solve_stategraph(problem: PlanningProblem, time_limit: float = 10.0, workers: int = 2,
                     hint: Sequence[int | None] | None = None, *, prune: bool = True,
                     max_states: int = MAX_STATES, sizes: list[ModelSize] | None = None,
                     cache: GraphCache | None = None, deadline: Deadline | None = None,
                     max_edges: int | None = None) -> PlanResult:
    """Solve ``problem`` with the state-graph CP-SAT encoding (see the module docstring).

    ``hint`` is a plan (operator indices, None = NOOP) aligned with this problem's steps;
    ``sizes``, if given, receives one ModelSize; ``prune=False`` skips reduced-cost fixing;
    ``cache`` keeps the graphs and the tracked resources for later solves (None: this
    solve's own). More than ``max_states`` reachable composite states or ``max_edges``
    edges give status UNKNOWN with a reason (use the factored encoding then).
    ``deadline`` (default: ``time_limit`` from now) bounds building and search.
    """
    deadline = deadline or Deadline.after(time_limit)
    try:
        return _solve(problem, deadline, workers, hint, prune, max_states, max_edges, sizes,
                      cache)
    except OutOfTimeError as stop:
        return PlanResult('UNKNOWN', seconds=deadline.elapsed(), horizon=problem.horizon,
                          behaviour=problem.behaviour, encoding=ENCODING,
                          reason=f'{OUT_OF_TIME} ({stop.stage}) after '
                                 f'{deadline.elapsed():.3g} s')


def _solve(problem: PlanningProblem, deadline: Deadline, workers: int,
           hint: Sequence[int | None] | None, prune: bool, max_states: int,
           max_edges: int | None, sizes: list[ModelSize] | None,
           cache: GraphCache | None) -> PlanResult:
    t0 = deadline.start
    n_steps = problem.horizon
    cache = GraphCache() if cache is None else cache
    locks, demands = cache.tracked(problem)
    warm = bool(locks or demands)
    common = {'horizon': n_steps, 'behaviour': problem.behaviour, 'encoding': ENCODING}
    if problem.task.goal_masks() is None:
        return PlanResult('INFEASIBLE', seconds=time.perf_counter() - t0,
                          reason='the goal contradicts a static fact of the task', **common)
    rounds = 0
    while True:
        rounds += 1
        graph = cache.graph(problem, (locks, demands), deadline)
        costs = edge_costs(problem, graph, max_states, deadline, max_edges)
        if costs is None and warm:
            warm, locks, demands = False, frozenset(), frozenset()
            continue
        if costs is None:
            return PlanResult('UNKNOWN', seconds=time.perf_counter() - t0,
                              reason=f'more than {max_states} (or more than '
                                     f'{max_edges or MAX_EDGE_STEPS // n_steps} edges) '
                                     f'{TOO_MANY_STATES}', **common)
        layers = dp_layers(costs, n_steps, deadline)
        reached = int(((layers.f < FINITE).any(axis=0)).sum())
        if layers.opt is None:
            _record(sizes, reached, 0, 0, rounds)
            return PlanResult('INFEASIBLE', seconds=time.perf_counter() - t0,
                              reason=infeasible_reason(problem, graph, costs, deadline),
                              **common)
        kept = kept_edges(costs, layers, prune)
        deadline.check('dynamic programming')
        dp_valid: list[int | None] | None = None
        if prune:
            dp = dp_plan(costs, kept, n_steps)
            bad_l, bad_d = _violations(problem, dp)
            if not bad_l and not bad_d - demands:
                dp_valid = dp
            bad_l -= locks
            if bad_l or bad_d - demands:
                locks, demands = locks | bad_l, demands | bad_d
                continue
        n_edges = int(kept_edges(costs, layers, False).sum()) if sizes is not None else 0
        try:
            status, plan, count = _cpsat(problem, graph, costs, kept, locks, deadline, workers,
                                         hint)
        except OutOfTimeError:
            if dp_valid is None:
                raise
            status, plan, count = 'UNKNOWN', [], 0
        if status not in ('OPTIMAL', 'FEASIBLE') and dp_valid is not None:
            status, plan = 'OPTIMAL', dp_valid  # the DP's plan meets (9) and (5a): optimal
        if status not in ('OPTIMAL', 'FEASIBLE'):
            _record(sizes, reached, n_edges, count, rounds)
            return PlanResult(status, seconds=time.perf_counter() - t0,
                              reason=f'CP-SAT returned {status} within '
                                     f'{deadline.at - deadline.start:.3g} s', **common)
        _, bad_d = _violations(problem, plan)
        bad_d -= demands
        if bad_d:  # (5a) is exact only for tracked λ: track and solve again
            demands |= bad_d
            continue
        break
    cache.remember(problem, (locks, demands))
    _record(sizes, reached, n_edges, count, rounds)
    terms = problem.objective(plan)
    ops = problem.operators
    return PlanResult(status, tuple(None if k is None else ops[k] for k in plan),
                      terms['objective'], terms, time.perf_counter() - t0,
                      requests=requests(problem, asked_steps(problem, plan)), **common)


def _record(sizes: list[ModelSize] | None, states: int, edges: int, variables: int,
            rounds: int) -> None:
    if sizes is not None:
        sizes.append(ModelSize(states, edges, variables, rounds))
