"""The cost pair <C(G+θ), C(G−θ)> of section 2.2.2, computed exactly and incrementally.

Facts used to skip searches (C* = C(G) is the unconstrained optimum, θ' = θ minus its
last observation):

- C* = min(C(G+θ), C(G−θ)): every plan either embeds θ or does not. So if an optimal
  plan found for G embeds θ, C(G+θ) = C*, otherwise C(G−θ) = C*;
- C(G+θ) >= C(G+θ'), so a plan that was optimal for G+θ' and also embeds θ is
  optimal for G+θ; C(G+θ') = inf gives C(G+θ) = inf;
- C(G−θ) <= C(G−θ') (not embedding θ' implies not embedding θ) and C(G−θ) >= C*,
  so C(G−θ') = C* gives C(G−θ) = C*.

Results are cached by (goal, observation prefix), so a recognizer fed one observation at
a time reuses the previous step, and a restart on a different sequence reuses whatever
prefixes it shares; C* and its plan are computed once per goal and serve every θ.

The searches run on a backend (``planner``): ``internal`` (``cohab_core.search.astar``, A* with
h_max, in-process), ``fd`` (``fd.fd_search``, Fast Downward's A* with LM-cut on the same
compiled task, one subprocess per search), or ``auto`` (the default): each search first
runs internally with a budget of expanded nodes (``probe_nodes``: AUTO_NODES, fewer on a
task of many operators), which settles the small tasks
(USAR: all of them) in less than FD's start-up, and goes on in FD past it (or internally
on, if FD is not installed); once a probe of a task has failed, its later searches go to
FD directly (``Probing``). With ``jobs`` > 1, the goals whose costs are missing are
worked on in parallel, one goal per task: ``fd`` from threads (each search is a
subprocess), the others in a pool of ``jobs`` worker processes that each hold a copy of
the ground task (started once, on the first parallel call).

A search that hits its limits leaves its side *unknown*: the pair then holds the best
proven lower bound on it (the search's bound, C*, and C(G+θ') for G+θ) with
``plus_known`` / ``minus_known`` False, and ``recognizer.likelihood`` says how it is read.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import threading
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

from cohab_core.errors import RecognitionError
from cohab_core.relaxed import INF
from cohab_core.search import (
    DEFAULT_LIMITS,
    HmaxCache,
    ObservationMode,
    Observed,
    ObservedLike,
    SearchLimits,
    SearchResult,
    astar,
    observed_sets,
)
from cohab_core.task import Goal, GroundTask, Operator, State

from . import fd
from .compile import embeds
from .joint import avoid_costs
from .parallel import BrokenExecutor, GoalPool

PLANNERS = ('auto', 'internal', 'fd', 'fd-pdb')
FD_HEURISTIC = {'fd': 'lmcut', 'fd-pdb': 'pdb'}
"""The Fast Downward heuristic of each ``fd`` planner (``fd.HEURISTICS``)."""
DEFAULT_PLANNER = 'auto'
DEFAULT_TOLERANCE = 1e-3
"""Posterior tolerance of the exact method (``ExactCosts.costs_many``)."""
MAX_JOBS = 64
AUTO_NODES = 500
"""Nodes the ``auto`` planner expands in-process before it hands a search to FD: about
what the in-process A* expands in FD's start-up time (USAR searches need at most 62)."""
AUTO_WORK = 150_000
"""...at most this many expanded nodes × operators of the task: an expansion recomputes an
h_max table in time linear in the operators (a building of 200 rooms: 12,000 operators,
20 ms a table, so 500 nodes would take ten seconds; this gives it 12, about 0.25 s). A
budget of work, not of time, so that a probe ends the same way on a loaded machine and
a lockstep episode is the same wherever it runs."""


