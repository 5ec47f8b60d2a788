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
changes only the edge costs and which edges (11) and zero-conflict steps allow. Operators
are indexed by one precondition fact each (the rarest), so a state's successors are found
among the operators whose index fact it holds. Every builder checks the solve's
:class:`~cohab_planner.deadline.Deadline` between units of work.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import numpy as np
from cohab_core.cache import IdentityCache
from cohab_core.task import indices

from .deadline import Deadline
from .problem import SCALE, PlanningProblem, tiebreak_weight

CACHE_SIZE = 32
"""Entries a GraphCache (and each graph's explored spaces) keeps, oldest dropped first."""
MAX_STATES = 200_000
"""Default bound on the composite states one solve may explore."""
MAX_EDGE_STEPS = 12_000_000
"""Bound on (edge, step) pairs, T x |E|: the DP's cost tables are T x |E| 64-bit integers."""
CHECK_EVERY = 256
"""States explored (or operators compiled) between two deadline checks."""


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
    by_fact: dict[int, tuple[int, ...]] = field(default_factory=dict)
    """Fact bit -> the operators indexed by it (each operator under one of its preconditions)."""
    unindexed: tuple[int, ...] = ()
    """Operators without a positive precondition (tried in every state)."""
    index_mask: int = 0
    succ: dict[int, tuple[tuple[int, tuple[int, ...]], ...]] = field(default_factory=dict)
    spaces: dict[tuple, Space] = field(default_factory=dict)
    op_costs: tuple[PlanningProblem, np.ndarray] | None = field(default=None, repr=False)
    """The last problem's operator cost table (``_op_costs``)."""
    _demand_table: tuple[np.ndarray, np.ndarray, list[int]] | None = field(default=None,
                                                                          repr=False)

    def demand_table(self) -> tuple[np.ndarray, np.ndarray, list[int]]:
        """(operator, column) per demand and the demanded facts by column (memoised)."""
        if self._demand_table is None:
            pairs = [(k, i) for k, demanded in enumerate(self.demands) for i in demanded]
            facts = sorted({i for _, i in pairs})
            col = {i: c for c, i in enumerate(facts)}
            self._demand_table = (np.array([k for k, _ in pairs], dtype=np.int64),
                                  np.array([col[i] for _, i in pairs], dtype=np.int64), facts)
        return self._demand_table

    def successors(self, s: int) -> tuple[tuple[int, tuple[int, ...]], ...]:
        """Successor states of s with the operators leading there (NOOP excluded)."""
        out = self.succ.get(s)
        if out is not None:
            return out
        candidates = list(self.unindexed)
        for i in indices(s & self.index_mask):
            candidates += self.by_fact[i]
        groups: dict[int, list[int]] = {}
        for k in sorted(candidates):
            pre, neg, clr, st, dem = self.ops[k]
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
        self._graphs: IdentityCache[Graph] = IdentityCache(CACHE_SIZE)
        self._tracked: IdentityCache[Tracking] = IdentityCache(CACHE_SIZE)

    def __len__(self) -> int:
        """The number of graphs kept."""
        return len(self._graphs)

    def graph(self, problem: PlanningProblem, tracking: Tracking,
              deadline: Deadline | None = None) -> Graph:
        """The transition structure for this task and tracking choice, built once."""
        return self._graphs.get_or_make(
            problem.task, lambda: _build_graph(problem, *tracking, deadline or Deadline()),
            (*_task_key(problem), *tracking))

    def cached_graph(self, problem: PlanningProblem, tracking: Tracking) -> Graph | None:
        """The graph for this task and tracking choice if it was built, else None."""
        return self._graphs.get(problem.task, (*_task_key(problem), *tracking))

    def tracked(self, problem: PlanningProblem) -> Tracking:
        """What the last solve of this task had to track (nothing at first)."""
        found = self._tracked.get(problem.task, _task_key(problem))
        return (frozenset(), frozenset()) if found is None else found

    def remember(self, problem: PlanningProblem, tracking: Tracking) -> None:
        """Start the next solve of this task with ``tracking``."""
        self._tracked.put(problem.task, tracking, _task_key(problem))

    def forget(self, problem: PlanningProblem) -> None:
        """Start the next solve of this task with nothing tracked."""
        self._tracked.pop(problem.task, _task_key(problem))


