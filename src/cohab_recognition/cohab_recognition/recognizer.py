"""Goal recognition over Ψ_α from observed actions (section 2.2.2, Ramirez & Geffner [12]).

P(θ | G) = 1 / (1 + e^(−β Δ(G, θ))) with Δ(G, θ) = C(G−θ) − C(G+θ), and the posterior
P(G | θ) ∝ P(θ | G) P(G). Infinite costs are resolved before any arithmetic, so no NaN
is formed:

- C(G+θ) = inf (θ impossible under G, or G unreachable): P(θ | G) = 0;
- C(G−θ) = inf, C(G+θ) finite (every plan for G embeds θ, e.g. θ empty): P(θ | G) = 1;
- if every goal ends with P(θ | G) P(G) = 0, no goal of Ψ explains θ: RecognitionError.

A goal whose costs a search left unknown (its time or node limit) is *unknown*: its Δ is
read as 0 (P(θ | G) = 1/2, the observations neither for nor against it) unless the
bounds proven so far exclude 0, in which case the nearest end of the interval of Δ they
allow (``CostPair.delta_range``) is used. Its likelihood is then in (0, 1) and bounded by
what the searches did prove, and ``GoalPosterior.complete`` is False, so the ranking can
say which goals it could not settle.

The posterior is computed in log space (log P(θ | G) + log P(G), normalised by log-sum-exp),
so it is defined whenever some goal has a finite C(G+θ) and a prior > 0, however small every
P(θ | G) is (many observations no goal needs, or a large β, make them all underflow to 0).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from cohab_core.errors import RecognitionError
from cohab_core.human import Hypothesis, Observation
from cohab_core.relaxed import RelaxedCosts
from cohab_core.search import DEFAULT_LIMITS, HmaxCache, Observed, SearchLimits
from cohab_core.task import Goal, GroundTask, State, goal_name, indices

from .compile import observation_operators
from .costs import DEFAULT_PLANNER, DEFAULT_TOLERANCE, CostPair, ExactCosts
from .fast import FastCosts
from .landmarks import LandmarkScore, LandmarkScores, landmark_log_likelihoods

METHODS = ('exact', 'fast', 'landmarks')


@dataclass(frozen=True, slots=True)
class GoalPosterior:
    """One goal of Ψ after θ: prior, likelihood, posterior and the two costs."""

    goal: Goal
    prior: float
    posterior: float
    likelihood: float
    cost_plus: float
    cost_minus: float
    plus_known: bool = True
    minus_known: bool = True
    completion: float | None = None
    uniqueness: float | None = None
    capped: bool = False

    @property
    def name(self) -> str:
        """Canonical text of the goal."""
        return goal_name(self.goal)

    @property
    def complete(self) -> bool:
        """Whether both costs are exact; False: a lower bound is kept."""
        return self.plus_known and self.minus_known

    @property
    def unknown(self) -> bool:
        """A search hit its limit (not complete, and not merely capped by the tolerance)."""
        return not self.complete and not self.capped


def effective_delta(costs: CostPair) -> float:
    """Δ of a known pair; of an unknown one, 0 clamped to ``delta_range`` (module docstring)."""
    if costs.complete:
        return costs.delta
    low, high = costs.delta_range()
    return min(max(0.0, low), high)


def likelihood(costs: CostPair, beta: float) -> float:
    """P(θ | G) = 1 / (1 + e^(−βΔ)) of section 2.2.2, with the infinite and unknown cases."""
    if costs.plus == math.inf and costs.plus_known:
        return 0.0
    if costs.minus == math.inf and costs.minus_known:
        return 1.0
    x = beta * effective_delta(costs)
    if x >= 0:
        return 1.0 / (1.0 + math.exp(-x))
    e = math.exp(x)
    return e / (1.0 + e)


def log_likelihood(costs: CostPair, beta: float) -> float:
    """The log-likelihood log P(θ | G) = log σ(βΔ) without underflow (−inf iff P = 0)."""
    if costs.plus == math.inf and costs.plus_known:
        return -math.inf
    if costs.minus == math.inf and costs.minus_known:
        return 0.0
    x = beta * effective_delta(costs)
    if x >= 0:
        return -math.log1p(math.exp(-x))
    return x - math.log1p(math.exp(x))


def check_beta(beta: float) -> float:
    """β must be a finite number >= 0."""
    if not isinstance(beta, int | float) or math.isnan(beta) or math.isinf(beta) or beta < 0:
        raise RecognitionError(f'beta must be a finite number >= 0, got {beta!r}')
    return float(beta)


def check_method(method: str) -> str:
    """The method must be one of METHODS."""
    if method not in METHODS:
        raise RecognitionError(f'unknown recognition method {method!r} '
                               f'(known: {", ".join(METHODS)})')
    return method


def goal_posterior(goals: Sequence[Goal], costs: Sequence[CostPair], priors: Sequence[float],
                   beta: float) -> tuple[GoalPosterior, ...]:
    """P(G | θ) ∝ P(θ | G) P(G) for each goal (section 2.2.2), normalised to sum 1."""
    if not goals:
        raise RecognitionError('empty hypothesis goal set Ψ')
    beta = check_beta(beta)
    likes = [likelihood(c, beta) for c in costs]
    joint = normalised([log_likelihood(c, beta) for c in costs], priors, lambda: '; '.join(
        f'{goal_name(g)}: C(G+θ)={c.plus}, C(G−θ)={c.minus}, P(G)={p}'
        for g, c, p in zip(goals, costs, priors, strict=True)))
    return tuple(GoalPosterior(g, p, j, lk, c.plus, c.minus, c.plus_known, c.minus_known,
                               capped=c.capped)
                 for g, p, j, lk, c in zip(goals, priors, joint, likes, costs, strict=True))


def normalised(log_likes: Sequence[float], priors: Sequence[float],
               detail: Callable[[], str]) -> list[float]:
    """P(G | θ) ∝ P(θ | G) P(G) from log-likelihoods, by log-sum-exp.

    RecognitionError (with ``detail()``) if every P(θ | G) P(G) is 0.
    """
    logs = [lk + math.log(p) if p > 0 else -math.inf
            for lk, p in zip(log_likes, priors, strict=True)]
    top = max(logs)
    if top == -math.inf:
        raise RecognitionError('no goal of Ψ explains the observations (every '
                               f'P(θ|G)·P(G) is 0): {detail()}')
    joint = [math.exp(v - top) for v in logs]  # the largest term is 1
    total = math.fsum(joint)
    return [j / total for j in joint]


def landmark_posterior(goals: Sequence[Goal], scores: Sequence[LandmarkScore],
                       priors: Sequence[float], observations: int, beta: float,
                       idle: Sequence[int] | None = None) -> tuple[GoalPosterior, ...]:
    """P(G | θ) ∝ P(G) exp(β (|θ| s(G) − idle)) of ``landmarks``; costs are NaN."""
    if not goals:
        raise RecognitionError('empty hypothesis goal set Ψ')
    beta = check_beta(beta)
    logs = landmark_log_likelihoods(scores, observations, beta, idle)
    joint = normalised(logs, priors, lambda: 'no goal has every sub-goal reachable')
    top = max(logs)
    return tuple(GoalPosterior(g, p, j, math.exp(lk - top) if lk > -math.inf else 0.0,
                               math.nan, math.nan, completion=s.completion,
                               uniqueness=s.uniqueness)
                 for g, p, j, lk, s in zip(goals, priors, joint, logs, scores, strict=True))


class Recognizer:
    """The goal distribution Θ over Ψ_α, updated one observation at a time."""

    def __init__(self, task: GroundTask, hypotheses: Sequence[Hypothesis], *,
                 beta: float = 1.0, method: str = 'exact',
                 limits: SearchLimits = DEFAULT_LIMITS, cache: HmaxCache | None = None,
                 planner: str = DEFAULT_PLANNER, jobs: int = 1,
                 tolerance: float = DEFAULT_TOLERANCE) -> None:
        check_method(method)
        if not hypotheses:
            raise RecognitionError('empty hypothesis goal set Ψ')
        self.task = task
        self.hypotheses = tuple(hypotheses)
        self.beta = check_beta(beta)
        self.method = method
        self.oracle: ExactCosts | FastCosts | LandmarkScores = (
            ExactCosts(task, limits, cache, planner=planner, jobs=jobs, tolerance=tolerance,
                       beta=self.beta) if method == 'exact'
            else LandmarkScores(task) if method == 'landmarks' else FastCosts(task))
        self._observed: list[Observed] = []

    @property
    def observed(self) -> tuple[Observed, ...]:
        """θ as the ground operators that explain each observation (none: no such action)."""
        return tuple(self._observed)

    def reset(self, observations: Sequence[Observation] = ()) -> None:
        """Start again from θ = ``observations`` (cached costs of shared prefixes stay)."""
        self._observed = list(observation_operators(self.task, observations))

    def with_hypotheses(self, hypotheses: Sequence[Hypothesis]) -> None:
        """Replace Ψ (costs of goals seen before stay cached)."""
        if not hypotheses:
            raise RecognitionError('empty hypothesis goal set Ψ')
        self.hypotheses = tuple(hypotheses)

    def extend(self, obs: Observation) -> None:
        """Add one observation to θ (the posterior is computed on demand)."""
        self._observed.extend(observation_operators(self.task, [obs]))

    def costs(self, deadline: float | None = None) -> list[CostPair]:
        """<C(G+θ), C(G−θ)> for each goal of Ψ (exact and fast).

        ``deadline`` (``time.monotonic()`` seconds): searches still running then, or
        not started, leave their goals unknown.
        """
        goals = [h.goal for h in self.hypotheses]
        if isinstance(self.oracle, ExactCosts):
            return self.oracle.costs_many(goals, self._observed,
                                          [h.prior for h in self.hypotheses], deadline)
        if isinstance(self.oracle, LandmarkScores):
            raise RecognitionError('the landmarks method computes no costs')
        return self.oracle.costs_many(goals, self._observed)

    def close(self) -> None:
        """Stop the oracle's worker processes, if any."""
        if isinstance(self.oracle, ExactCosts):
            self.oracle.close()

    def posterior(self, idle: int = 0, state: State | None = None,
                  deadline: float | None = None) -> tuple[GoalPosterior, ...]:
        """Θ after the current θ, in the order of Ψ.

        ``idle``: steps the human has been seen doing nothing since θ, in ``state`` (the
        believed state). Waiting is an observation too: each idle step is a NOOP of unit
        cost that an optimal plan for a goal not yet achieved in ``state`` does not contain,
        so C(G+θ) of such a goal grows by ``idle``; a goal achieved in ``state`` needs no
        further action and waiting costs it nothing. ``deadline``: as ``costs``'.
        """
        if len(self.hypotheses) == 1 and not self._observed and idle <= 0:
            return self._certain()
        if isinstance(self.oracle, LandmarkScores):
            return self._landmark_posterior(idle, state)
        costs = self.costs(deadline)
        if idle > 0:
            state = self.task.init if state is None else state
            costs = [c if self.task.satisfies(h.goal, state)
                     else dataclasses.replace(c, plus=c.plus + idle)
                     for h, c in zip(self.hypotheses, costs, strict=True)]
        return goal_posterior([h.goal for h in self.hypotheses], costs,
                              [h.prior for h in self.hypotheses], self.beta)

    def _landmark_posterior(self, idle: int, state: State | None) -> tuple[GoalPosterior, ...]:
        goals = [h.goal for h in self.hypotheses]
        scores = self.oracle.scores(goals, self._observed)  # type: ignore[union-attr]
        state = self.task.init if state is None else state
        waits = [0 if idle <= 0 or self.task.satisfies(g, state) else idle for g in goals]
        return landmark_posterior(goals, scores, [h.prior for h in self.hypotheses],
                                  len(self._observed), self.beta, waits)

    def _certain(self) -> tuple[GoalPosterior, ...]:
        """Ψ = {G}, θ empty: P(G | θ) = 1 if G can be reached at all, with no search.

        Reachability is the delete relaxation's (a goal it reaches but no plan does has
        no predicted plans); the costs are not computed (NaN).
        """
        (hyp,) = self.hypotheses
        masks = self.task.goal_masks(hyp.goal)
        table = RelaxedCosts(self.task, 'max', 1).table(self.task.init) if masks else []
        if masks is None or hyp.prior <= 0 or any(
                table[i] == math.inf for i in indices(masks[0] & ~self.task.init)):
            raise RecognitionError(f'no goal of Ψ explains the observations: {hyp.name} '
                                   'cannot be reached')
        return (GoalPosterior(hyp.goal, hyp.prior, 1.0, 1.0, math.nan, math.nan),)
