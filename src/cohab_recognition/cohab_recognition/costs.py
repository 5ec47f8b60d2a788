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

The searches run on a backend (``planner``): ``internal`` (``search.astar``, A* with
h_max, in-process), ``fd`` (``fd.fd_search``, Fast Downward's A* with LM-cut on the same
compiled task, one subprocess per search), or ``auto`` (the default): each search first
runs internally with a budget of AUTO_NODES expanded nodes, which settles the small tasks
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
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from cohab_core.errors import RecognitionError
from cohab_core.relaxed import INF
from cohab_core.task import Goal, GroundTask, Operator, State

from . import fd
from .compile import ObservationMode, Observed, ObservedLike, embeds, observed_sets
from .parallel import BrokenExecutor, GoalPool
from .search import DEFAULT_LIMITS, HmaxCache, SearchLimits, SearchResult, astar

PLANNERS = ('auto', 'internal', 'fd')
DEFAULT_PLANNER = 'auto'
MAX_JOBS = 64
AUTO_NODES = 500
"""Nodes the ``auto`` planner expands in-process before it hands a search to FD: about
what the in-process A* expands in FD's start-up time (USAR searches need at most 62)."""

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


Search = Callable[[Goal, Sequence[ObservedLike], ObservationMode], SearchResult]


@dataclass
class Probing:
    """Whether ``auto`` still probes a task in-process before FD: not after a probe failed.

    Per task (one searcher): where AUTO_NODES do not settle one search, a node costs about
    as much as FD's start-up spread over them, and probing every search costs more than FD
    does (the public suite's intrusion-detection, 10-20 goals: 7.5 s a problem with the
    probe, 1.1 s with FD alone). USAR's searches all settle within it: nothing changes there.
    """

    on: bool = True


def plan_search(task: GroundTask, goal: Goal, observed: Sequence[ObservedLike] = (),
                mode: ObservationMode = ObservationMode.ANY, *, planner: str = DEFAULT_PLANNER,
                limits: SearchLimits = DEFAULT_LIMITS, cache: HmaxCache | None = None,
                init: State | None = None, max_plans: int = 1,
                probing: Probing | None = None) -> SearchResult:
    """Optimal plans for (G, θ, mode) on a backend (module docstring); FD finds one plan.

    ``auto`` asks the in-process A* for up to ``max_plans`` plans within AUTO_NODES
    expanded nodes and, past them, FD for one in the time left; with ``probing``, once a
    probe has failed, FD alone.
    """
    check_planner(planner)
    if planner == 'auto' and not fd.available():
        planner = 'internal'
    if planner == 'fd' or (planner == 'auto' and probing is not None and not probing.on):
        return fd.fd_search(task, goal, observed, mode, init=init, limits=limits)
    if planner == 'internal':
        return astar(task, goal, observed, mode, init=init, limits=limits,
                     max_plans=max_plans, cache=cache)
    start = time.monotonic()
    probe = dataclasses.replace(limits, max_nodes=min(limits.max_nodes, AUTO_NODES))
    found = astar(task, goal, observed, mode, init=init, limits=probe, max_plans=max_plans,
                  cache=cache)
    left = limits.max_seconds - (time.monotonic() - start)
    if found.complete or found.expanded < probe.max_nodes or left < 0.01:
        return found
    if probing is not None:
        probing.on = False
    more = fd.fd_search(task, goal, observed, mode, init=init,
                        limits=dataclasses.replace(limits, max_seconds=left))
    if more.complete:
        return more
    return dataclasses.replace(more, bound=max(more.bound, found.bound))


def searcher(task: GroundTask, planner: str, limits: SearchLimits,
             cache: HmaxCache | None = None) -> Search:
    """One search of (G, θ, mode) on the chosen backend, with one h_max cache and Probing."""
    check_planner(planner)
    cache = cache if cache is not None else HmaxCache(task)
    probing = Probing()
    return lambda goal, observed, mode: plan_search(task, goal, observed, mode, planner=planner,
                                                    limits=limits, cache=cache,
                                                    probing=probing)