def _task_key(problem: PlanningProblem) -> tuple:
    """What besides the task object tells a graph apart."""
    return (problem.robot, problem.resources, problem.weights.negotiate)


def _bounded_put(cache: dict, key: object, value: object) -> None:
    """Insert into a cache of at most CACHE_SIZE entries, dropping the oldest."""
    if key not in cache and len(cache) >= CACHE_SIZE:
        cache.pop(next(iter(cache)))
    cache[key] = value


def _build_graph(problem: PlanningProblem, locks: frozenset[str],
                 demands: frozenset[str], deadline: Deadline) -> Graph:
    """The composite bit sets: the relevant facts packed into bits 0..n-1, then g, L, D."""
    task = problem.task
    lams = tuple(sorted(problem.usage_atom))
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
    position = {i: p for p, i in enumerate(indices(keep))}

    def pack(mask: int) -> int:
        """A fact bit set restricted to the relevant facts, in their packed positions."""
        out = 0
        for i in indices(mask & keep):
            out |= 1 << position[i]
        return out

    n = len(position)
    g_shift, l_shift, d_shift = n, n + len(lams), n + 2 * len(lams)
    locking = {k: j for j, lam in enumerate(lams) for k in problem.lock[lam]}
    freeing = {k: j for j, lam in enumerate(lams) for k in problem.free[lam]}
    ops, dem, lock_bits = [], [], []
    for k, op in enumerate(task.operators):
        if k % CHECK_EVERY == 0:
            deadline.check('operators', k)
        gl = sum(1 << j for j, lam in enumerate(lams) if k in problem.lock[lam]) \
            if k in locking else 0
        gf = sum(1 << j for j, lam in enumerate(lams) if k in problem.free[lam]) \
            if k in freeing else 0
        lbits = sum(1 << j for j, lam in enumerate(lams) if gl >> j & 1 and lam in locks)
        demanded = tuple(sorted(problem.demands(k)))
        dbits = pack(sum(1 << i for i in demanded) & tracked_xi)
        clear = pack(op.del_mask) | (gf << g_shift)
        set_ = pack(op.add_mask) | (gl << g_shift) | (lbits << l_shift) | (dbits << d_shift)
        ops.append((pack(op.pre_mask & ~xi), pack(op.neg_mask) | (lbits << l_shift), clear,
                    set_, len(demanded)))
        dem.append(demanded)
        lock_bits.append(gl)
    g0 = sum(1 << j for j, lam in enumerate(lams) if task.init >> problem.usage_atom[lam] & 1)
    start = pack(task.init & ~xi) | (g0 << g_shift)
    by_fact, unindexed = _index(ops)
    return Graph(start, pack(goal_pos), pack(goal_neg), d_shift, pack(tracked_xi), g_shift,
                 (1 << len(lams)) - 1,
                 lams, ops, dem, lock_bits, by_fact, unindexed,
                 sum(1 << i for i in by_fact))


def _index(ops: list[tuple[int, int, int, int, int]]
           ) -> tuple[dict[int, tuple[int, ...]], tuple[int, ...]]:
    """Each operator under its rarest positive precondition fact; those without one apart."""
    pres = [indices(pre) for pre, *_ in ops]
    count = Counter(i for pre in pres for i in pre)
    by_fact: dict[int, list[int]] = {}
    unindexed = []
    for k, pre in enumerate(pres):
        if pre:
            by_fact.setdefault(min(pre, key=lambda i: (count[i], i)), []).append(k)
        else:
            unindexed.append(k)
    return {i: tuple(ks) for i, ks in by_fact.items()}, tuple(unindexed)


BIG = 1 << 61
"""Cost of an edge that does not exist (no int64 overflow when two are added)."""
FINITE = 1 << 60
"""Sums at or above this are "no plan": real plan costs stay far below (|cost| < 2^50)."""


