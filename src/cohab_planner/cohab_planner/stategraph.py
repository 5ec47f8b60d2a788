"""The compact encoding (issue 4, section 4): CP-SAT over the time-expanded state graph.

Nodes are the robot's *composite* states at steps t = 0..T, edges the transitions of one
step; one boolean per edge, one edge per step, flow conservation at every node. The
semantics are those of ``problem.py`` (and of section 2.4's IP), with the bookkeeping the
IP's constraints need folded into the state:

* ``y`` restricted to the *relevant* facts: those a non-ξ precondition (4) or the goal (3)
  reads, plus, when (5a) is tracked for λ, λ's ξ fluents. Other facts (e.g. "triage done
  in room5") never influence applicability, cost or the goal, so dropping them is exact.
* ``g`` one bit per resource, set by Ω^+_λ and cleared by Ω^-_λ: (10) as a state equation,
  exact, no product to linearise. Edges into a state holding λ at a zero-conflict step
  do not exist (the hard constraint).
* ``L`` a lock bit for λ makes (9) part of the state; ``D`` demand bits for λ's ξ fluents
  make (5a) a goal condition (negotiation).

L and D are added lazily (counterexample-guided): λ starts untracked, its (9) is then a
side constraint ``Σ lock edges <= 1`` in CP-SAT, and (5a) is checked on the plan; a
violated λ is tracked and the problem solved again. A relaxation whose optimum is feasible
is optimal, so the result is exact; the tracked set is remembered per task.

Edge costs are the IP's objective terms, scaled by ``SCALE`` and rounded per term:
``k1 C_a - k3 Σ_{f ∈ demands(a)} G^f(t-1)`` for the action plus ``Σ_λ g_{λ,t} c_λ(t)`` for
the state entered, with ``c_λ = k2 G^λ``; when negotiating, H = G(1 - n) enters linearly,
so n_{λ,t} = 1 exactly where g_{λ,t} = 1 and k4 < k2, and ``c_λ = min(k2, k4) G^λ``
(16, 17 folded into the edge cost). (11) removes edges: an action runs at t only if each
demand has ``G^f(t-1) >= ε``. The tie-break towards acting early is lexicographic: every
cost is multiplied by ``M = T(T+1)/2 + 1`` and an action at step t adds t.

Reduction before CP-SAT: nodes are kept only if reachable from the initial state by t and
able to reach the goal by T; then a forward and a backward pass over the (acyclic) graph
give, for every edge, the best plan through it, and edges whose best plan costs more than
the optimum are dropped (reduced-cost fixing: for a shortest-path flow the LP bound equals
the optimum, so no optimal plan uses them). CP-SAT then proves optimality over the edges
that remain, with the side constraints. ``prune=False`` keeps every reachable edge.
The graph's transitions are cached per task across solves: a profile update changes only
the edge costs and which edges (11) and zero-conflict steps allow.
"""

from __future__ import annotations

import time
import weakref
from dataclasses import dataclass, field

import numpy as np
from ortools.sat.python import cp_model

from .negotiation import asked_steps, requests
from .problem import SCALE, PlanningProblem, tiebreak_weight
from .result import PlanResult

ENCODING = 'stategraph'
_CACHE_SIZE = 32
SMALL_MODEL = 2_000
"""Models with at most this many edge variables are solved with one CP-SAT worker."""
MAX_STATES = 200_000
"""Default bound on the composite states one solve may explore."""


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