def probe_nodes(task: GroundTask) -> int:
    """The nodes ``auto``'s in-process probe of a search of ``task`` may expand."""
    return max(1, min(AUTO_NODES, AUTO_WORK // max(1, len(task.operators))))
LMCUT_SECONDS = 0.5
"""Time ``auto`` gives FD with LM-cut before it goes on with iPDB (``fd_portfolio``)."""


ObsKey = tuple[tuple[str, tuple[str, ...]] | None, ...]
MAX_PAIRS = 2048
"""Cost pairs kept per recognizer: the newest, which later observations extend."""


def forget_oldest(cache: dict, limit: int) -> None:
    """Drop the older half of ``cache`` (insertion order) once it holds ``limit`` entries."""
    if len(cache) >= limit:
        for key in list(itertools.islice(cache, len(cache) // 2)):
            del cache[key]


def check_planner(planner: str) -> str:
    """The planner must be one of PLANNERS."""
    if planner not in PLANNERS:
        raise RecognitionError(f'unknown planner {planner!r} (known: {", ".join(PLANNERS)})')
    return planner


def check_jobs(jobs: int) -> int:
    """Parallel jobs: an integer in 1..MAX_JOBS."""
    if isinstance(jobs, bool) or not isinstance(jobs, int) or not 1 <= jobs <= MAX_JOBS:
        raise RecognitionError(f'jobs must be an integer in 1..{MAX_JOBS}, got {jobs!r}')
    return jobs


@dataclass(frozen=True, slots=True)
class CostPair:
    """C(G+θ) and C(G−θ); a side that is not known holds a proven lower bound on it."""

    plus: float
    minus: float
    plus_known: bool = True
    minus_known: bool = True
    capped: bool = False
    """True: ``plus`` is a bound the tolerance cap left (the G+θ search stopped there)."""

    @property
    def complete(self) -> bool:
        """Whether both costs are exact (no search hit its limits)."""
        return self.plus_known and self.minus_known

    @property
    def delta(self) -> float:
        """Δ(G, θ) = C(G−θ) − C(G+θ) (NaN-free: inf − inf is not formed)."""
        if self.plus == INF and self.minus == INF:
            return -INF
        return self.minus - self.plus

    def delta_range(self) -> tuple[float, float]:
        """The interval of Δ consistent with what is known (a point if complete)."""
        plus_hi = self.plus if self.plus_known else INF
        minus_hi = self.minus if self.minus_known else INF
        low = -INF if plus_hi == INF else self.minus - plus_hi
        high = INF if minus_hi == INF else minus_hi - self.plus
        return low, high


def obs_key(observed: Sequence[ObservedLike]) -> ObsKey:
    """Hashable identity of an observation sequence (the observed names and arguments)."""
    return tuple((o[0].schema, o[0].args) if o else None for o in observed_sets(observed))


@dataclass(frozen=True, slots=True)
class Entry:
    """A goal's cost pair for one θ, with the plans that proved each side (if any)."""

    pair: CostPair
    plus_plan: tuple[Operator, ...] | None
    minus_plan: tuple[Operator, ...] | None


class Search(Protocol):
    """One search of (G, θ, mode), optionally stopped once its cost is proved >= ``cap``."""

    def __call__(self, goal: Goal, observed: Sequence[ObservedLike], mode: ObservationMode,
                 cap: float = INF) -> SearchResult:
        """The search's result."""


@dataclass
class Probing:
    """What ``auto`` has measured of a task: in-process probes, LM-cut's slices.

    Whether it still probes in-process before FD (not after a probe failed), and how
    often LM-cut's slice settled a search. Per task (one searcher): where AUTO_NODES do
    not settle one search, a node costs about as much as FD's start-up spread over them,
    and probing every search costs more than FD does (the public suite's
    intrusion-detection, 10-20 goals: 7.5 s a problem with the probe, 1.1 s with FD
    alone). USAR's searches all settle within it: nothing changes there. Once LM-cut's
    slice (``fd_portfolio``) has failed more often than it settled a search of the task
    (two tries at least), its searches go to iPDB at once.
    """

    on: bool = True
    settled: int = 0
    failed: int = 0

    @property
    def lmcut(self) -> bool:
        """Whether LM-cut still gets its slice."""
        return self.settled + self.failed < 2 or self.settled >= self.failed


def plan_search(task: GroundTask, goal: Goal, observed: Sequence[ObservedLike] = (),
                mode: ObservationMode = ObservationMode.ANY, *, planner: str = DEFAULT_PLANNER,
                limits: SearchLimits = DEFAULT_LIMITS, cache: HmaxCache | None = None,
                init: State | None = None, max_plans: int = 1,
                probing: Probing | None = None, cap: float = INF) -> SearchResult:
    """Optimal plans for (G, θ, mode) on a backend (module docstring); FD finds one plan.

    ``auto`` asks the in-process A* for up to ``max_plans`` plans within ``probe_nodes``
    expanded nodes and, past them, FD for one in the time left; with ``probing``, once a
    probe has failed, FD alone. ``cap``: as ``cohab_core.search.astar``'s.
    """
    check_planner(planner)
    if planner == 'auto' and not fd.available():
        planner = 'internal'
    if planner in FD_HEURISTIC:
        return fd.fd_search(task, goal, observed, mode, init=init, limits=limits,
                            heuristic=FD_HEURISTIC[planner], cap=cap)
    if planner == 'auto' and probing is not None and not probing.on:
        return fd_portfolio(task, goal, observed, mode, init=init, limits=limits, cap=cap,
                            probing=probing)
    if planner == 'internal':
        return astar(task, goal, observed, mode, init=init, limits=limits,
                     max_plans=max_plans, cache=cache, cap=cap)
    start = time.monotonic()
    probe = dataclasses.replace(limits, max_nodes=min(limits.max_nodes, probe_nodes(task)))
    found = astar(task, goal, observed, mode, init=init, limits=probe, max_plans=max_plans,
                  cache=cache, cap=cap)
    left = limits.max_seconds - (time.monotonic() - start)
    probed = found.expanded >= probe.max_nodes
    if found.complete or found.capped or not probed or left < 0.01:
        return found
    if probing is not None:
        probing.on = False
    more = fd_portfolio(task, goal, observed, mode, init=init,
                        limits=dataclasses.replace(limits, max_seconds=left), cap=cap,
                        probing=probing)
    if more.complete:
        return more
    return dataclasses.replace(more, bound=max(more.bound, found.bound))


def fd_portfolio(task: GroundTask, goal: Goal | Sequence[Goal],
                 observed: Sequence[ObservedLike], mode: ObservationMode, *,
                 init: State | None, limits: SearchLimits, cap: float = INF,
                 probing: Probing | None = None) -> SearchResult:
    """FD with LM-cut for LMCUT_SECONDS, then, if unsettled, with iPDB for the time left.

    LM-cut settles most searches in a few hundred nodes; where it needs more, a node costs
    it 50-200 µs and iPDB's lookups a few (measured on the public suite: block-words'
    unsolvable G−θ tasks of 860,000 states, LM-cut 9-15 s, iPDB 1.3 s, blind search 3 s).
    ``goal``: one goal, or a list of goals any of which will do (``fd.fd_search_any``).
    ``probing``: the task's record of LM-cut's slices (``Probing.lmcut``). A task of more
    than ``fd.LARGE_TASK`` operators goes to FD's h_max alone.
    """
    goals = [goal] if isinstance(goal, tuple) else list(goal)
    if len(task.operators) > fd.LARGE_TASK:
        return fd.fd_search_any(task, goals, observed, mode, init=init, cap=cap,
                                heuristic='hmax', limits=limits)
    start = time.monotonic()
    first = SearchResult(INF, (), 0, complete=False)
    if probing is None or probing.lmcut:
        first = fd.fd_search_any(task, goals, observed, mode, init=init, cap=cap,
                                 heuristic='lmcut', limits=dataclasses.replace(
                                     limits, max_seconds=min(limits.max_seconds,
                                                             LMCUT_SECONDS)))
        settled = first.complete or first.capped
        if probing is not None:
            probing.settled += settled
            probing.failed += not settled
    left = limits.max_seconds - (time.monotonic() - start)
    if first.complete or first.capped or left < 0.01:
        return first
    more = fd.fd_search_any(task, goals, observed, mode, init=init, cap=cap, heuristic='pdb',
                            limits=dataclasses.replace(limits, max_seconds=left))
    if more.complete:
        return more
    return dataclasses.replace(more, bound=max(more.bound, first.bound),
                               expanded=more.expanded + first.expanded)


OUT_OF_TIME = SearchResult(INF, (), 0, complete=False)
"""What a search that gets no time at all (its deadline passed) answers: unknown, bound 0."""


class Searcher:
    """Searches on the chosen backend with one h_max cache and Probing, within a deadline.

    ``deadline`` (``time.monotonic()`` seconds, None: none) shortens every search to the
    time left; past it a search answers OUT_OF_TIME without running, and ``shortened``
    records that a search got less than ``limits.max_seconds``.
    """

    def __init__(self, task: GroundTask, planner: str, limits: SearchLimits,
                 cache: HmaxCache | None = None) -> None:
        self.task = task
        self.planner = check_planner(planner)
        self.limits = limits
        self.cache = cache if cache is not None else HmaxCache(task)
        self.probing = Probing()
        self.deadline: float | None = None
        self.shortened = False

    def __call__(self, goal: Goal, observed: Sequence[ObservedLike], mode: ObservationMode,
                 cap: float = INF) -> SearchResult:
        """One search of (G, θ, mode) (``plan_search``)."""
        limits = time_left(self.limits, self.deadline)
        if limits is not self.limits:
            self.shortened = True
            if limits is None:
                return OUT_OF_TIME
        return plan_search(self.task, goal, observed, mode, planner=self.planner,
                           limits=limits, cache=self.cache, probing=self.probing, cap=cap)


    def any_of(self, goals: Sequence[Goal], observed: Sequence[ObservedLike],
               mode: ObservationMode) -> SearchResult:
        """One FD search for any of ``goals`` (``fd_portfolio``; the fd planners' heuristic)."""
        limits = time_left(self.limits, self.deadline)
        if limits is not self.limits:
            self.shortened = True
            if limits is None:
                return OUT_OF_TIME
        if self.planner in FD_HEURISTIC:
            return fd.fd_search_any(self.task, goals, observed, mode, limits=limits,
                                    heuristic=FD_HEURISTIC[self.planner])
        return fd_portfolio(self.task, goals, observed, mode, init=None, limits=limits,
                            probing=self.probing)


def time_left(limits: SearchLimits, deadline: float | None) -> SearchLimits | None:
    """``limits`` shortened to the time left before ``deadline`` (None: no time left)."""
    if deadline is None:
        return limits
    left = deadline - time.monotonic()
    if left < 0.01:
        return None
    if left >= limits.max_seconds:
        return limits
    return dataclasses.replace(limits, max_seconds=left)


def searcher(task: GroundTask, planner: str, limits: SearchLimits,
             cache: HmaxCache | None = None) -> Searcher:
    """A Searcher (kept for the workers and the tests)."""
    return Searcher(task, planner, limits, cache)


def goal_work(search: Search, goal: Goal, observed: tuple[Observed, ...],
              opt: SearchResult | None, prev: Entry | None, gap: float = INF,
              minus: tuple[float, bool] | None = None) -> tuple[SearchResult, Entry | None]:
    """C* of ``goal`` (unless given) and its entry for θ (none if θ is empty or G has no plan).

    ``gap``: the search of C(G+θ), needed when no optimal plan embeds θ (then
    C(G−θ) = C*), may stop once it has proved C(G+θ) >= C* + gap (``tolerance``).
    ``minus``: C(G−θ) and whether it is exact, when already found (``joint``).
    """
    if opt is None:
        opt = search(goal, (), ObservationMode.ANY)
    if not observed or not opt.solved:
        return opt, None
    return opt, _entry(search, goal, observed, opt, prev, gap, minus)


def needs_avoid(opt: SearchResult, observed: tuple[Observed, ...], prev: Entry | None) -> bool:
    """Whether the G−θ side of a goal takes a search (``_entry``'s rules)."""
    if not observed or not opt.solved or not embeds(opt.plans[0], observed):
        return False
    base = prev.pair if prev is not None else None
    return not (base is not None and base.minus_known and base.minus == opt.cost)


def _entry(search: Search, goal: Goal, observed: tuple[Observed, ...],
           opt: SearchResult, prev: Entry | None, gap: float,
           given: tuple[float, bool] | None) -> Entry:
    best = opt.plans[0]
    base = prev.pair if prev is not None else None
    plus_known, capped = True, False
    cap = opt.cost + gap
    if embeds(best, observed):
        plus, plus_plan = opt.cost, best
    elif base is not None and base.plus == INF and base.plus_known:
        plus, plus_plan = INF, None
    elif base is not None and base.plus_known and prev.plus_plan is not None \
            and embeds(prev.plus_plan, observed):
        plus, plus_plan = base.plus, prev.plus_plan
    elif base is not None and base.capped and base.plus >= cap:
        plus, plus_plan, plus_known, capped = base.plus, None, False, True  # C(G+θ) >= C(G+θ')
    else:
        found = search(goal, observed, ObservationMode.EMBED, cap)
        plus_plan = found.plans[0] if found.plans else None
        plus, plus_known, capped = found.cost, found.complete, found.capped
        if not plus_known:
            plus = max(found.bound, opt.cost, base.plus if base is not None else 0.0)
    minus_known = True
    if not embeds(best, observed):
        minus, minus_plan = opt.cost, best
    elif base is not None and base.minus_known and base.minus == opt.cost:
        minus, minus_plan = opt.cost, prev.minus_plan
    elif given is not None:
        (minus, minus_known), minus_plan = given, None
    else:
        found = search(goal, observed, ObservationMode.AVOID)
        minus_plan = found.plans[0] if found.plans else None
        minus, minus_known = found.cost, found.complete
        if not minus_known:
            minus = max(found.bound, opt.cost)
    return Entry(CostPair(plus, minus, plus_known, minus_known, capped), plus_plan, minus_plan)


def initial_gap(tolerance: float, beta: float) -> float:
    """The cap of C(G+θ) above C(G−θ) = C* that makes P(θ|G) <= tolerance / 2.

    σ(−βΔ) <= e^(−βΔ); a goal whose optimal plan embeds θ has P(θ|G) >= 1/2, so with such
    a goal in Ψ a capped goal's likelihood is at most ``tolerance`` times the best one's.
    """
    if tolerance <= 0 or beta <= 0:
        return INF
    return _ceil(math.log(2 / tolerance) / beta)


def _ceil(x: float) -> float:
    """⌈x⌉, or inf where x is (a tiny β makes the gaps unbounded)."""
    return math.ceil(x) if math.isfinite(x) else INF


class ExactCosts:
    """Optimal C(G+θ), C(G−θ) by A* on the compiled task, with the reuse rules above.

    ``tolerance`` (0: none) and ``beta`` set the cost cap of the G+θ searches
    (``initial_gap``, ``costs_many``).
    """

    name = 'exact'

    def __init__(self, task: GroundTask, limits: SearchLimits = DEFAULT_LIMITS,
                 cache: HmaxCache | None = None, *, planner: str = DEFAULT_PLANNER,
                 jobs: int = 1, tolerance: float = 0.0, beta: float = 1.0) -> None:
        self.task = task
        self.limits = limits
        self.planner = check_planner(planner)
        self.jobs = check_jobs(jobs)
        self.tolerance = check_tolerance(tolerance)
        self.beta = beta
        self.cache = cache if cache is not None else HmaxCache(task)
        self._search = Searcher(task, planner, limits, self.cache)
        self._optimal: dict[Goal, SearchResult] = {}
        self._pairs: dict[tuple[Goal, ObsKey], Entry] = {}
        self._pool: GoalPool | None = None
        self._lock = threading.Lock()
        self.searches = 0

    def close(self) -> None:
        """Stop the worker pool, if one was started (the caches stay)."""
        if self._pool is not None:
            self._pool.close()
            self._pool = None

    @property
    def optimal_found(self) -> Mapping[Goal, SearchResult]:
        """The optimal searches (C*, from the task's initial state) done so far."""
        return self._optimal

    def optimal(self, goal: Goal) -> SearchResult:
        """C* and one optimal plan for G from the task's initial state (cached)."""
        found = self._optimal.get(goal)
        if found is None:
            found = self._counted(goal, (), ObservationMode.ANY)
            self._optimal[goal] = found
        return found

    def costs(self, goal: Goal, observed: Sequence[ObservedLike]) -> CostPair:
        """<C(G+θ), C(G−θ)> for θ = ``observed``."""
        return self.costs_many([goal], observed)[0]

    def costs_many(self, goals: Sequence[Goal], observed: Sequence[ObservedLike],
                   priors: Sequence[float] | None = None,
                   deadline: float | None = None) -> list[CostPair]:
        """<C(G+θ), C(G−θ)> for each goal, the missing ones in parallel (``jobs``).

        With a ``tolerance``, a G+θ search stops at C* + ``initial_gap``; then each goal
        left capped whose likelihood bound (times its prior) exceeds ``tolerance`` times
        the best proven one is searched again with the cap that makes it so. The goals of
        maximal posterior are therefore exact, and a capped goal's posterior, computed
        from its bound, is at most ``tolerance`` times theirs. ``deadline``: as
        ``Searcher``'s; results it cut short are not kept for the next call.
        """
        observed = observed_sets(observed)
        key = obs_key(observed)
        forget_oldest(self._pairs, MAX_PAIRS)  # before this update's pairs are stored
        self._search.deadline, self._search.shortened = deadline, False
        try:
            gap = initial_gap(self.tolerance, self.beta)
            todo = [g for g in dict.fromkeys(goals) if not self._known(g, key, observed)]
            if observed and len(todo) > 1:
                fresh = [g for g in todo if g not in self._optimal]
                self._work([(g, gap) for g in fresh], (), ())  # C* of each, in parallel
                given = self._avoid_jointly(todo, observed, key)
            else:
                given = {}
            self._work([(g, gap, given.get(g)) for g in todo], observed, key)
            if self.tolerance > 0 and observed:
                self._refine(list(dict.fromkeys(goals)), observed, key, priors)
            pairs = [self._pair(g, key, observed) for g in goals]
        finally:
            self._search.deadline = None
        if deadline is not None:
            self._forget_incomplete(goals, key)
        return pairs

    def _work(self, todo: list[tuple], observed: tuple, key: ObsKey) -> None:
        """goal_work for each (goal, gap[, minus]), in parallel when ``jobs`` > 1."""
        todo = [(g, gap, *rest[:1]) if rest else (g, gap, None) for g, gap, *rest in todo]
        if len(todo) > 1 and self.jobs > 1:
            try:
                self._parallel(todo, observed, key)
                return
            except BrokenExecutor:
                self.close()
                self.jobs = 1  # a worker died: go on serially
        for goal, gap, minus in todo:
            opt, entry = goal_work(self._counted, goal, observed, self._optimal.get(goal),
                                   self._pairs.get((goal, key[:-1])), gap, minus)
            self._store(goal, key, opt, entry)

    def _avoid_jointly(self, goals: list[Goal], observed: tuple,
                       key: ObsKey) -> dict[Goal, tuple[float, bool]]:
        """C(G−θ) of the goals that need a G−θ search, by ``joint.avoid_costs`` in FD.

        Only when FD runs the task's searches: with ``auto`` each goal is first probed
        in-process (as ``plan_search`` does), and the ones left go to FD together.
        """
        if self.planner == 'internal' or not fd.available():
            return {}
        need = [g for g in goals if g in self._optimal
                and needs_avoid(self._optimal[g], observed, self._pairs.get((g, key[:-1])))]
        out: dict[Goal, tuple[float, bool]] = {}
        if self.planner == 'auto' and self._search.probing.on:
            for goal in list(need):
                probe = astar(self.task, goal, observed, ObservationMode.AVOID,
                              limits=dataclasses.replace(self.limits,
                                                         max_nodes=probe_nodes(self.task)),
                              cache=self.cache)
                if probe.complete:
                    out[goal] = (probe.cost, True)
                    need.remove(goal)
        if len(need) < 2:
            return out  # one goal: its own search, in _entry

        def search_any(some: Sequence[Goal]) -> SearchResult:
            with self._lock:
                self.searches += 1
            return self._search.any_of(some, observed, ObservationMode.AVOID)

        out.update(avoid_costs(self.task, [(g, self._optimal[g].cost) for g in need],
                               search_any))
        return out

    def _refine(self, goals: list[Goal], observed: tuple, key: ObsKey,
                priors: Sequence[float] | None) -> None:
        """Search capped goals again until each is below ``tolerance`` of the best.

        With no goal exact yet, the capped goal of the largest bound is searched to the end
        first (the best is then exact).
        """
        weight = dict(zip(goals, priors, strict=False)) if priors is not None else {}
        for _ in range(2 * len(goals)):
            pairs = {g: self._pair(g, key, observed) for g in goals}
            best = max((_log_joint(p, self.beta, weight.get(g, 1.0)) for g, p in pairs.items()
                        if p.complete), default=-INF)
            if best == -INF:  # nothing exact to compare with: the likeliest capped goal
                capped = [g for g, p in pairs.items() if p.capped]
                if not capped:
                    return
                top = max(capped, key=lambda g: _log_joint(pairs[g], self.beta,
                                                           weight.get(g, 1.0)))
                self._pairs.pop((top, key), None)
                self._work([(top, INF)], observed, key)
                continue
            threshold = best + math.log(self.tolerance)
            again = []
            for goal, pair in pairs.items():
                if pair.capped and _log_joint(pair, self.beta, weight.get(goal, 1.0)) > threshold:
                    prior = weight.get(goal, 1.0)
                    gap = _ceil((math.log(prior) - threshold) / self.beta) if prior > 0 \
                        else INF
                    again.append((goal, max(gap, pair.plus - pair.minus + 1)))
            if not again:
                return
            for goal, _ in again:
                self._pairs.pop((goal, key), None)
            self._work(again, observed, key)

    def _forget_incomplete(self, goals: Sequence[Goal], key: ObsKey) -> None:
        """Drop results a deadline may have cut short (unknown, not capped)."""
        if not self._search.shortened:
            return
        for goal in goals:
            entry = self._pairs.get((goal, key))
            if entry is not None and not entry.pair.complete and not entry.pair.capped:
                del self._pairs[(goal, key)]
            opt = self._optimal.get(goal)
            if opt is not None and not opt.complete:
                del self._optimal[goal]

    def _known(self, goal: Goal, key: ObsKey, observed: tuple) -> bool:
        opt = self._optimal.get(goal)
        if opt is None:
            return False
        return not observed or not opt.solved or (goal, key) in self._pairs

    def _store(self, goal: Goal, key: ObsKey, opt: SearchResult, entry: Entry | None) -> None:
        self._optimal[goal] = opt
        if entry is not None:
            self._pairs[(goal, key)] = entry

    def _pair(self, goal: Goal, key: ObsKey, observed: tuple) -> CostPair:
        opt = self._optimal[goal]
        if not opt.solved:
            if opt.complete:
                return CostPair(INF, INF)
            return CostPair(opt.bound, opt.bound, False, False)
        if not observed:
            return CostPair(opt.cost, INF)
        return self._pairs[(goal, key)].pair

    def _parallel(self, todo: list[tuple[Goal, float]], observed: tuple, key: ObsKey) -> None:
        if self._pool is None:
            self._pool = GoalPool(self.task, self.planner, self.limits, self.jobs,
                                  self._counted if self.planner in FD_HEURISTIC else None)
        work = [(g, self._optimal.get(g), self._pairs.get((g, key[:-1])), gap, minus)
                for g, gap, minus in todo]
        results = self._pool.run(work, observed, self._search.deadline)
        for (goal, *_), (opt, entry, count, shortened) in zip(work, results, strict=True):
            with self._lock:
                self.searches += count
                self._search.shortened |= shortened
            self._store(goal, key, opt, entry)

    def _counted(self, goal: Goal, observed: Sequence[ObservedLike], mode: ObservationMode,
                 cap: float = INF) -> SearchResult:
        with self._lock:
            self.searches += 1
        return self._search(goal, observed, mode, cap)


def _log_joint(pair: CostPair, beta: float, prior: float) -> float:
    """The log joint P(θ|G) P(G) as the recognizer reads the pair (a bound if capped)."""
    from .recognizer import log_likelihood

    if prior <= 0:
        return -INF
    return log_likelihood(pair, beta) + math.log(prior)


def check_tolerance(tolerance: float) -> float:
    """The posterior tolerance of the exact method: a number in [0, 0.5)."""
    if isinstance(tolerance, bool) or not isinstance(tolerance, int | float) \
            or not 0 <= tolerance < 0.5:
        raise RecognitionError(f'tolerance must be a number in [0, 0.5), got {tolerance!r}')
    return float(tolerance)
