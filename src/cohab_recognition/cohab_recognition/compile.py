"""Compiling an observation sequence θ into the task (Ramirez & Geffner [12], section 2.2.2).

G+θ asks for the cheapest plan for G that contains θ = <o_1, ..., o_n> as a subsequence
(in order, other actions in between allowed); G−θ for the cheapest plan for G that does
not. The construction used here adds one-hot *counter fluents* ``(explained k)``,
k = 0..n, true exactly when the longest prefix of θ matched so far has length k:

- init: ``(explained 0)``;
- every operator a that equals o_{k+1} for some k gets a copy a_k with the extra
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

The search (``search.astar``) runs this product implicitly, with the counter k as part of
the node instead of n+1 fluents; the tests check it against the explicit task.
"""

from __future__ import annotations

from collections.abc import Sequence
from enum import Enum

from cohab_core.human import Observation
from cohab_core.task import GroundTask, Operator


class ObservationMode(Enum):
    """What a plan must do with θ: nothing, embed it (G+θ), or avoid it (G−θ)."""

    ANY = 0
    EMBED = 1
    AVOID = 2


def observation_operators(task: GroundTask,
                          observations: Sequence[Observation]) -> tuple[Operator | None, ...]:
    """The ground operator of each observation, None where the task has no such operator.

    An observed action the (reachability-pruned) task cannot contain makes every G+θ
    impossible; the caller decides whether that is an input error.
    """
    return tuple(task.operator(o.action, o.args) for o in observations)


def embeds(plan: Sequence[Operator], observed: Sequence[Operator | None]) -> bool:
    """Whether θ is a subsequence of the plan (greedy leftmost matching)."""
    k = 0
    for op in plan:
        if k < len(observed) and op == observed[k]:
            k += 1
    return k == len(observed)


def matched_positions(plan: Sequence[Operator], observed: Sequence[Operator | None]) -> list[int]:
    """Index in the plan of each greedily matched observation (shorter if not embedded)."""
    out, k = [], 0
    for i, op in enumerate(plan):
        if k < len(observed) and op == observed[k]:
            out.append(i)
            k += 1
    return out