@dataclass
class _Graph:
    """Composite-state transitions of one task, one (L, D) tracking choice; memoised."""

    start: int
    goal_pos: int
    goal_neg: int
    d_shift: int
    d_mask: int
    g_shift: int
    g_all: int
    lams: tuple[str, ...]
    ops: list[tuple[int, int, int, int, int]]
    """Per operator: (pre, neg, clear, set, number of demands), as composite bit sets."""
    demands: list[tuple[int, ...]]
    locks: list[int]
    """Per operator: g bits (by λ position) it sets."""
    succ: dict[int, tuple[tuple[int, tuple[int, ...]], ...]] = field(default_factory=dict)
    spaces: dict[tuple[int, bytes], _Space] = field(default_factory=dict)

    def successors(self, s: int) -> tuple[tuple[int, tuple[int, ...]], ...]:
        """Successor states of s with the operators leading there (NOOP excluded)."""
        out = self.succ.get(s)
        if out is not None:
            return out
        groups: dict[int, list[int]] = {}
        for k, (pre, neg, clr, st, dem) in enumerate(self.ops):
            if s & pre != pre or s & neg:
                continue
            s2 = (s & ~clr) | st
            if s2 == s and not dem:
                continue  # never better than NOOP: same state, cost >= 0, later tie
            groups.setdefault(s2, []).append(k)
        out = tuple((s2, tuple(ks)) for s2, ks in groups.items())
        self.succ[s] = out
        return out

    def is_goal(self, s: int) -> bool:
        """(3), and (5a) for the tracked demand bits."""
        return (s & self.goal_pos == self.goal_pos and not s & self.goal_neg
                and not (s >> self.d_shift) & self.d_mask & ~s)


_GRAPHS: dict[tuple, tuple[weakref.ref, _Graph]] = {}
_TRACKED: dict[tuple, tuple[frozenset[str], frozenset[str]]] = {}


def _task_key(problem: PlanningProblem) -> tuple:
    return (id(problem.task), problem.robot, problem.resources, problem.weights.negotiate)


def _graph(problem: PlanningProblem, locks: frozenset[str], demands: frozenset[str]) -> _Graph:
    """The cached transition structure for this task and tracking choice."""
    key = (*_task_key(problem), locks, demands)
    hit = _GRAPHS.get(key)
    if hit is not None and hit[0]() is problem.task:
        return hit[1]
    graph = _build_graph(problem, locks, demands)
    if len(_GRAPHS) >= _CACHE_SIZE:
        _GRAPHS.pop(next(iter(_GRAPHS)))
    _GRAPHS[key] = (weakref.ref(problem.task), graph)
    return graph


def _build_graph(problem: PlanningProblem, locks: frozenset[str],
                 demands: frozenset[str]) -> _Graph:
    task = problem.task
    n = len(task.facts)
    lams = tuple(sorted(problem.usage_atom))
    g_shift, l_shift, d_shift = n, n + len(lams), n + 2 * len(lams)
    xi = problem.xi_mask
    tracked_xi = 0  # ξ fluents whose (5a) is tracked: their y bits and D bits
    if problem.weights.negotiate:
        for i, lam in problem.xi.items():
            if lam in demands:
                tracked_xi |= 1 << i
    masks = task.goal_masks()
    goal_pos, goal_neg = masks if masks is not None else (0, 0)
    keep = goal_pos | goal_neg | tracked_xi
    for op in task.operators:
        keep |= (op.pre_mask & ~xi) | op.neg_mask
    ops, dem, lock_bits = [], [], []
    for k, op in enumerate(task.operators):
        gl = sum(1 << j for j, lam in enumerate(lams) if k in problem.lock[lam])
        gf = sum(1 << j for j, lam in enumerate(lams) if k in problem.free[lam])
        lbits = sum(1 << j for j, lam in enumerate(lams) if gl >> j & 1 and lam in locks)
        demanded = tuple(sorted(problem.demands(k)))
        dbits = sum(1 << i for i in demanded) & tracked_xi
        clear = (op.del_mask & keep) | (gf << g_shift)
        set_ = ((op.add_mask & keep) | (gl << g_shift) | (lbits << l_shift)
                | (dbits << d_shift))
        ops.append((op.pre_mask & ~xi, op.neg_mask | (lbits << l_shift), clear, set_,
                    len(demanded)))
        dem.append(demanded)
        lock_bits.append(gl)
    g0 = sum(1 << j for j, lam in enumerate(lams) if task.init >> problem.usage_atom[lam] & 1)
    start = (task.init & ~xi & keep) | (g0 << g_shift)
    return _Graph(start, goal_pos, goal_neg, d_shift, tracked_xi, g_shift, (1 << len(lams)) - 1,
                  lams, ops, dem, lock_bits)


