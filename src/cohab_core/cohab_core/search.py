"""Cost-optimal planning for the human's tasks: A* with h_max (sections 2.1, 2.2.2).

``astar`` finds C(π*) for a goal (a conjunction of positive and negative literals) from
a state, optionally over the observation-compiled task (G+θ, G−θ: the plan must embed, or
avoid, the observed sequence θ; ``cohab_recognition.compile`` explains the compilation, run
here implicitly with a counter in the node), and can enumerate several optimal plans (the
spread of section 2.2.1). Goal recognition, the simulated human and the evaluation all
plan with it.

Speed comes from three things:

- *backward relevance*: only facts in the goal or in a precondition of an operator that
  can affect them (closing backwards) are kept; the rest are projected away together
  with the operators that touch none of the kept facts (observed operators are always
  kept: they move the counter). In USAR the ``conducted_triage`` atoms of the other
  locations go, which divides the state space by 2^12;
- bit-set states and a successor generator that files each operator under one of its
  positive preconditions, so expanding a node looks only at operators whose filed fact
  holds;
- a per-task cache of h_max fact-cost tables keyed by the state's precondition facts,
  shared by every goal and every search of a recognizer (h_max ignores deletes and
  negative preconditions, so the table depends on nothing else).

h_max is admissible and consistent, so the first goal node popped is optimal; with
θ the heuristic is max(h_max(G), h_max(pre(o_{k+1})) + cost(o_{k+1..n})), also
consistent. Unsolvable tasks end with cost ``math.inf`` when the open list runs dry;
the node and time limits end a search with ``complete=False``, cost ``math.inf`` and
``bound`` the f-value reached, a proven lower bound on the optimal cost (f never
decreases along the pops of a consistent heuristic). ``cohab_recognition.fd`` runs the
same compiled task on Fast Downward instead.

A search is interruptible: ``SearchLimits.stop`` (a ``threading.Event``) set by another
thread ends it at its next check (on entry, then at every expanded node) with
SearchInterruptedError, so a node shutting down does not wait for its search (nothing partial
is returned, so nothing partial is cached).
"""

from __future__ import annotations

import heapq
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import Enum

from .cache import IdentityCache
from .errors import RecognitionError
from .relaxed import INF, RelaxedCosts
from .task import Goal, GroundTask, Operator, State, indices


class ObservationMode(Enum):
    """What a plan must do with θ: nothing, embed it (G+θ), or avoid it (G−θ)."""

    ANY = 0
    EMBED = 1
    AVOID = 2


Observed = tuple[Operator, ...]
"""The operators that explain one observed action: the variants of its name (several when
the domain defines the name several times), none when the task has no such action."""

ObservedLike = Operator | Sequence[Operator] | None
"""What callers may pass for one observation: an operator, its variants, or None for an
action the task does not contain (an observation is never a NOOP: θ is not a plan, whose
None steps are NOOPs, ``transition``)."""


def explained_by(item: ObservedLike) -> Observed:
    """One observation as the tuple of operators that explain it."""
    if item is None:
        return ()
    if isinstance(item, Operator):
        return (item,)
    return tuple(item)


def observed_sets(observed: Sequence[ObservedLike]) -> tuple[Observed, ...]:
    """θ as the operators that explain each observation (``explained_by``)."""
    return tuple(explained_by(o) for o in observed)


MAX_SEARCH_SECONDS = 3600.0
"""The largest time limit one search may be given."""


class SearchInterruptedError(Exception):
    """A search ended because its ``SearchLimits.stop`` was set: the work is abandoned."""

    def __init__(self) -> None:
        super().__init__('search interrupted')


@dataclass(frozen=True, slots=True)
class SearchLimits:
    """Bounds on one search; hitting one ends it with ``complete=False``.

    ``stop``: set (by any thread, for good) to interrupt the searches given these limits
    (SearchInterruptedError). It does not travel to worker processes: ``parallel`` kills them.
    """

    max_nodes: int = 1_000_000
    max_seconds: float = 30.0
    stop: threading.Event | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        if not 1 <= self.max_nodes <= 10**9:
            raise RecognitionError(f'search node limit must be in 1..10^9, got {self.max_nodes}')
        if not 0.01 <= self.max_seconds <= MAX_SEARCH_SECONDS:
            raise RecognitionError('search time limit must be in 0.01..'
                                   f'{MAX_SEARCH_SECONDS:g} s, got {self.max_seconds!r}')


    def check_stop(self) -> None:
        """Raise SearchInterruptedError if ``stop`` is set."""
        if self.stop is not None and self.stop.is_set():
            raise SearchInterruptedError