def goal_work(search: Search, goal: Goal, observed: tuple[Observed, ...],
              opt: SearchResult | None, prev: Entry | None) -> tuple[SearchResult, Entry | None]:
    """C* of ``goal`` (unless given) and its entry for θ (none if θ is empty or G has no plan)."""
    if opt is None:
        opt = search(goal, (), ObservationMode.ANY)
    if not observed or not opt.solved:
        return opt, None
    return opt, _entry(search, goal, observed, opt, prev)


def _entry(search: Search, goal: Goal, observed: tuple[Observed, ...],
           opt: SearchResult, prev: Entry | None) -> Entry:
    best = opt.plans[0]
    base = prev.pair if prev is not None else None
    plus_known = True
    if embeds(best, observed):
        plus, plus_plan = opt.cost, best
    elif base is not None and base.plus == INF and base.plus_known:
        plus, plus_plan = INF, None
    elif base is not None and base.plus_known and prev.plus_plan is not None \
            and embeds(prev.plus_plan, observed):
        plus, plus_plan = base.plus, prev.plus_plan
    else:
        found = search(goal, observed, ObservationMode.EMBED)
        plus_plan = found.plans[0] if found.plans else None
        plus, plus_known = found.cost, found.complete
        if not plus_known:
            plus = max(found.bound, opt.cost, base.plus if base is not None else 0.0)
    minus_known = True
    if not embeds(best, observed):
        minus, minus_plan = opt.cost, best
    elif base is not None and base.minus_known and base.minus == opt.cost:
        minus, minus_plan = opt.cost, prev.minus_plan
    else:
        found = search(goal, observed, ObservationMode.AVOID)
        minus_plan = found.plans[0] if found.plans else None
        minus, minus_known = found.cost, found.complete
        if not minus_known:
            minus = max(found.bound, opt.cost)
    return Entry(CostPair(plus, minus, plus_known, minus_known), plus_plan, minus_plan)


class ExactCosts:
    """Optimal C(G+θ), C(G−θ) by A* on the compiled task, with the reuse rules above."""

    name = 'exact'

    def __init__(self, task: GroundTask, limits: SearchLimits = DEFAULT_LIMITS,
                 cache: HmaxCache | None = None, *, planner: str = DEFAULT_PLANNER,
                 jobs: int = 1) -> None:
        self.task = task
        self.limits = limits
        self.planner = check_planner(planner)
        self.jobs = check_jobs(jobs)
        self.cache = cache if cache is not None else HmaxCache(task)
        self._search = searcher(task, planner, limits, self.cache)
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
                   ) -> list[CostPair]:
        """<C(G+θ), C(G−θ)> for each goal, the missing ones in parallel (``jobs``)."""
        observed = observed_sets(observed)
        key = obs_key(observed)
        forget_oldest(self._pairs, MAX_PAIRS)  # before this update's pairs are stored
        todo = [g for g in dict.fromkeys(goals) if not self._known(g, key, observed)]
        if len(todo) > 1 and self.jobs > 1:
            try:
                self._parallel(todo, observed, key)
                todo = []
            except BrokenExecutor:
                self.close()
                self.jobs = 1  # a worker died: go on serially
        for goal in todo:
            opt, entry = goal_work(self._counted, goal, observed, self._optimal.get(goal),
                                   self._pairs.get((goal, key[:-1])))
            self._store(goal, key, opt, entry)
        return [self._pair(g, key, observed) for g in goals]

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

    def _parallel(self, todo: list[Goal], observed: tuple, key: ObsKey) -> None:
        if self._pool is None:
            self._pool = GoalPool(self.task, self.planner, self.limits, self.jobs,
                                  self._counted if self.planner == 'fd' else None)
        work = [(g, self._optimal.get(g), self._pairs.get((g, key[:-1]))) for g in todo]
        for (goal, _, _), (opt, entry, count) in zip(work, self._pool.run(work, observed),
                                                     strict=True):
            with self._lock:
                self.searches += count
            self._store(goal, key, opt, entry)

    def _counted(self, goal: Goal, observed: Sequence[ObservedLike],
                 mode: ObservationMode) -> SearchResult:
        with self._lock:
            self.searches += 1
        return self._search(goal, observed, mode)