@dataclass
class Space:
    """States reachable from the start when each edge may be used at some step, as arrays.

    Edges are (src, dst, op) with op = -1 for NOOP, in source order (``src`` ascending);
    parallel operators are parallel edges.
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
    layer_edges: tuple[int, ...] = ()
    """Index d: the edges out of states first reached within d steps (a prefix: BFS order)."""
    first_out: list[int] = field(default_factory=list)
    """Index s: the first edge out of state s (every state has its NOOP); index S: |E|."""

    def edges_within(self, depth: int) -> int:
        """How many edges (a prefix) leave the states reachable within ``depth`` steps."""
        return self.layer_edges[depth] if depth < len(self.layer_edges) else len(self.src)


def _space(graph: Graph, usable: np.ndarray, horizon: int, max_states: int,
           deadline: Deadline, max_edges: int | None = None) -> Space | None:
    """Explore the states reachable within T steps with usable operators (cached).

    Returns None when more than ``max_states`` states or ``max_edges`` edges (default:
    MAX_EDGE_STEPS / T) are reachable.
    """
    key = (horizon, usable.tobytes())
    hit = graph.spaces.get(key)
    if hit is not None:
        return hit
    if max_edges is None:
        max_edges = MAX_EDGE_STEPS // horizon
    ok = usable.tolist()
    states, index = [graph.start], {graph.start: 0}
    src, dst, ops = [], [], []
    layer_edges: list[int] = []
    frontier_end, depth, i = 1, 0, 0
    while i < len(states):
        if i == frontier_end:  # next BFS layer
            layer_edges.append(len(src))
            depth += 1
            frontier_end = len(states)
        if i % CHECK_EVERY == 0:
            deadline.check('states', i)
            if len(src) > max_edges:
                return None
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
    deadline.check('states', len(states))
    if len(src) > max_edges:
        return None
    src_a, dst_a = np.array(src, dtype=np.int64), np.array(dst, dtype=np.int64)
    n_lams = len(graph.lams)
    if n_lams <= 62:  # one machine word per state, unpacked by numpy
        held = np.array([s >> graph.g_shift & graph.g_all for s in states], dtype=np.int64)
        gmat = (held[:, None] >> np.arange(n_lams, dtype=np.int64)[None, :]) & 1
    else:
        gmat = np.array([[s >> (graph.g_shift + j) & 1 for j in range(n_lams)]
                         for s in states], dtype=np.int64).reshape(len(states), n_lams)
    goal = np.array([graph.is_goal(s) for s in states], dtype=bool)
    space = Space(states, index, src_a, dst_a, np.array(ops, dtype=np.int64), gmat, goal,
                  _grouping(dst_a), _grouping(src_a), tuple(layer_edges),
                  np.searchsorted(src_a, np.arange(len(states) + 1)).tolist())
    _bounded_put(graph.spaces, key, space)
    return space


def _grouping(keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A stable sort of edges by a node key and where each node's run starts."""
    perm = np.argsort(keys, kind='stable')
    starts = np.flatnonzero(np.r_[True, keys[perm][1:] != keys[perm][:-1]])
    return perm, starts


@dataclass
class Costs:
    """Profile-dependent data of one solve, scaled: what each edge and state costs per step.

    An edge e at step t costs ``op_cost[t-1, e] + state_cost[t-1, dst(e)]``; sums at or
    above FINITE mean "no edge".
    """

    space: Space
    op_cost: np.ndarray
    """T x E: the action's cost (BIG where (11) forbids it)."""
    state_cost: np.ndarray
    """T x S: holding the resources of the state at step t (BIG at a zero-conflict step)."""
    start_ok: bool

    def edge_cost(self, steps: np.ndarray, edges: np.ndarray) -> np.ndarray:
        """Costs of ``edges`` at ``steps`` (row indices t - 1)."""
        return self.op_cost[steps, edges] + self.state_cost[steps, self.space.dst[edges]]


