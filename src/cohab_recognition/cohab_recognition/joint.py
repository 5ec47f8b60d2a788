"""C(G−θ) of several goals by searches for any of them: one proof where θ is necessary.

Where an optimal plan for G embeds θ, Δ = C(G−θ) − C* needs C(G−θ), and when θ is
necessary for G (every plan embeds it) that search must exhaust the space of plans
avoiding θ to prove it unsolvable (block-words of the public suite: 650,000 states, the
same space for every goal). A search for *any* of the goals in question (a disjunctive
goal, ``fd.fd_search_any``) proves them all unsolvable at once; when it finds a plan, its
cost is C(G−θ) of every goal its final state satisfies (the least of theirs), and the
search goes on for the others. A search that hits its limit leaves each goal with the
bound it proved (a lower bound on the least C(G−θ), so on each).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from cohab_core.relaxed import INF
from cohab_core.search import SearchResult
from cohab_core.task import Goal, GroundTask, State
from cohab_core.transition import run_plan

SearchAny = Callable[[Sequence[Goal]], SearchResult]
"""A search of G−θ for any of the goals given."""


def avoid_costs(task: GroundTask, goals: Sequence[tuple[Goal, float]], search_any: SearchAny,
                init: State | None = None) -> dict[Goal, tuple[float, bool]]:
    """(C(G−θ), known) of each (goal, C*): exact, or the proven lower bound if not known."""
    out: dict[Goal, tuple[float, bool]] = {}
    left = dict(goals)
    while left:
        found = search_any(list(left))
        if not found.complete:
            out.update((g, (max(found.bound, best), False)) for g, best in left.items())
            break
        if not found.solved:
            out.update((g, (INF, True)) for g in left)
            break
        run = run_plan(found.plans[0], task.init if init is None else init)
        hit = [g for g in left if run.ok and task.satisfies(g, run.final)]
        if not hit:  # not expected of a correct plan: settle one goal alone
            goal = next(iter(left))
            alone = search_any([goal])
            hit = [goal]
            out[goal] = ((alone.cost, True) if alone.complete
                         else (max(alone.bound, left[goal]), False))
        else:
            out.update((g, (found.cost, True)) for g in hit)
        for g in hit:
            del left[g]
    return out
