"""Fast goal recognition from plan-graph cost estimates, in the spirit of [7].

E-Martín, R-Moreno and Smith (IJCAI 2015) replace the two optimal plans per goal of
Ramirez & Geffner by cost (and interaction) estimates propagated through a planning
graph, which is what the paper runs (section 2.2.2, notes on the recognition module).
This module keeps the likelihood of section 2.2.2 and estimates both costs from one
additive cost propagation over the relaxed planning graph (h_add: a fact's cost is the
cheapest achiever's cost plus the sum of its preconditions' costs; a negative goal
literal that holds costs its cheapest deleter), computed once per state and shared by
all goals:

- C~(G+θ) = C(θ) + h_add(G | s_θ), s_θ the state reached by θ (an observation not
  applicable there adds its effects, as in the relaxed graph);
- C~(G−θ) = h_add(G | s_0), the estimate of the goal's cost ignoring θ.

How the ranking differs from the exact one. Δ~ = h_add(G | s_0) − C(θ) − h_add(G | s_θ)
is <= 0 up to estimation error: it scores how much of θ was wasted with respect to G,
but, unlike the exact Δ, it never rewards a goal with Δ > 0 for θ being *necessary*
(C(G−θ) > C(G+θ)), and h_add double-counts the moves to the medkit and to the triage
room, so goals whose medkit lies on the observed path gain twice per step. Measured
with ``bench/recognition.py --compare`` (150 drawn USAR tasks, |Ψ| = 2..11, 1..5
observations, θ a prefix of an optimal plan for the real goal): the top-ranked sets of
the two methods intersect on 97 % of the tasks and the real goal gets the same rank on
61 %; the real goal is top-1 (ties counted optimistically) for exact / fast on 80/93 %
of the tasks with 1 observation, 83/73 % with 2, 83/50 % with 3, 67/50 % with 4 and
67/33 % with 5 (mean rank 1.6 against 3.2 at 5 observations): fast agrees early, when
both are near-uniform, and drifts as θ grows. A relaxed-plan (h_FF) estimate instead
of h_add measured worse (same rank on 49 %). Pairwise interaction estimates of [7]
are not propagated.
"""

from __future__ import annotations

from collections.abc import Sequence

from cohab_core.relaxed import INF, RelaxedCosts
from cohab_core.search import ObservedLike, observed_sets
from cohab_core.task import Goal, GroundTask, State, indices, union
from cohab_core.transition import apply

from .costs import CostPair, forget_oldest


class HaddCache(RelaxedCosts):
    """h_add fact-cost tables of one task, cached by state (combination sum)."""

    def __init__(self, task: GroundTask, max_entries: int = 50_000) -> None:
        super().__init__(task, 'sum', max_entries)

    def goal_cost(self, goal: Goal, state: State) -> float:
        """h_add of a conjunction of literals from ``state`` (inf: unreachable).

        A negative literal that holds costs its cheapest deleter plus the h_add of the
        deleter's preconditions.
        """
        masks = self.task.goal_masks(goal)
        if masks is None:
            return INF
        pos, neg = masks
        cost = self.table(state)
        total = 0.0
        for i in indices(pos & ~state):
            total += cost[i]
        for i in indices(neg & state):
            total += self.deleter_cost(cost, i)
        return total


def progress(task: GroundTask, observed: Sequence[ObservedLike]) -> State:
    """s_θ: θ applied from the initial state; inapplicable actions add their effects.

    Each observation is taken by its first variant that applies; one that does not apply
    adds the effects of all its variants (as in the relaxed graph).
    """
    s = task.init
    for ops in observed_sets(observed):
        after = apply(s, ops)
        s = s | union(o.add_mask for o in ops) if after is None else after
    return s


class FastCosts:
    """Estimated <C~(G+θ), C~(G−θ)> from h_add (see the module docstring)."""

    name = 'fast'

    def __init__(self, task: GroundTask, cache: HaddCache | None = None) -> None:
        self.task = task
        self.cache = cache if cache is not None else HaddCache(task)
        self._states: dict[tuple[int, ...], State] = {}

    def costs_many(self, goals: Sequence[Goal],
                   observed: Sequence[ObservedLike]) -> list[CostPair]:
        """Estimated cost pairs of several goals."""
        return [self.costs(g, observed) for g in goals]

    def costs(self, goal: Goal, observed: Sequence[ObservedLike]) -> CostPair:
        """Estimated cost pair for θ = ``observed`` (an observation costs its cheapest variant)."""
        base = self.cache.goal_cost(goal, self.task.init)
        if base == INF:
            return CostPair(INF, INF)
        if not observed:
            return CostPair(base, INF)
        sets = observed_sets(observed)
        if not all(sets):
            return CostPair(INF, base)
        key = tuple((ops[0].schema, ops[0].args) for ops in sets)  # by content: never a stale id
        state = self._states.get(key)
        if state is None:
            forget_oldest(self._states, 256)  # one θ per update, shared by its goals
            state = self._states[key] = progress(self.task, sets)
        spent = sum(min(o.cost for o in ops) for ops in sets)
        return CostPair(spent + self.cache.goal_cost(goal, state), base)
