"""Landmark-based goal recognition (Pereira, Oren & Meneguzzi, AAAI 2017).

A *fact landmark* of a goal is a fact that every plan for it makes true at some point.
The landmarks used here are those of the delete relaxation, read off the relaxed planning
graph from the initial state s_0 by the label propagation of Zhu & Givan (2003):

    L(p) = {p}                                        for p in s_0,
    L(p) = {p} ∪ ⋂_{a adds p} ⋃_{q ∈ pre(a)} L(q)     otherwise,

the greatest fixpoint over the reachable operators (a fact never reached has no labels: no
plan reaches it). Every fact of L(p) holds at some point of every plan reaching p, and
L(p) is ordered before p (*natural orderings*). For a sub-goal g (a positive goal literal)
L(g) is its landmark set, for a goal G the union over its sub-goals.

*Achieved* landmarks (Pereira et al., Algorithm 1): the facts of s_0, of the preconditions
and of the add effects of every observed action (of an action name with several variants,
the facts all its variants share), and every landmark ordered before one of those (L(f)
for each such fact f: it held before f did). Then, for each goal G of Ψ,

- goal completion: h_gc(G) = mean over the sub-goals g of |L(g) ∩ A| / |L(g)|;
- uniqueness: u(l) = 1 / |{G' ∈ Ψ : l ∈ L(G')}| (a landmark of every goal tells nothing),
  and h_uniq(G) = Σ_{l ∈ L(G) ∩ A} u(l) / Σ_{l ∈ L(G)} u(l).

The score ranks goals by h_uniq, the heuristic Pereira et al. found the more accurate,
and breaks its ties by h_gc: s(G) = (h_uniq + h_gc) / 2. The posterior keeps the form of
section 2.2.2 with s in place of a cost difference: each observation is worth one unit
of evidence, so P(G | θ) ∝ P(G) exp(β (|θ| s(G) − idle)), ``idle`` the steps the human has
been seen waiting while G does not hold (as ``Recognizer.posterior`` adds them to
C(G+θ)); a goal with an unreachable sub-goal gets 0. With θ empty the posterior is the
prior.

What it gives up against the exact method: no costs at all, so no notion of an observed
action being wasteful for a goal or of θ being necessary for it (R&G's Δ); no order among
the observations beyond the landmark orderings; landmarks of the delete relaxation only
(no disjunctive or action landmarks, none through negative preconditions, negative goal
literals have none), so a goal whose sub-goals have few landmarks (e.g. already true in
s_0) is told apart by few facts; the evidence is the share of landmarks seen, not a
probability of the observations under a model of the human. In exchange it takes one
label propagation per task and a set intersection per observation and goal.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

from cohab_core.search import ObservedLike, observed_sets
from cohab_core.task import Goal, GroundTask, State, indices, union


def fact_landmarks(task: GroundTask, state: State | None = None) -> list[int | None]:
    """L(p) of every fact as a bit set over ``task.facts`` (None: p is never reached)."""
    state = task.init if state is None else state
    labels: list[int | None] = [None] * len(task.facts)
    for i in indices(state):
        labels[i] = 1 << i
    ops = task.operators
    waiting = [sum(1 for i in op.pre if labels[i] is None) for op in ops]
    using: list[list[int]] = [[] for _ in task.facts]
    for j, op in enumerate(ops):
        for i in op.pre:
            using[i].append(j)
    queue = deque(j for j, left in enumerate(waiting) if not left)
    queued = set(queue)
    fired = set(queue)
    while queue:  # breadth first: labels are set first along the shortest relaxed paths
        j = queue.popleft()
        queued.discard(j)
        label = 0
        for i in ops[j].pre:
            label |= labels[i]  # type: ignore[operator]
        for a in ops[j].add:
            old = labels[a]
            new = label | 1 << a
            if old is not None:
                new &= old
            if new == old:
                continue
            labels[a] = new
            for k in using[a]:
                if old is None:
                    waiting[k] -= 1
                    if waiting[k] == 0:
                        fired.add(k)
                if k in fired and k not in queued:
                    queued.add(k)
                    queue.append(k)
    return labels


@dataclass(frozen=True, slots=True)
class LandmarkScore:
    """h_gc, h_uniq and their mean s(G) for one goal; ``reachable`` False: no plan for G."""

    completion: float
    uniqueness: float
    reachable: bool = True

    @property
    def score(self) -> float:
        """s(G) = (h_uniq + h_gc) / 2 (module docstring)."""
        return (self.uniqueness + self.completion) / 2


class LandmarkScores:
    """The landmark heuristics of one task for goals of Ψ and observation sequences."""

    name = 'landmarks'

    def __init__(self, task: GroundTask) -> None:
        self.task = task
        self._labels: list[int | None] | None = None
        self._goal_sets: dict[Goal, tuple[int, ...] | None] = {}

    @property
    def labels(self) -> list[int | None]:
        """L(p) of every fact (``fact_landmarks``), propagated on first use."""
        if self._labels is None:
            self._labels = fact_landmarks(self.task)
        return self._labels

    def subgoal_landmarks(self, goal: Goal) -> tuple[int, ...] | None:
        """L(g) of each positive sub-goal not static (None: a sub-goal is unreachable)."""
        found = self._goal_sets.get(goal, ())
        if found != ():
            return found
        masks = self.task.goal_masks(goal)
        out: tuple[int, ...] | None = None
        if masks is not None:
            sets = [self.labels[i] for i in indices(masks[0])]
            out = None if any(s is None for s in sets) else tuple(sets)  # type: ignore[misc]
        self._goal_sets[goal] = out
        return out

    def achieved(self, observed: Sequence[ObservedLike]) -> int:
        """A: s_0, pre and add facts of θ, and every landmark ordered before them."""
        facts = self.task.init
        for ops in observed_sets(observed):
            if not ops:
                continue  # not an action of the task: it achieves nothing we know of
            shared = ~0
            for op in ops:
                shared &= op.pre_mask | op.add_mask
            facts |= shared
        closed = facts
        for i in indices(facts):
            label = self.labels[i]
            if label is not None:
                closed |= label
        return closed

    def scores(self, goals: Sequence[Goal],
               observed: Sequence[ObservedLike]) -> list[LandmarkScore]:
        """h_gc and h_uniq of each goal (module docstring), uniqueness over ``goals``."""
        sets = [self.subgoal_landmarks(g) for g in goals]
        unions = [0 if s is None else union(s) for s in sets]
        count: dict[int, int] = {}
        for every in unions:
            for i in indices(every):
                count[i] = count.get(i, 0) + 1
        done = self.achieved(observed)
        out = []
        for subgoals, every in zip(sets, unions, strict=True):
            if subgoals is None:
                out.append(LandmarkScore(0.0, 0.0, False))
                continue
            if not subgoals:
                out.append(LandmarkScore(1.0, 1.0))  # only static or negative literals
                continue
            completion = math.fsum(bin(s & done).count('1') / bin(s).count('1')
                                   for s in subgoals) / len(subgoals)
            weight = math.fsum(1.0 / count[i] for i in indices(every))
            seen = math.fsum(1.0 / count[i] for i in indices(every & done))
            out.append(LandmarkScore(completion, seen / weight))
        return out


def landmark_log_likelihoods(scores: Sequence[LandmarkScore], observations: int, beta: float,
                             idle: Sequence[int] | None = None) -> list[float]:
    """The log-likelihoods β (|θ| s(G) − idle) of the goals; −inf for an unreachable one."""
    idle = [0] * len(scores) if idle is None else idle
    return [beta * (observations * s.score - w) if s.reachable else -math.inf
            for s, w in zip(scores, idle, strict=True)]


__all__ = ['LandmarkScore', 'LandmarkScores', 'fact_landmarks', 'landmark_log_likelihoods']