def _scaled(factor: float, values: np.ndarray) -> np.ndarray:
    """round(factor x v) per value, as Python's round (half to even) computes it."""
    return np.rint(factor * values).astype(np.int64)


def _op_costs(problem: PlanningProblem, graph: Graph) -> np.ndarray:
    """(K+1) x T: ``M (k1 C_a + c_y y_a(t) - Σ_f (k3 G^f(t-1) - c_h)) + t``, BIG if (11) forbids.

    NOOP is the last row; c_h is ``Weights.demand_cost``, c_y y_a(t) the placed-fluent cost
    (``PlanningProblem.placed_steps``). The last problem's table is
    kept on the graph (a solve reads it twice).
    """
    memo = graph.op_costs
    if memo is not None and memo[0] is problem:
        return memo[1]
    w, n_steps = problem.weights, problem.horizon
    n_ops = len(problem.operators)
    tie_m = tiebreak_weight(n_steps)
    opc = np.zeros((n_ops + 1, n_steps), dtype=np.int64)  # row K is NOOP (op = -1)
    opc[:n_ops] = np.array([round(SCALE * w.k1 * op.cost) for op in problem.operators],
                           dtype=np.int64)[:, None]
    if w.placed_cost:  # c_y (T - t + 1) per ξ fluent an action adds (Weights.placed_cost)
        added = np.array([problem.placed_steps(k, n_steps) for k in range(n_ops)], dtype=float)
        opc[:n_ops] += _scaled(SCALE * w.placed_cost,
                               added[:, None] * np.arange(n_steps, 0, -1)[None, :])
    rows, cols, facts = graph.demand_table()
    if facts:
        fl = np.array([problem.fluent[i][:n_steps] for i in facts],
                      dtype=float).reshape(len(facts), n_steps)  # G^f(t-1), t = 1..T
        reward = _scaled(SCALE * w.k3, fl) - round(SCALE * w.demand_cost)
        low = fl < w.epsilon
        if len(np.unique(rows)) == len(rows):  # at most one demand per operator
            opc[rows] -= reward[cols]
            opc[rows] = np.where(low[cols], BIG, opc[rows])  # (11)
        else:
            np.subtract.at(opc, rows, reward[cols])
            blocked = np.zeros((n_ops + 1, n_steps), dtype=bool)
            np.logical_or.at(blocked, rows, low[cols])  # (11)
            opc[blocked] = BIG
    ties = np.arange(1, n_steps + 1)[None, :]
    opc[:n_ops] = np.where(opc[:n_ops] < BIG, opc[:n_ops] * tie_m + ties, BIG)
    graph.op_costs = (problem, opc)
    return opc


def _usable(opc: np.ndarray) -> np.ndarray:
    """Per operator: whether (11) allows it at some step (``opc`` from ``_op_costs``)."""
    return (opc[:-1] < BIG).any(axis=1)


def edge_costs(problem: PlanningProblem, graph: Graph, max_states: int,
               deadline: Deadline | None = None, max_edges: int | None = None) -> Costs | None:
    """Edge costs ``M (k1 C_a - k3 Σ G^f(t-1) + Σ_λ g_λ c_λ(t)) + t [a != NOOP]``.

    None when more than ``max_states`` composite states or ``max_edges`` edges are
    reachable (see ``_space``). Costs at or above FINITE mean "no edge".
    """
    deadline = deadline or Deadline()
    w, n_steps = problem.weights, problem.horizon
    n_ops = len(problem.operators)
    tie_m = tiebreak_weight(n_steps)
    rate = w.k4 if w.asking_pays else w.k2
    opc = _op_costs(problem, graph)
    space = _space(graph, _usable(opc), n_steps, max_states, deadline, max_edges)
    if space is None:
        return None
    deadline.check('edge costs')
    n_lams = len(graph.lams)
    hold = _scaled(SCALE * rate, np.array([problem.usage[lam][1:] for lam in graph.lams],
                                          dtype=float)).reshape(n_lams, n_steps)
    forb = np.array([[t in problem.forbidden[lam] for t in range(n_steps + 1)]
                     for lam in graph.lams], dtype=float).reshape(n_lams, n_steps + 1)
    gmat = space.gmat.astype(float)
    # T x S: what holding costs in each state (exact in float64: |values| < 2^53)
    state_cost = (hold.T.astype(float) @ gmat.T).astype(np.int64) * tie_m
    state_forb = (forb.T @ gmat.T) > 0  # (T + 1) x S
    state_cost[state_forb[1:]] = BIG
    op_rows = np.where(space.op < 0, n_ops, space.op)
    op_cost = np.ascontiguousarray(opc.T)[:, op_rows]  # T x E
    deadline.check('edge costs', op_cost.size)
    return Costs(space, op_cost, state_cost, not state_forb[0, 0])