DEFAULT_LIMITS = SearchLimits()


@dataclass(frozen=True, slots=True)
class SearchResult:
    """Optimal cost (``math.inf``: no plan), up to ``max_plans`` optimal plans, effort.

    ``complete`` False: a limit (or the cost cap: ``capped``) ended the search, ``cost``
    is inf and ``bound`` a proven lower bound on the optimal cost (0 if none); complete
    results have ``bound`` = cost.
    """

    cost: float
    plans: tuple[tuple[Operator, ...], ...]
    expanded: int
    complete: bool = True
    bound: float | None = None
    capped: bool = False
    """True: incomplete because the search proved ``bound`` >= its cost cap (not a limit)."""

    def __post_init__(self) -> None:
        if self.bound is None:
            object.__setattr__(self, 'bound', self.cost if self.complete else 0.0)

    @property
    def solved(self) -> bool:
        """Whether a plan was found."""
        return self.cost < INF


@dataclass(frozen=True, slots=True)
class Query:
    """A search left after the trivial cases: goal masks, mode and θ.

    θ is the operators that explain each observation (``Observed``, none empty).
    """

    pos: int
    neg: int
    mode: ObservationMode
    observed: tuple[Observed, ...]

    @property
    def operators(self) -> tuple[Operator, ...]:
        """Every operator that explains an observation (each once)."""
        return tuple(dict.fromkeys(op for ops in self.observed for op in ops))


def compile_query(task: GroundTask, goal: Goal, observed: Sequence[ObservedLike],
                  mode: ObservationMode) -> Query | SearchResult:
    """The search to run for (G, θ, mode), or its result when none is needed.

    A goal that statics make impossible, and G+θ with an action the task lacks, cost inf;
    so does G−θ with θ empty (every plan embeds the empty sequence); G−θ with an action
    the task lacks is plain G (θ can never be embedded: avoiding it is free).
    """
    masks = task.goal_masks(goal)
    sets = observed_sets(observed) if mode is not ObservationMode.ANY else ()
    if masks is None:
        return SearchResult(INF, (), 0)
    if mode is ObservationMode.AVOID and not sets:
        return SearchResult(INF, (), 0)
    if sets and not all(sets):
        if mode is ObservationMode.EMBED:
            return SearchResult(INF, (), 0)
        sets = ()
    return Query(masks[0], masks[1], mode if sets else ObservationMode.ANY, sets)


class HmaxCache(RelaxedCosts):
    """h_max fact-cost tables of one task, cached by the state's precondition facts."""

    def __init__(self, task: GroundTask, max_entries: int = 200_000) -> None:
        super().__init__(task, 'max', max_entries)

    def literal_cost(self, table: list[float], state: State, fact: int, positive: bool) -> float:
        """h_max cost of one goal literal: reach a fact, or run an operator deleting it."""
        if bool(state >> fact & 1) == positive:
            return 0.0
        if positive:
            return table[fact]
        return self.deleter_cost(table, fact)


def relevant_facts(task: GroundTask, goal_mask: int, keep: Sequence[Operator] = ()) -> int:
    """Backward relevance: goal facts and preconditions of operators that can affect them."""
    relevant = goal_mask
    for op in keep:
        relevant |= op.pre_mask | op.neg_mask
    changed = True
    done: set[int] = set()
    while changed:
        changed = False
        for j, op in enumerate(task.operators):
            if j not in done and (op.add_mask | op.del_mask) & relevant:
                done.add(j)
                new = relevant | op.pre_mask | op.neg_mask
                if new != relevant:
                    relevant = new
                    changed = True
    return relevant


@dataclass
class Space:
    """The projected task a search runs on."""

    mask: int
    ops: list[Operator]
    pre: list[int]
    neg: list[int]
    add: list[int]
    dele: list[int]
    cost: list[int]
    buckets: dict[int, list[int]]
    free: list[int]


