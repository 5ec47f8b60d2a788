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
prefixes it shares.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from cohab_core.relaxed import INF
from cohab_core.task import Goal, GroundTask, Operator

from .compile import ObservationMode, embeds
from .search import DEFAULT_LIMITS, HmaxCache, SearchLimits, SearchResult, astar

ObsKey = tuple[tuple[str, tuple[str, ...]] | None, ...]


@dataclass(frozen=True, slots=True)
class CostPair:
    """C(G+θ) and C(G−θ); ``complete`` is False if a search hit its limits (cost inf)."""

    plus: float
    minus: float
    complete: bool = True

    @property
    def delta(self) -> float:
        """Δ(G, θ) = C(G−θ) − C(G+θ) (NaN-free: inf − inf is not formed)."""
        if self.plus == INF and self.minus == INF:
            return -INF
        return self.minus - self.plus


def obs_key(observed: Sequence[Operator | None]) -> ObsKey:
    """Hashable identity of an observation sequence."""
    return tuple(None if o is None else (o.schema, o.args) for o in observed)


@dataclass(frozen=True, slots=True)
class _Entry:
    pair: CostPair
    plus_plan: tuple[Operator, ...] | None
    minus_plan: tuple[Operator, ...] | None


class ExactCosts:
    """Optimal C(G+θ), C(G−θ) by A* on the compiled task, with the reuse rules above."""

    name = 'exact'

    def __init__(self, task: GroundTask, limits: SearchLimits = DEFAULT_LIMITS,
                 cache: HmaxCache | None = None) -> None:
        self.task = task
        self.limits = limits
        self.cache = cache if cache is not None else HmaxCache(task)
        self._optimal: dict[Goal, SearchResult] = {}
        self._pairs: dict[tuple[Goal, ObsKey], _Entry] = {}
        self.searches = 0

    def optimal(self, goal: Goal) -> SearchResult:
        """C* and one optimal plan for G from the task's initial state (cached)."""
        found = self._optimal.get(goal)
        if found is None:
            found = self._search(goal, (), ObservationMode.ANY)
            self._optimal[goal] = found
        return found

    def costs(self, goal: Goal, observed: Sequence[Operator | None]) -> CostPair:
        """<C(G+θ), C(G−θ)> for θ = ``observed``."""
        observed = tuple(observed)
        opt = self.optimal(goal)
        if not opt.solved:
            return CostPair(INF, INF, opt.complete)
        if not observed:
            return CostPair(opt.cost, INF)
        key = (goal, obs_key(observed))
        entry = self._pairs.get(key)
        if entry is None:
            entry = self._compute(goal, observed, opt, self._pairs.get((goal, key[1][:-1])))
            self._pairs[key] = entry
        return entry.pair

    def _compute(self, goal: Goal, observed: tuple[Operator | None, ...], opt: SearchResult,
                 prev: _Entry | None) -> _Entry:
        best = opt.plans[0]
        complete = True
        if embeds(best, observed):
            plus, plus_plan = opt.cost, best
        elif prev is not None and prev.pair.plus == INF and prev.pair.complete:
            plus, plus_plan = INF, None
        elif prev is not None and prev.plus_plan is not None \
                and embeds(prev.plus_plan, observed):
            plus, plus_plan = prev.pair.plus, prev.plus_plan
        else:
            found = self._search(goal, observed, ObservationMode.EMBED)
            plus, complete = found.cost, found.complete
            plus_plan = found.plans[0] if found.plans else None
        if not embeds(best, observed):
            minus, minus_plan = opt.cost, best
        elif prev is not None and prev.pair.minus == opt.cost:
            minus, minus_plan = opt.cost, prev.minus_plan
        else:
            found = self._search(goal, observed, ObservationMode.AVOID)
            minus, complete = found.cost, complete and found.complete
            minus_plan = found.plans[0] if found.plans else None
        return _Entry(CostPair(plus, minus, complete), plus_plan, minus_plan)

    def _search(self, goal: Goal, observed: tuple[Operator | None, ...],
                mode: ObservationMode) -> SearchResult:
        self.searches += 1
        return astar(self.task, goal, observed, mode, limits=self.limits, cache=self.cache)