@dataclass
class Layers:
    """Forward (cost from the start) and backward (cost to the goal) DP, T+1 x S."""

    f: np.ndarray
    b: np.ndarray
    opt: int | None


def _saturate(row: np.ndarray) -> None:
    """Values at or above FINITE become BIG ("no plan"), so sums never drift below FINITE."""
    row[row >= FINITE] = BIG


def dp_layers(costs: Costs, n_steps: int, deadline: Deadline | None = None) -> Layers:
    """Forward DP from the start, backward DP from the goal states at T.

    A state's cost at step t is added once per state, after the minimum over its edges
    (costs can be negative, demand rewards: every layer is re-saturated).
    """
    deadline = deadline or Deadline()
    sp, op_cost, state_cost = costs.space, costs.op_cost, costs.state_cost
    n_states = len(sp.states)
    f = np.full((n_steps + 1, n_states), BIG, dtype=np.int64)
    b = np.full((n_steps + 1, n_states), BIG, dtype=np.int64)
    if costs.start_ok:
        f[0, 0] = 0
    for t in range(1, n_steps + 1):
        deadline.check('dynamic programming')
        n = sp.edges_within(t - 1)  # no other state is reached by step t - 1
        cand = f[t - 1][sp.src[:n]]
        cand += op_cost[t - 1, :n]
        row = f[t]
        np.minimum.at(row, sp.dst[:n], cand)
        np.minimum(row, BIG, out=row)
        row += state_cost[t - 1]
        _saturate(row)
    b[n_steps][sp.goal] = 0
    b[n_steps][f[n_steps] >= FINITE] = BIG
    for t in range(n_steps, 0, -1):
        deadline.check('dynamic programming')
        after = b[t] + state_cost[t - 1]
        _saturate(after)
        n = sp.edges_within(t - 1)  # b of states not reachable by step t - 1 is not read
        cand = after[sp.dst[:n]]
        cand += op_cost[t - 1, :n]
        row = b[t - 1]
        np.minimum.at(row, sp.src[:n], cand)
        _saturate(row)
    opt = int(b[0, 0]) if f[0, 0] == 0 and b[0, 0] < FINITE else None
    return Layers(f, b, opt)


def _out_edges(space: Space, states: list[int]) -> np.ndarray:
    """The edges out of ``states``, in edge order (edges are in source order)."""
    first = space.first_out
    if len(states) == 1:
        return np.arange(first[states[0]], first[states[0] + 1])
    if not states:
        return np.zeros(0, dtype=np.int64)
    return np.concatenate([np.arange(first[s], first[s + 1]) for s in states])


def kept_edges(costs: Costs, layers: Layers, prune: bool) -> np.ndarray:
    """T x E mask of edges on some optimal plan (prune) or on some plan at all.

    With ``prune`` only the edges out of states on an optimal path are examined.
    """
    sp, f, b = costs.space, layers.f, layers.b
    n_steps = len(f) - 1
    if not prune:
        return ((f[:-1][:, sp.src] < FINITE) & (costs.op_cost < FINITE)
                & ((costs.state_cost + b[1:])[:, sp.dst] < FINITE))
    kept = np.zeros((n_steps, len(sp.src)), dtype=bool)
    if layers.opt is None:
        return kept
    on_path = (f + b) == layers.opt
    for t in range(1, n_steps + 1):
        edges = _out_edges(sp, np.flatnonzero(on_path[t - 1]).tolist())
        through = (f[t - 1][sp.src[edges]] + costs.op_cost[t - 1][edges]
                   + costs.state_cost[t - 1][sp.dst[edges]] + b[t][sp.dst[edges]])
        kept[t - 1, edges[through == layers.opt]] = True
    return kept