SPACES_KEPT = 64
"""Projections kept (the newest): searches of one goal from other states share theirs."""
_SPACES: IdentityCache[Space] = IdentityCache(SPACES_KEPT)


def project(task: GroundTask, goal_mask: int, keep: Sequence[Operator]) -> Space:
    """The task on the facts relevant to ``goal_mask`` and ``keep``, and their operators.

    Cached (the newest SPACES_KEPT): a large task's projection takes a second in Python.
    """
    key = (goal_mask, frozenset(id(op) for op in keep))  # the task's own operators
    return _SPACES.get_or_make(task, lambda: _project(task, goal_mask, keep), key)


def _project(task: GroundTask, goal_mask: int, keep: Sequence[Operator]) -> Space:
    mask = relevant_facts(task, goal_mask, keep)
    kept = set(keep)
    ops = [op for op in task.operators
           if (op.add_mask | op.del_mask) & mask or op in kept]
    count: dict[int, int] = {}
    for op in ops:
        for i in op.pre:
            count[i] = count.get(i, 0) + 1
    buckets: dict[int, list[int]] = {}
    free: list[int] = []
    for j, op in enumerate(ops):
        if op.pre:
            i = min(op.pre, key=lambda f: (count[f], f))
            buckets.setdefault(1 << i, []).append(j)
        else:
            free.append(j)
    return Space(mask, ops, [op.pre_mask for op in ops], [op.neg_mask for op in ops],
                  [op.add_mask & mask for op in ops], [op.del_mask & mask for op in ops],
                  [op.cost for op in ops], buckets, free)


