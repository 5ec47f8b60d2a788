"""The time-expanded state graph of the robot's task, and its exact DP pruning (section 2.4).

Nodes are the robot's *composite* states at steps t = 0..T, edges the transitions of one
step (NOOP included). The semantics are those of ``problem.py`` (and of section 2.4's IP),
with the bookkeeping the IP's constraints need folded into the state:

* ``y`` restricted to the *relevant* facts: those a non-ξ precondition (4) or the goal (3)
  reads, plus, when (5a) is tracked for λ, λ's ξ fluents. Other facts (e.g. "triage done
  in room5") never influence applicability, cost or the goal, so dropping them is exact.
* ``g`` one bit per resource, set by Ω^+_λ and cleared by Ω^-_λ: (10) as a state equation,
  exact, no product to linearise. Edges into a state holding λ at a zero-conflict step
  do not exist (the hard constraint).
* ``L`` a lock bit for a *tracked* λ makes (9) part of the state; ``D`` demand bits for a
  tracked λ's ξ fluents make (5a) a goal condition (negotiation). Which λ are tracked is
  the caller's choice (see :mod:`cohab_planner.stategraph`).

Edge costs are the IP's objective terms, scaled by ``SCALE`` and rounded per term:
``k1 C_a - Σ_{f ∈ demands(a)} (k3 G^f(t-1) - c_h)`` for the action plus ``Σ_λ g_{λ,t} c_λ(t)`` for
the state entered, with ``c_λ = k2 G^λ``; when negotiating, H = G(1 - n) enters linearly,
so n_{λ,t} = 1 exactly where g_{λ,t} = 1 and k4 < k2, and ``c_λ = min(k2, k4) G^λ``
(16, 17 folded into the edge cost). (11) removes edges: an action runs at t only if each
demand has ``G^f(t-1) >= ε``. The tie-break towards acting early is lexicographic: every
cost is multiplied by ``M = T(T+1)/2 + 1`` and an action at step t adds t.

Pruning: nodes are kept only if reachable from the initial state by t and able to reach
the goal by T; a forward and a backward pass over the (acyclic) graph give, for every
edge, the best plan through it, and edges whose best plan costs more than the optimum
are dropped (reduced-cost fixing: for a shortest-path flow the LP bound equals the
optimum, so no optimal plan uses them).

A :class:`GraphCache` keeps the transitions per task across solves: a profile update
changes only the edge costs and which edges (11) and zero-conflict steps allow.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field

import numpy as np

from .problem import SCALE, PlanningProblem, tiebreak_weight

CACHE_SIZE = 32
"""Entries a GraphCache (and each graph's explored spaces) keeps, oldest dropped first."""
MAX_STATES = 200_000
"""Default bound on the composite states one solve may explore."""


@dataclass
class Graph:
    """Composite-state transitions of one task and one (L, D) tracking choice; memoised."""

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
    spaces: dict[tuple[int, bytes], Space] = field(default_factory=dict)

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


Tracking = tuple[frozenset[str], frozenset[str]]
"""The resources whose lock (9) and whose demands (5a) the state tracks."""


class GraphCache:
    """The state graphs of the tasks a planner has seen, and their tracked resources.

    Keyed by the task object (its identity, checked through a weak reference), the robot,
    the resources and whether the weights negotiate; at most ``CACHE_SIZE`` of each.
    """

    def __init__(self) -> None:
        self._graphs: dict[tuple, tuple[weakref.ref, Graph]] = {}
        self._tracked: dict[tuple, Tracking] = {}

    def __len__(self) -> int:
        """The number of graphs kept."""
        return len(self._graphs)

    def graph(self, problem: PlanningProblem, tracking: Tracking) -> Graph:
        """The transition structure for this task and tracking choice, built once."""
        key = (*_task_key(problem), *tracking)
        hit = self._graphs.get(key)
        if hit is not None and hit[0]() is problem.task:
            return hit[1]
        graph = _build_graph(problem, *tracking)
        _bounded_put(self._graphs, key, (weakref.ref(problem.task), graph))
        return graph

    def tracked(self, problem: PlanningProblem) -> Tracking:
        """What the last solve of this task had to track (nothing at first)."""
        return self._tracked.get(_task_key(problem), (frozenset(), frozenset()))

    def remember(self, problem: PlanningProblem, tracking: Tracking) -> None:
        """Start the next solve of this task with ``tracking``."""
        _bounded_put(self._tracked, _task_key(problem), tracking)


def _task_key(problem: PlanningProblem) -> tuple:
    return (id(problem.task), problem.robot, problem.resources, problem.weights.negotiate)


def _bounded_put(cache: dict, key: object, value: object) -> None:
    """Insert into a cache of at most CACHE_SIZE entries, dropping the oldest."""
    if key not in cache and len(cache) >= CACHE_SIZE:
        cache.pop(next(iter(cache)))
    cache[key] = value


def _build_graph(problem: PlanningProblem, locks: frozenset[str],
                 demands: frozenset[str]) -> Graph:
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
    return Graph(start, goal_pos, goal_neg, d_shift, tracked_xi, g_shift, (1 << len(lams)) - 1,
                  lams, ops, dem, lock_bits)


BIG = 1 << 61
"""Cost of an edge that does not exist (no int64 overflow when two are added)."""
FINITE = 1 << 60
"""Sums at or above this are "no plan": real plan costs stay far below (|cost| < 2^50)."""


@dataclass
class Space:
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


def _space(graph: Graph, usable: np.ndarray, horizon: int, max_states: int) -> Space | None:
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
    space = Space(states, index, src_a, dst_a, np.array(ops, dtype=np.int64), gmat, goal,
                   _grouping(dst_a), _grouping(src_a))
    _bounded_put(graph.spaces, key, space)
    return space


def _grouping(keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A stable sort of edges by a node key and where each node's run starts."""
    perm = np.argsort(keys, kind='stable')
    starts = np.flatnonzero(np.r_[True, keys[perm][1:] != keys[perm][:-1]])
    return perm, starts


@dataclass
class Costs:
    """Profile-dependent data of one solve, scaled: the edge costs per step."""

    space: Space
    cost: np.ndarray
    """cost[t-1, e]: scaled cost of edge e at step t (BIG where (11) or a zero-conflict
    step forbids it)."""
    start_ok: bool


def _scaled(factor: float, values: np.ndarray) -> np.ndarray:
    """round(factor x v) per value, as Python's round (half to even) computes it."""
    return np.rint(factor * values).astype(np.int64)


def _op_costs(problem: PlanningProblem, graph: Graph) -> np.ndarray:
    """(K+1) x T: ``M (k1 C_a - Σ_f (k3 G^f(t-1) - c_h)) + t``, BIG where (11) forbids.

    NOOP is the last row; c_h is ``Weights.demand_cost``.
    """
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
        reward = (_scaled(SCALE * w.k3, fl).reshape(len(xi), n_steps)
                  - round(SCALE * w.demand_cost))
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


def edge_costs(problem: PlanningProblem, graph: Graph, max_states: int) -> Costs | None:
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
    return Costs(space, cost, not state_forb[0, 0])


@dataclass
class Layers:
    """Forward (cost from the start) and backward (cost to the goal) DP, T+1 x S."""

    f: np.ndarray
    b: np.ndarray
    opt: int | None


def dp_layers(costs: Costs, n_steps: int) -> Layers:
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
    return Layers(f, b, opt)


def kept_edges(costs: Costs, layers: Layers, prune: bool) -> np.ndarray:
    """T x E mask of edges on some optimal plan (prune) or on some plan at all."""
    sp, cost_tab, f, b = costs.space, costs.cost, layers.f, layers.b
    through = f[:-1][:, sp.src] + cost_tab + b[1:][:, sp.dst]
    if prune:
        return through == layers.opt
    return (f[:-1][:, sp.src] < FINITE) & (cost_tab < FINITE) & (b[1:][:, sp.dst] < FINITE)


def dp_plan(costs: Costs, kept: np.ndarray, n_steps: int) -> list[int | None]:
    """One optimal plan, read off the kept (optimal) edges."""
    sp = costs.space
    s, plan = 0, []
    for t in range(n_steps):
        e = int(np.flatnonzero(kept[t] & (sp.src == s))[0])
        s = int(sp.dst[e])
        plan.append(None if sp.op[e] < 0 else int(sp.op[e]))
    return plan


def infeasible_reason(problem: PlanningProblem, graph: Graph, costs: Costs) -> str:
    """Why no plan exists when the DP finds none, in words."""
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


def reachable_state_count(problem: PlanningProblem, limit: int,
                          cache: GraphCache | None = None) -> int | None:
    """Composite states reachable within T under the profiles; None if more than ``limit``.

    The breadth-first exploration stops as soon as ``limit`` is exceeded, so a large task
    costs little; otherwise the explored space stays in ``cache`` for the solve that follows.
    """
    cache = GraphCache() if cache is None else cache
    graph = cache.graph(problem, cache.tracked(problem))
    space = _space(graph, _usable(_op_costs(problem, graph)), problem.horizon, limit)
    if space is None or len(space.states) > limit:
        return None
    return len(space.states)