def dp_plan(costs: Costs, kept: np.ndarray, n_steps: int) -> list[int | None]:
    """One optimal plan, read off the kept (optimal) edges: the first one out of each state."""
    sp, first = costs.space, costs.space.first_out
    s, plan = 0, []
    for t in range(n_steps):
        e = int(first[s] + np.flatnonzero(kept[t, first[s]:first[s + 1]])[0])
        s = int(sp.dst[e])
        plan.append(None if sp.op[e] < 0 else int(sp.op[e]))
    return plan


def infeasible_reason(problem: PlanningProblem, graph: Graph, costs: Costs,
                      deadline: Deadline | None = None) -> str:
    """Why no plan exists when the DP finds none, in words.

    Whether the goal is reachable at all, profiles aside, is decided by a breadth-first
    search over every operator, bounded by the deadline and by four times the states
    explored under the profiles; past either bound the reason does not say.
    """
    deadline = deadline or Deadline()
    n_steps = problem.horizon
    if not costs.start_ok:
        return 'the robot holds a resource a zero-conflict profile uses at step 0'
    limit = problem.weights.usage_limit
    held = f', usage >= usage_limit {limit:g}' if limit else ''
    under = (f'the goal is not reachable within T = {n_steps} steps under the profiles '
             f'(demanded fluents below epsilon {problem.weights.epsilon:g} (11){held}, '
             'zero-conflict steps, or (5a)/(9))')
    cap = max(10_000, 4 * len(costs.space.states))
    seen, frontier = {graph.start}, [graph.start]
    for _ in range(n_steps):
        nxt = []
        for n, s in enumerate(frontier):
            if n % CHECK_EVERY == 0:
                deadline.check('infeasibility reason')
            for s2, _ in graph.successors(s):
                if s2 not in seen:
                    seen.add(s2)
                    nxt.append(s2)
            if len(seen) > cap:
                return under.replace('steps under', 'steps, at least not under')
        frontier = nxt
    if not any(graph.is_goal(s) for s in seen):
        return f'the goal is not reachable within T = {n_steps} steps'
    return under


def reachable_state_count(problem: PlanningProblem, limit: int,
                          cache: GraphCache | None = None) -> int | None:
    """Composite states reachable within T under the profiles; None if more than ``limit``.

    The breadth-first exploration stops as soon as ``limit`` is exceeded, so a large task
    costs little; otherwise the explored space stays in ``cache`` for the solve that follows.
    """
    cache = GraphCache() if cache is None else cache
    graph = cache.graph(problem, cache.tracked(problem))
    space = _space(graph, _usable(_op_costs(problem, graph)), problem.horizon, limit,
                   Deadline())
    if space is None or len(space.states) > limit:
        return None
    return len(space.states)


def is_explored(problem: PlanningProblem, cache: GraphCache) -> bool:
    """Whether the space a solve of ``problem`` would explore is in ``cache`` already."""
    graph = cache.cached_graph(problem, cache.tracked(problem))
    if graph is None:
        return False
    return (problem.horizon, _usable(_op_costs(problem, graph)).tobytes()) in graph.spaces


def explore(problem: PlanningProblem, cache: GraphCache, max_states: int, max_edges: int,
            deadline: Deadline) -> int | None:
    """|E| of the space a solve would explore (the cached tracking); None above the bounds.

    The exploration stops as soon as a bound is passed; a space within them stays in
    ``cache`` for the solve that follows.
    """
    graph = cache.graph(problem, cache.tracked(problem), deadline)
    space = _space(graph, _usable(_op_costs(problem, graph)), problem.horizon, max_states,
                   deadline, max_edges)
    if space is None or len(space.states) > max_states or len(space.src) > max_edges:
        return None
    return len(space.src)