BIG = 1 << 61
"""Cost of an edge that does not exist (no int64 overflow when two are added)."""
FINITE = 1 << 60
"""Sums at or above this are "no plan": real plan costs stay far below (|cost| < 2^50)."""


@dataclass
class _Space:
    """States reachable from the start when each edge may be used at some step, as arrays.

    Edges are (src, dst, op) with op = -1 for NOOP; parallel operators are parallel edges.
    """

    states: list[int]
    index: dict[int, int]
    src: np.ndarray
    dst: np.ndarray
    op: np.ndarray
    gmat: np.ndarray
    """gmat[s, j]: state s holds the j-th resource."""
    goal: np.ndarray
    by_dst: tuple[np.ndarray, np.ndarray]
    by_src: tuple[np.ndarray, np.ndarray]


def _space(graph: _Graph, usable: np.ndarray, horizon: int, max_states: int) -> _Space | None:
    """Explore the states reachable within T steps with usable operators (cached).

    Returns None when more than ``max_states`` states are reachable.
    """
    key = (horizon, usable.tobytes())
    hit = graph.spaces.get(key)
    if hit is not None:
        return hit
    ok = usable.tolist()
    states, index = [graph.start], {graph.start: 0}
    src, dst, ops = [], [], []
    frontier_end, depth, i = 1, 0, 0
    while i < len(states):
        if i == frontier_end:  # next BFS layer
            depth += 1
            frontier_end = len(states)
        s = states[i]
        src.append(i)
        dst.append(i)
        ops.append(-1)
        if depth < horizon:
            for s2, ks in graph.successors(s):
                usable_ks = [k for k in ks if ok[k]]
                if not usable_ks:
                    continue
                j = index.get(s2)
                if j is None:
                    j = index[s2] = len(states)
                    states.append(s2)
                    if len(states) > max_states:
                        return None
                for k in usable_ks:
                    src.append(i)
                    dst.append(j)
                    ops.append(k)
        i += 1
    src_a, dst_a = np.array(src, dtype=np.int64), np.array(dst, dtype=np.int64)
    gmat = np.array([[s >> (graph.g_shift + j) & 1 for j in range(len(graph.lams))]
                     for s in states], dtype=np.int64).reshape(len(states), len(graph.lams))
    goal = np.array([graph.is_goal(s) for s in states], dtype=bool)
    space = _Space(states, index, src_a, dst_a, np.array(ops, dtype=np.int64), gmat, goal,
                   _grouping(dst_a), _grouping(src_a))
    if len(graph.spaces) >= _CACHE_SIZE:
        graph.spaces.pop(next(iter(graph.spaces)))
    graph.spaces[key] = space
    return space


