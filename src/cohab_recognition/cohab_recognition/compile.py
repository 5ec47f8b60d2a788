"""Compiling an observation sequence θ into the task (Ramirez & Geffner [12], section 2.2.2).

G+θ asks for the cheapest plan for G that contains θ = <o_1, ..., o_n> as a subsequence
(in order, other actions in between allowed); G−θ for the cheapest plan for G that does
not. The construction used here adds one-hot *counter fluents* ``(explained k)``,
k = 0..n, true exactly when the longest prefix of θ matched so far has length k:

- init: ``(explained 0)``;
- every operator a that explains o_{k+1} for some k gets a copy a_k with the extra
  precondition ``(explained k)`` and effects ``not (explained k)``, ``(explained k+1)``;
- the original a keeps its effects but gets ``not (explained k)`` as a negative
  precondition for each such k, so it applies only where it cannot advance the counter;
- G+θ adds the goal ``(explained n)``; G−θ adds ``not (explained n)``.

Why it is exact: along any action sequence the counter performs greedy leftmost
subsequence matching of θ (an action equal to the next unmatched observation must
advance it). Greedy matching consumes all of θ iff θ is a subsequence of the sequence
(exchange argument: a match of o_{k+1} can always be moved to its earliest
occurrence after the match of o_k). So the plans of the compiled task for G+θ are
exactly the plans for G embedding θ, those for G−θ exactly the others, with equal costs.

An observation of an action name the domain defines several times (variants) is
explained by any of them: each variant a of o_{k+1} gets its copy a_k; greedy matching
with "a explains o_{k+1}" in place of equality is exact by the same argument.

The search (``cohab_core.search.astar``) runs this product implicitly, with the counter k as
part of the node instead of n+1 fluents; the tests check it against the explicit task.
"""

from __future__ import annotations

from collections.abc import Sequence

from cohab_core.human import Observation
from cohab_core.search import Observed, ObservedLike, observed_sets
from cohab_core.task import GroundTask, Operator, State
from cohab_core.transition import apply, run_plan


def observation_operators(task: GroundTask,
                          observations: Sequence[Observation]) -> tuple[Observed, ...]:
    """The ground operators that explain each observation (empty where the task has none).

    An observed action the (reachability-pruned) task cannot contain makes every G+θ
    impossible; the caller decides whether that is an input error.
    """
    return tuple(task.variants(o.action, o.args) for o in observations)


def embeds(plan: Sequence[Operator], observed: Sequence[ObservedLike]) -> bool:
    """Whether θ is a subsequence of the plan (greedy leftmost matching; any variant)."""
    return len(matched_positions(plan, observed)) == len(observed)


def matched_positions(plan: Sequence[Operator], observed: Sequence[ObservedLike]) -> list[int]:
    """Index in the plan of each greedily matched observation (shorter if not embedded)."""
    sets = observed_sets(observed)
    out, k = [], 0
    for i, op in enumerate(plan):
        if k < len(sets) and op in sets[k]:
            out.append(i)
            k += 1
    return out


def follow(task: GroundTask, observed: Sequence[ObservedLike],
           state: State | None = None, skip: bool = False) -> list[State] | None:
    """States along θ from ``state`` (default: the initial state); None if θ does not apply.

    Each observation is taken by the first of its variants applicable where it is taken.
    Greedy: variants that all apply but differ in their effects are not branched over.
    ``skip``: an observation that does not apply is passed over (its state repeated).
    """
    sets = observed_sets(observed)
    s = task.init if state is None else state
    if not skip:
        run = run_plan(sets, s)
        return list(run.states) if run.ok else None
    states = [s]
    for ops in sets:
        after = apply(s, ops)
        s = s if after is None else after
        states.append(s)
    return states