def astar(task: GroundTask, goal: Goal, observed: Sequence[ObservedLike] = (),
          mode: ObservationMode = ObservationMode.ANY, *, init: State | None = None,
          limits: SearchLimits = DEFAULT_LIMITS, max_plans: int = 1,
          cache: HmaxCache | None = None, cap: float = INF) -> SearchResult:
    """Optimal plans for ``goal`` from ``init`` (default: the task's), w.r.t. θ and mode.

    ``observed`` is θ as operators, or tuples of the variants that explain each
    observation (None or empty: an action the task cannot contain). With
    ``max_plans`` > 1 the search goes on through the f = C* plateau and returns up to
    that many distinct optimal plans, in a deterministic order. ``cap``: the search may
    stop (``capped``) once it has proved that the cost is at least ``cap``.
    """
    limits.check_stop()
    query = compile_query(task, goal, observed, mode)
    if isinstance(query, SearchResult):
        return query
    mode, pos, neg = query.mode, query.pos, query.neg
    n = len(query.observed)
    space = project(task, pos | neg, query.operators)
    cache = cache if cache is not None else HmaxCache(task)
    index = {op: j for j, op in enumerate(space.ops)}
    obs_idx = [frozenset(index[o] for o in ops) for ops in query.observed]
    remaining = [0.0] * (n + 1)
    for k in range(n - 1, -1, -1):
        remaining[k] = remaining[k + 1] + min(space.cost[j] for j in obs_idx[k])
    obs_pre = [[tuple(space.ops[j].pre) for j in js] for js in obs_idx]
    goal_lits = [(i, True) for i in indices(pos)] + [(i, False) for i in indices(neg)]
    embed = mode is ObservationMode.EMBED
    avoid = mode is ObservationMode.AVOID
    shift = len(task.facts)
    full = (1 << shift) - 1
    literal_cost = cache.literal_cost

    def heuristic(s: State, k: int) -> float:
        table = cache.table(s)
        h = 0.0
        for i, positive in goal_lits:
            c = literal_cost(table, s, i, positive)
            if c > h:
                h = c
        if embed and k < n:
            c = remaining[k] + min(max((table[i] for i in pre), default=0.0)
                                   for pre in obs_pre[k])
            if c > h:
                h = c
        return h

    def is_goal(s: State, k: int) -> bool:
        if s & pos != pos or s & neg:
            return False
        return k == n if embed else (k < n if avoid else True)

    start = (task.init if init is None else init) & space.mask
    h0 = heuristic(start, 0)
    if h0 == INF:
        return SearchResult(INF, (), 0)
    reached = h0
    g: dict[int, float] = {start: 0.0}
    parents: dict[int, list[tuple[int, int]]] = {start: []}
    heap: list[tuple[float, float, int, int]] = [(h0, h0, 0, start)]
    tie = 0
    closed: set[int] = set()
    goals: list[int] = []
    best = INF
    expanded = 0
    deadline = time.monotonic() + limits.max_seconds
    stop = limits.stop
    buckets, free = space.buckets, space.free
    pre_l, neg_l, add_l, del_l, cost_l = space.pre, space.neg, space.add, space.dele, space.cost
    while heap:
        f, _, _, key = heapq.heappop(heap)
        if f > best:
            break
        reached = f
        if key in closed:
            continue
        s, k = key & full, key >> shift
        gs = g[key]
        if f >= cap and best == INF and not is_goal(s, k):
            return SearchResult(INF, (), expanded, complete=False, bound=f, capped=True)
        if is_goal(s, k):
            if gs < best:
                best = gs
            goals.append(key)
            closed.add(key)
            if max_plans <= 1:
                break
            continue
        closed.add(key)
        expanded += 1
        if stop is not None and stop.is_set():  # cheap: one expansion can take 15 ms
            raise SearchInterruptedError
        if expanded >= limits.max_nodes or time.monotonic() > deadline:
            return SearchResult(INF, (), expanded, complete=False, bound=reached)
        candidates: list[int] = list(free)
        m = s
        while m:
            low = m & -m
            bucket = buckets.get(low)
            if bucket:
                candidates.extend(bucket)
            m ^= low
        for j in candidates:
            p = pre_l[j]
            if s & p != p or s & neg_l[j]:
                continue
            t = (s & ~del_l[j]) | add_l[j]
            kk = k + 1 if k < n and j in obs_idx[k] else k
            if avoid and kk == n:
                continue  # θ fully embedded: no plan through here avoids it
            child = t | kk << shift
            gc = gs + cost_l[j]
            old = g.get(child)
            if old is not None and gc > old:
                continue
            if old is not None and gc == old:
                if max_plans > 1 and (key, j) not in parents[child]:
                    parents[child].append((key, j))
                continue
            hc = heuristic(t, kk)
            if hc == INF:
                continue
            g[child] = gc
            parents[child] = [(key, j)]
            closed.discard(child)
            tie += 1
            heapq.heappush(heap, (gc + hc, hc, tie, child))
    if best == INF:
        return SearchResult(INF, (), expanded)
    plans = _plans(goals, parents, space.ops, max(1, max_plans), g, best)
    return SearchResult(best, plans, expanded)


def _plans(goals: list[int], parents: dict[int, list[tuple[int, int]]], ops: list[Operator],
           limit: int, g: dict[int, float], best: float) -> tuple[tuple[Operator, ...], ...]:
    """Up to ``limit`` distinct optimal plans, read backwards through the parent graph."""
    out: list[tuple[Operator, ...]] = []
    seen: set[tuple[int, ...]] = set()
    for goal in sorted(k for k in goals if g[k] == best):
        stack: list[tuple[int, tuple[int, ...], frozenset[int]]] = [(goal, (), frozenset())]
        while stack and len(out) < limit:
            node, suffix, on_path = stack.pop()
            links = parents[node]
            if not links:
                if suffix not in seen:
                    seen.add(suffix)
                    out.append(tuple(ops[j] for j in suffix))
                continue
            for parent, j in sorted(links, reverse=True):
                if parent in on_path or g[parent] + ops[j].cost != g[node]:
                    continue
                stack.append((parent, (j, *suffix), on_path | {node}))
        if len(out) >= limit:
            break
    return tuple(out)


__all__ = ['DEFAULT_LIMITS', 'MAX_SEARCH_SECONDS', 'HmaxCache', 'ObservationMode', 'Observed',
           'ObservedLike', 'Query', 'SearchInterruptedError', 'SearchLimits', 'SearchResult',
           'Space', 'astar', 'compile_query', 'explained_by', 'observed_sets', 'project',
           'relevant_facts']