def _grouping(keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A stable sort of edges by a node key and where each node's run starts."""
    perm = np.argsort(keys, kind='stable')
    starts = np.flatnonzero(np.r_[True, keys[perm][1:] != keys[perm][:-1]])
    return perm, starts


@dataclass
class _Costs:
    """Profile-dependent data of one solve, scaled: the edge costs per step."""

    space: _Space
    cost: np.ndarray
    """cost[t-1, e]: scaled cost of edge e at step t (BIG where (11) or a zero-conflict
    step forbids it)."""
    start_ok: bool


def _scaled(factor: float, values: np.ndarray) -> np.ndarray:
    """round(factor x v) per value, as Python's round (half to even) computes it."""
    return np.rint(factor * values).astype(np.int64)


def _op_costs(problem: PlanningProblem, graph: _Graph) -> np.ndarray:
    """(K+1) x T: ``M (k1 C_a - k3 Σ_f G^f(t-1)) + t``, BIG where (11) forbids; NOOP last."""
    w, n_steps = problem.weights, problem.horizon
    n_ops = len(problem.operators)
    tie_m = tiebreak_weight(n_steps)
    opc = np.zeros((n_ops + 1, n_steps), dtype=np.int64)  # row K is NOOP (op = -1)
    opc[:n_ops] = np.array([round(SCALE * w.k1 * op.cost) for op in problem.operators],
                       dtype=np.int64)[:, None]
    xi = sorted(problem.xi)
    if xi:
        col = {i: c for c, i in enumerate(xi)}
        fl = np.array([problem.fluent[i][:n_steps] for i in xi])  # G^f(t-1), t = 1..T
        reward = _scaled(SCALE * w.k3, fl).reshape(len(xi), n_steps)
        dem = np.zeros((n_ops, len(xi)), dtype=np.int64)
        for k, demanded in enumerate(graph.demands):
            for i in demanded:
                dem[k, col[i]] = 1
        opc[:n_ops] -= dem @ reward
        blocked = dem @ (fl < w.epsilon).astype(np.int64) > 0  # (11)
        opc[:n_ops][blocked] = BIG
    ties = np.arange(1, n_steps + 1)[None, :]
    opc[:n_ops] = np.where(opc[:n_ops] < BIG, opc[:n_ops] * tie_m + ties, BIG)
    return opc


def _usable(opc: np.ndarray) -> np.ndarray:
    """Per operator: whether (11) allows it at some step (``opc`` from ``_op_costs``)."""
    return (opc[:-1] < BIG).any(axis=1)


def _costs(problem: PlanningProblem, graph: _Graph, max_states: int) -> _Costs | None:
    """Edge costs ``M (k1 C_a - k3 Σ G^f(t-1) + Σ_λ g_λ c_λ(t)) + t [a != NOOP]``.

    None when more than ``max_states`` composite states are reachable.
    """
    w, n_steps = problem.weights, problem.horizon
    n_ops = len(problem.operators)
    tie_m = tiebreak_weight(n_steps)
    rate = w.k4 if w.asking_pays else w.k2
    opc = _op_costs(problem, graph)
    space = _space(graph, _usable(opc), n_steps, max_states)
    if space is None:
        return None
    hold = _scaled(SCALE * rate, np.array([problem.usage[lam][1:] for lam in graph.lams],
                                          dtype=float)).reshape(len(graph.lams), n_steps)
    forb = np.array([[t in problem.forbidden[lam] for t in range(n_steps + 1)]
                     for lam in graph.lams], dtype=np.int64).reshape(len(graph.lams), n_steps + 1)
    state_hold = space.gmat @ hold * tie_m  # S x T
    state_forb = (space.gmat @ forb) > 0  # S x (T + 1)
    op_rows = np.where(space.op < 0, n_ops, space.op)
    cost = opc[op_rows].T + state_hold[space.dst].T  # T x E
    cost[(cost >= BIG) | state_forb[space.dst][:, 1:].T] = BIG
    return _Costs(space, cost, not state_forb[0, 0])


@dataclass
class _Layers:
    """Forward (cost from the start) and backward (cost to the goal) DP, T+1 x S."""

    f: np.ndarray
    b: np.ndarray
    opt: int | None


def _dp(costs: _Costs, n_steps: int) -> _Layers:
    """Forward DP from the start, backward DP from the goal states at T."""
    sp, cost_tab = costs.space, costs.cost
    n_states = len(sp.states)
    f = np.full((n_steps + 1, n_states), BIG, dtype=np.int64)
    b = np.full((n_steps + 1, n_states), BIG, dtype=np.int64)
    if costs.start_ok:
        f[0, 0] = 0
    perm_d, starts_d = sp.by_dst
    perm_s, starts_s = sp.by_src
    for t in range(1, n_steps + 1):
        cand = f[t - 1][sp.src] + cost_tab[t - 1]
        cand[cand >= FINITE] = BIG  # costs can be negative (demand rewards): re-saturate
        f[t] = np.minimum.reduceat(cand[perm_d], starts_d)
    b[n_steps][sp.goal] = 0
    b[n_steps][f[n_steps] >= FINITE] = BIG
    for t in range(n_steps, 0, -1):
        cand = cost_tab[t - 1] + b[t][sp.dst]
        cand[cand >= FINITE] = BIG
        b[t - 1] = np.minimum.reduceat(cand[perm_s], starts_s)
    opt = int(b[0, 0]) if f[0, 0] == 0 and b[0, 0] < FINITE else None
    return _Layers(f, b, opt)


def _kept(costs: _Costs, layers: _Layers, prune: bool) -> np.ndarray:
    """T x E mask of edges on some optimal plan (prune) or on some plan at all."""
    sp, cost_tab, f, b = costs.space, costs.cost, layers.f, layers.b
    through = f[:-1][:, sp.src] + cost_tab + b[1:][:, sp.dst]
    if prune:
        return through == layers.opt
    return (f[:-1][:, sp.src] < FINITE) & (cost_tab < FINITE) & (b[1:][:, sp.dst] < FINITE)


def _simulate(problem: PlanningProblem, plan: list[int | None]) -> tuple[set[str], set[str]]:
    """Resources whose (9) or (5a) the plan violates, in the real semantics."""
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


def _plan_indices(problem: PlanningProblem, hint: PlanResult | None) -> list[int | None] | None:
    if hint is None or not hint.solved or len(hint.steps) != problem.horizon:
        return None
    index = {op: k for k, op in enumerate(problem.operators)}
    out: list[int | None] = []
    for op in hint.steps:
        if op is not None and op not in index:
            return None
        out.append(None if op is None else index[op])
    return out


def _cpsat(problem: PlanningProblem, graph: _Graph, costs: _Costs, kept: np.ndarray,
           locks_tracked: frozenset[str], time_limit: float, workers: int,
           hint: list[int | None] | None) -> tuple[str, list[int | None], int]:
    """Solve the flow model over the kept edges; returns (status, plan, #variables)."""
    n_steps = problem.horizon
    sp = costs.space
    steps, edges = np.nonzero(kept)
    src = sp.src[edges].tolist()
    dst = sp.dst[edges].tolist()
    ops = sp.op[edges].tolist()
    cost = costs.cost[steps, edges].tolist()
    steps = (steps + 1).tolist()
    hint_path: set[tuple[int, int, int, int]] = set()
    if hint is not None:
        s = graph.start
        for t, k in enumerate(hint, start=1):
            if k is None:
                s2 = s
            else:
                pre, neg, clr, st, _ = graph.ops[k]
                if s & pre != pre or s & neg:
                    break
                s2 = (s & ~clr) | st
            if s2 not in sp.index:
                break
            hint_path.add((t, sp.index[s], sp.index[s2], -1 if k is None else k))
            s = s2
    model = cp_model.CpModel()
    xs = [model.new_bool_var('') for _ in steps]
    per_step: list[list] = [[] for _ in range(n_steps + 1)]
    out_of: dict[tuple[int, int], list] = {}
    into: dict[tuple[int, int], list] = {}
    untracked = [j for j, lam in enumerate(graph.lams) if lam not in locks_tracked]
    lock_edges: dict[int, list] = {}
    for x, t, i, j, k in zip(xs, steps, src, dst, ops, strict=True):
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
    solver = cp_model.CpSolver()
    solver.parameters.max_time_in_seconds = max(0.01, time_limit)
    # One worker for small models: a second thread costs more than it saves there.
    solver.parameters.num_workers = max(1, workers if len(xs) > SMALL_MODEL else 1)
    status = solver.status_name(solver.solve(model))
    plan: list[int | None] = [None] * n_steps
    if status in ('OPTIMAL', 'FEASIBLE'):
        for x, t, k in zip(xs, steps, ops, strict=True):
            if solver.boolean_value(x):
                plan[t - 1] = None if k < 0 else k
    return status, plan, len(xs)


def _dp_plan(costs: _Costs, kept: np.ndarray, n_steps: int) -> list[int | None]:
    """One optimal plan, read off the kept (optimal) edges."""
    sp = costs.space
    s, plan = 0, []
    for t in range(n_steps):
        e = int(np.flatnonzero(kept[t] & (sp.src == s))[0])
        s = int(sp.dst[e])
        plan.append(None if sp.op[e] < 0 else int(sp.op[e]))
    return plan


def _infeasible_reason(problem: PlanningProblem, graph: _Graph, costs: _Costs) -> str:
    n_steps = problem.horizon
    if not costs.start_ok:
        return 'the robot holds a resource a zero-conflict profile uses at step 0'
    layer = {graph.start}
    for _ in range(n_steps):
        layer |= {s2 for s in layer for s2, _ in graph.successors(s)}
    if not any(graph.is_goal(s) for s in layer):
        return f'the goal is not reachable within T = {n_steps} steps'
    return (f'the goal is not reachable within T = {n_steps} steps under the profiles (demanded '
            f'fluents below epsilon (11), zero-conflict steps, or (5a)/(9))')


def solve_stategraph(problem: PlanningProblem, time_limit: float = 10.0, workers: int = 2,
                     hint: PlanResult | None = None, *, prune: bool = True,
                     max_states: int = MAX_STATES,
                     sizes: list[ModelSize] | None = None) -> PlanResult:
    """Solve ``problem`` with the state-graph CP-SAT encoding (see the module docstring).

    ``sizes``, if given, receives one ModelSize; ``prune=False`` skips reduced-cost fixing.
    More than ``max_states`` reachable composite states give status UNKNOWN with a reason
    (use the factored encoding then).
    """
    t0 = time.perf_counter()
    n_steps = problem.horizon
    key = _task_key(problem)
    locks, demands = _TRACKED.get(key, (frozenset(), frozenset()))
    hint_plan = _plan_indices(problem, hint)
    common = {'horizon': n_steps, 'behaviour': problem.behaviour, 'encoding': ENCODING}
    if problem.task.goal_masks() is None:
        return PlanResult('INFEASIBLE', seconds=time.perf_counter() - t0,
                          reason='the goal contradicts a static fact of the task', **common)
    rounds = 0
    while True:
        rounds += 1
        graph = _graph(problem, locks, demands)
        costs = _costs(problem, graph, max_states)
        if costs is None:
            return PlanResult('UNKNOWN', seconds=time.perf_counter() - t0,
                              reason=f'more than {max_states} composite states; the state-'
                                     f'graph encoding does not apply', **common)
        layers = _dp(costs, n_steps)
        reached = int(((layers.f < FINITE).any(axis=0)).sum())
        if layers.opt is None:
            _record(sizes, reached, 0, 0, rounds)
            return PlanResult('INFEASIBLE', seconds=time.perf_counter() - t0,
                              reason=_infeasible_reason(problem, graph, costs), **common)
        kept = _kept(costs, layers, prune)
        if prune:
            bad_l, bad_d = _simulate(problem, _dp_plan(costs, kept, n_steps))
            bad_l -= locks
            if bad_l or bad_d - demands:
                locks, demands = locks | bad_l, demands | bad_d
                continue
        n_edges = int(_kept(costs, layers, False).sum()) if sizes is not None else 0
        remaining = time_limit - (time.perf_counter() - t0)
        status, plan, count = _cpsat(problem, graph, costs, kept, locks, remaining, workers,
                                     hint_plan)
        if status not in ('OPTIMAL', 'FEASIBLE'):
            _record(sizes, reached, n_edges, count, rounds)
            return PlanResult(status, seconds=time.perf_counter() - t0,
                              reason=f'CP-SAT returned {status} within {time_limit} s',
                              **common)
        _, bad_d = _simulate(problem, plan)
        bad_d -= demands
        if bad_d:  # (5a) is exact only for tracked λ: track and solve again
            demands |= bad_d
            continue
        break
    if len(_TRACKED) >= _CACHE_SIZE:
        _TRACKED.pop(next(iter(_TRACKED)))
    _TRACKED[key] = (locks, demands)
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


def reachable_state_count(problem: PlanningProblem, limit: int) -> int | None:
    """Composite states reachable within T under the profiles; None if more than ``limit``.

    The breadth-first exploration stops as soon as ``limit`` is exceeded, so a large task
    costs little; otherwise the explored space is cached for the solve that follows.
    """
    locks, demands = _TRACKED.get(_task_key(problem), (frozenset(), frozenset()))
    graph = _graph(problem, locks, demands)
    space = _space(graph, _usable(_op_costs(problem, graph)), problem.horizon, limit)
    if space is None or len(space.states) > limit:
        return None
    return len(space.states)
