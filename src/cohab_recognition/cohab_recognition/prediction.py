"""Plan prediction: the plan set Ψ_α^P and plan likelihoods l(π) (sections 2.2.2, 2.3).

For each G in Ψ the robot predicts how the human goes on from "now" (the latest
observation). The belief layer applies each accepted observation to the believed state
and publishes it, so the human's future is a plan from the believed current state: given
that state (``state=``, the belief node's, which a reset or a corrected observation
changes), the prediction is the set of optimal plans from it to G (none if G is
unreachable from it). Without a believed state (benchmark files) it is s_θ, θ applied
from the initial state, and the prediction the set of optimal plans from s_θ to G, which
is the remainder of an optimal plan for G+θ whenever some such plan starts with θ (the
usual case). Otherwise (θ with gaps, or G unreachable from s_θ) the prediction is the
part after the last matched observation of optimal plans for G+θ, each starting from the
state its plan reaches there. Several optimal plans per goal
(up to ``max_plans``) share the goal's weight instead of one being picked arbitrarily
(the gap named in section 2.2.1).

Plan likelihood. Section 2.3 writes l(π_G) = c|π_G| × p(G), c a normalisation constant,
and ambiguously so. Readings offered (``likelihood=``):

- ``'spread'`` (default): l(π) = p(G) / m_G, m_G the number of predicted plans of G; we
  read |π_G| as the size of G's plan set, entering as its inverse so each goal keeps
  exactly its posterior mass. Then a profile value sum_π G_π(t) l(π) is the posterior
  probability of the event (in use / holds at t), the meaning section 2.3 gives it;
- ``'goal'``: plain p(G) for every plan, normalised by c over all plans (a goal with more
  optimal plans weighs more);
- ``'length'``: the literal c × |π| × p(G), |π| the length of the whole plan (observed
  part included), normalised by c.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

from cohab_core.errors import RecognitionError
from cohab_core.plan import Step
from cohab_core.prediction import PredictedPlan
from cohab_core.search import (
    DEFAULT_LIMITS,
    HmaxCache,
    ObservationMode,
    ObservedLike,
    SearchLimits,
    SearchResult,
    observed_sets,
)
from cohab_core.task import Goal, GroundTask, Operator, State, goal_name
from cohab_core.transition import apply, run_plan

from . import fd
from .compile import follow, matched_positions
from .costs import OUT_OF_TIME, Probing, plan_search, time_left

Progress = Callable[[str], None]
"""Told what long work is under way (one line, no newline)."""

LIKELIHOODS = ('spread', 'goal', 'length')
DEFAULT_LIKELIHOOD = 'spread'


@dataclass(frozen=True, slots=True)
class WeightedPlan:
    """A predicted remainder of the human's plan from ``start`` ("now"), with l(π).

    The ground operators the profiles are computed from; what is published of it is a
    ``cohab_core.prediction.PredictedPlan`` (``published``).
    """

    actions: tuple[Operator, ...]
    start: State
    weight: float
    observed_length: int = 0

    @property
    def labels(self) -> tuple[str, ...]:
        """PDDL form of the actions."""
        return tuple(op.label for op in self.actions)


@dataclass(frozen=True, slots=True)
class GoalPrediction:
    """The predicted plans of one goal of Ψ and the goal's posterior.

    ``complete`` False: no plan was found within the limits; ``optimal`` False: the plan is
    a greedy search's (``continuations``).
    """

    goal: Goal
    posterior: float
    plans: tuple[WeightedPlan, ...]
    complete: bool = True
    optimal: bool = True

    @property
    def name(self) -> str:
        """Canonical text of the goal."""
        return goal_name(self.goal)


def current_state(task: GroundTask, observed: Sequence[ObservedLike]) -> State | None:
    """s_θ: θ applied in order from the initial state; None if an action does not apply.

    Each observation is taken by its first variant that applies (``compile.follow``).
    """
    states = follow(task, observed)
    return None if states is None else states[-1]


@dataclass(frozen=True, slots=True)
class Continuations:
    """Optimal continuations of one goal from now: (start state, actions) pairs.

    ``complete`` False: the search hit a limit and found none; ``optimal`` False: the one
    plan is the greedy fallback's (``continuations``), not necessarily optimal.
    """

    plans: tuple[tuple[State, tuple[Operator, ...]], ...]
    complete: bool = True
    optimal: bool = True


def continuations(task: GroundTask, goal: Goal, observed: Sequence[ObservedLike], *,
                  max_plans: int, limits: SearchLimits = DEFAULT_LIMITS,
                  cache: HmaxCache | None = None, state: State | None = None,
                  planner: str = 'internal', deadline: float | None = None,
                  probing: Probing | None = None) -> Continuations:
    """Up to ``max_plans`` optimal continuations of G from ``state`` (module docstring).

    ``state``: the believed current state; default s_θ, with the fallbacks. ``planner``:
    the backend (``costs.plan_search``; past the in-process budget, FD gives one plan).
    ``deadline`` (``time.monotonic()`` seconds) shortens the searches; past it none runs
    and the prediction is incomplete (no plans). From a state, an optimal search that
    runs out of time (or gets none) falls back on FD's greedy search (``optimal`` False;
    not with the ``internal`` planner).
    """
    believed = state is not None
    if not believed:
        state = current_state(task, observed)
    if state is not None:
        greedy = planner != 'internal' and fd.available()
        exact = deadline if deadline is None or not greedy else (
            time.monotonic() + (deadline - time.monotonic()) / 2)
        left = time_left(limits, exact)
        found = OUT_OF_TIME if left is None else plan_search(
            task, goal, init=state, limits=left, max_plans=max_plans, cache=cache,
            planner=planner, probing=probing)
        if found.solved:
            return Continuations(tuple((state, plan) for plan in found.plans))
        seconds = GREEDY_SECONDS if deadline is None else min(
            GREEDY_SECONDS, deadline - time.monotonic())
        if not found.complete and greedy and seconds >= 0.01:
            plan = fd.greedy_search(task, goal, init=state, seconds=seconds)
            if plan is not None:
                return Continuations(((state, plan),), True, False)
        if believed or not found.complete:
            return Continuations((), found.complete)
    left = time_left(limits, deadline)
    if left is None:
        return Continuations((), False)
    found = plan_search(task, goal, observed, ObservationMode.EMBED, limits=left,
                        max_plans=max_plans, cache=cache, planner=planner, probing=probing)
    out = []
    for plan in found.plans:
        cut = matched_positions(plan, observed)[-1] + 1 if observed else 0
        out.append((run_plan(plan[:cut], task.init).final, plan[cut:]))
    return Continuations(tuple(dict.fromkeys(out)), found.complete)


GREEDY_SECONDS = 2.0
"""Most time of the greedy fallback of a prediction whose optimal search ran out of time
(about 0.1 s on a building of 200 rooms, where an optimal search can take a minute). With
a deadline the optimal search gets half of the time left, the fallback the rest."""


def followed(before: Continuations | None, state: State) -> Continuations | None:
    """The rests of the plans whose first action led to ``state``; None if none did.

    The rest of an optimal plan is optimal from the state its first action leads to, so
    these are optimal continuations from ``state`` (of the plans predicted before: when
    there were more optimal ones than ``max_plans``, not necessarily those a new search
    would enumerate first).
    """
    if before is None or not before.complete:
        return None
    rests = tuple((state, actions[1:]) for start, actions in before.plans
                  if actions and apply(start, actions[0]) == state)
    return Continuations(rests, optimal=before.optimal) if rests else None


def check_likelihood(likelihood: str) -> str:
    """The plan likelihood must be one of LIKELIHOODS."""
    if likelihood not in LIKELIHOODS:
        raise RecognitionError(f'unknown plan likelihood {likelihood!r} '
                               f'(known: {", ".join(LIKELIHOODS)})')
    return likelihood


def check_max_plans(max_plans: int) -> int:
    """At least one predicted plan per goal."""
    if max_plans < 1:
        raise RecognitionError(f'max_plans_per_goal must be >= 1, got {max_plans}')
    return max_plans


def plan_weights(posteriors: Sequence[float], plan_lengths: Sequence[Sequence[int]],
                 likelihood: str = DEFAULT_LIKELIHOOD) -> list[list[float]]:
    """l(π) for each plan of each goal (module docstring); sums to 1 over all plans."""
    check_likelihood(likelihood)
    if likelihood == 'spread':
        raw = [[p / len(ls)] * len(ls) if ls else [] for p, ls in
               zip(posteriors, plan_lengths, strict=True)]
    elif likelihood == 'goal':
        raw = [[p] * len(ls) for p, ls in zip(posteriors, plan_lengths, strict=True)]
    else:
        raw = [[p * n for n in ls] for p, ls in zip(posteriors, plan_lengths, strict=True)]
    total = math.fsum(w for ws in raw for w in ws)
    if total <= 0.0:
        if likelihood == 'length':
            return plan_weights(posteriors, plan_lengths, 'spread')
        return [[0.0] * len(ws) for ws in raw]
    return [[w / total for w in ws] for ws in raw]


def predict(task: GroundTask, goals: Sequence[Goal], posteriors: Sequence[float],
            observed: Sequence[ObservedLike], *, max_plans: int = 8,
            likelihood: str = DEFAULT_LIKELIHOOD, limits: SearchLimits = DEFAULT_LIMITS,
            cache: HmaxCache | None = None,
            memo: dict[tuple[Goal, object], Continuations] | None = None,
            state: State | None = None, planner: str = 'internal',
            deadline: float | None = None, progress: Progress | None = None,
            probing: Probing | None = None,
            previous: dict[Goal, Continuations] | None = None, follow: bool = True,
            known: Mapping[Goal, SearchResult] | None = None, jobs: int = 1,
            ) -> tuple[GoalPrediction, ...]:
    """Ψ_α^P with l(π): predicted plans of every goal with a non-zero posterior.

    From the believed ``state`` (default: s_θ), as ``continuations`` (with ``deadline``;
    what it cut short is not memoised). ``progress`` is told of each goal searched;
    ``probing``: the ``auto`` planner's record of the task (``costs.Probing``).
    ``previous``: each goal's latest continuations from a believed state, kept here; with
    ``follow``, when the human has since done the first action of some of them (the new
    state is that action applied to theirs), their rests are the prediction, with no
    search (``followed``). ``known``: optimal searches already done from the task's
    initial state (the exact method's C*), which serve when "now" is that state.
    ``jobs`` > 1: the goals left are searched that many at once (threads: for searches
    that run Fast Downward, a subprocess each).
    """
    check_max_plans(max_plans)
    believed = state is not None
    if not believed:
        state = current_state(task, observed)
    key_obs: object = (believed, state) if state is not None else tuple(
        ops[0].label if ops else None for ops in observed_sets(observed))
    found: list[Continuations | None] = []
    for goal, p in zip(goals, posteriors, strict=True):
        cont = Continuations(()) if p <= 0.0 else None
        if cont is None and memo is not None:
            cont = memo.get((goal, key_obs, max_plans))
        if cont is None and follow and previous is not None and believed:
            cont = followed(previous.get(goal), state)
        if cont is None and known is not None and state == task.init:
            opt = known.get(goal)
            if opt is not None and opt.complete:
                cont = Continuations(tuple((state, plan) for plan in opt.plans[:max_plans]))
        found.append(cont)
    todo = [i for i, cont in enumerate(found) if cont is None]

    def search(i: int) -> Continuations:
        if progress is not None:
            progress(f'predicting the plans of goal {i + 1} of {len(goals)}')
        return continuations(task, goals[i], observed, max_plans=max_plans, limits=limits,
                             cache=cache, state=state if believed else None,
                             planner=planner, deadline=deadline, probing=probing)

    if jobs > 1 and len(todo) > 1:
        with ThreadPoolExecutor(min(jobs, len(todo)), thread_name_prefix='cohab-plan') as pool:
            results = list(pool.map(search, todo))
    else:
        results = [search(i) for i in todo]
    for i, cont in zip(todo, results, strict=True):
        found[i] = cont
        if memo is not None and (cont.complete or deadline is None):
            memo[(goals[i], key_obs, max_plans)] = cont
    if previous is not None and believed:
        previous.update((g, c) for g, c, p in zip(goals, found, posteriors, strict=True)
                        if c is not None and c.complete and p > 0.0)
    n = len(observed)
    found = [c if c is not None else Continuations(()) for c in found]
    lengths = [[n + len(actions) for _, actions in c.plans] for c in found]
    weights = plan_weights(posteriors, lengths, likelihood)
    return tuple(
        GoalPrediction(goal, p, tuple(WeightedPlan(actions, start, w, n)
                                      for (start, actions), w in zip(c.plans, ws, strict=True)),
                       c.complete, c.optimal)
        for goal, p, c, ws in zip(goals, posteriors, found, weights, strict=True))


def published(agent: str, origin_step: int, predictions: Sequence[GoalPrediction], *,
              max_plans: int, max_steps: int) -> tuple[PredictedPlan, ...]:
    """The predicted plans of a human as published (``recognition/plans``).

    Plans of weight 0 are left out; the rest go heaviest first (ties: the given order), at
    most ``max_plans`` of them, each with its first ``max_steps`` actions (``length`` keeps
    the whole plan's). Action ``i`` (1-based) is executed at clock step ``origin_step + i``.
    """
    if max_plans < 0 or max_steps < 0:
        raise ValueError(f'max_plans = {max_plans}, max_steps = {max_steps} must be >= 0')
    plans = [(g, p) for g in predictions for p in g.plans if p.weight > 0.0]
    kept = sorted(plans, key=lambda gp: -gp[1].weight)[:max_plans]
    return tuple(
        PredictedPlan(agent, g.goal, g.posterior, p.weight,
                      tuple(Step(i, op.schema, op.args)
                            for i, op in enumerate(p.actions[:max_steps], start=1)),
                      len(p.actions), int(origin_step))
        for g, p in kept)
