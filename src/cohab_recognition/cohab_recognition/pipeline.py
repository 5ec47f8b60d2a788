"""Recognition, prediction and profiles for one human in one call (sections 2.2, 2.3).

The entry the recognition node codes against::

    pipeline, belief = pipeline_from_scenario('usar', 'commander')
    out = pipeline.run(belief.hypotheses, belief.observations)
    out.posterior      # GoalPosterior per goal of Ψ (order of Ψ); out.ranked() best first
    out.predictions    # GoalPrediction per goal: weighted predicted plans from "now"
    out.profiles       # ProfileSet, origin_step = number of observations

``run`` is incremental: when ``observations`` extends the previous call's list it reuses
the costs of the shared prefix (and every cached search, h_max table and prediction);
any other list restarts from it, still reusing what it shares.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from cohab_belief.belief import HumanBelief, Observation, human_belief
from cohab_belief.hypotheses import Hypothesis
from cohab_belief.pddl import load_domain, load_problem
from cohab_belief.profile import ProfileSet
from cohab_belief.scenario import ResourceSpec, Scenario, load_scenario
from cohab_belief.task import GroundTask

from .errors import RecognitionError
from .prediction import (
    DEFAULT_LIKELIHOOD,
    Continuations,
    GoalPrediction,
    check_likelihood,
    check_max_plans,
    predict,
)
from .profiles import resource_profiles
from .recognizer import GoalPosterior, Recognizer, check_beta, check_method
from .search import DEFAULT_LIMITS, HmaxCache, SearchLimits

DEFAULT_MAX_PLANS = 8


@dataclass(frozen=True)
class RecognitionOutput:
    """Everything one update produces for one human."""

    agent: str
    posterior: tuple[GoalPosterior, ...]
    predictions: tuple[GoalPrediction, ...]
    profiles: ProfileSet
    observation_count: int
    method: str
    beta: float
    seconds: float

    def ranked(self) -> list[GoalPosterior]:
        """Goals by decreasing posterior (ties: order of Ψ)."""
        return sorted(self.posterior, key=lambda g: -g.posterior)

    def rank_of(self, goal_text: str) -> int | None:
        """1-based rank of a goal (by name) with ties counted optimistically, None if absent."""
        by_name = {g.name: g for g in self.posterior}
        goal = by_name.get(goal_text)
        if goal is None:
            return None
        return 1 + sum(1 for g in self.posterior if g.posterior > goal.posterior)


class RecognitionPipeline:
    """Goal recognition, plan prediction and resource profiles of one human α."""

    def __init__(self, task: GroundTask, resources: ResourceSpec, agent: str, *,
                 method: str = 'exact', beta: float = 1.0, priority: float = 1.0,
                 zero_conflict: bool = False, max_plans_per_goal: int = DEFAULT_MAX_PLANS,
                 likelihood: str = DEFAULT_LIKELIHOOD,
                 limits: SearchLimits = DEFAULT_LIMITS) -> None:
        self.method = check_method(method)
        self.likelihood = check_likelihood(likelihood)
        if not 0.0 <= priority <= 1.0:
            raise RecognitionError(f'priority must be in [0, 1], got {priority!r}')
        self.max_plans_per_goal = int(check_max_plans(max_plans_per_goal))
        self.task = task
        self.resources = resources
        self.agent = agent
        self.beta = check_beta(beta)
        self.priority = float(priority)
        self.zero_conflict = bool(zero_conflict)
        self.limits = limits
        self._cache = HmaxCache(task)
        self._memo: dict[tuple, Continuations] = {}
        self._recognizer: Recognizer | None = None
        self._last: list[tuple[str, tuple[str, ...]]] = []

    def reset(self) -> None:
        """Forget the observation history (caches stay: they are keyed by content)."""
        self._last = []
        if self._recognizer is not None:
            self._recognizer.reset()

    def run(self, hypotheses: Sequence[Hypothesis],
            observations: Sequence[Observation]) -> RecognitionOutput:
        """Posterior over Ψ, predicted plans and profiles after θ = ``observations``."""
        start = time.perf_counter()
        hypotheses = tuple(hypotheses)
        if not hypotheses:
            raise RecognitionError('empty hypothesis goal set Ψ')
        for obs in observations:
            if obs.agent and obs.agent != self.agent:
                raise RecognitionError(f'observation {obs.label} is of {obs.agent!r}, '
                                       f'this pipeline recognises {self.agent!r}')
        labels = [(o.action, o.args) for o in observations]
        rec = self._recognizer
        if rec is None:
            rec = self._recognizer = Recognizer(self.task, hypotheses, beta=self.beta,
                                                method=self.method, limits=self.limits,
                                                cache=self._cache)
            rec.reset(observations)
        else:
            if rec.hypotheses != hypotheses:
                rec.with_hypotheses(hypotheses)
            if labels[:len(self._last)] == self._last:
                for obs in observations[len(self._last):]:
                    rec.extend(obs)
            else:
                rec.reset(observations)
        self._last = labels
        posterior = rec.posterior()
        if len(self._memo) > 10_000:
            self._memo.clear()
        predictions = predict(self.task, [g.goal for g in posterior],
                              [g.posterior for g in posterior], rec.observed,
                              max_plans=self.max_plans_per_goal, likelihood=self.likelihood,
                              limits=self.limits, cache=self._cache, memo=self._memo)
        profiles = resource_profiles(self.task, self.resources, self.agent, predictions,
                                     len(observations), priority=self.priority,
                                     zero_conflict=self.zero_conflict)
        return RecognitionOutput(self.agent, posterior, predictions, profiles,
                                 len(observations), self.method, self.beta,
                                 time.perf_counter() - start)


def pipeline_from_scenario(scenario: Scenario | str | Path, agent: str,
                           **options: object) -> tuple[RecognitionPipeline, HumanBelief]:
    """A pipeline for one human of a scenario, and that human's belief (task, Ψ, priors).

    ``method`` and ``beta`` default to the scenario's ``parameters``; priority and
    zero_conflict come from the human's entry; ``options`` override any of them.
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    spec = scenario.human(agent)
    domain = load_domain(spec.domain)
    belief = human_belief(domain, load_problem(spec.problem, domain), spec)
    params = scenario.parameters
    settings: dict[str, object] = {
        'method': params.get('method', 'exact'), 'beta': params.get('beta', 1.0),
        'priority': belief.priority, 'zero_conflict': belief.zero_conflict}
    for key in ('max_plans_per_goal', 'likelihood'):
        if key in params:
            settings[key] = params[key]
    settings.update(options)
    return RecognitionPipeline(belief.task, scenario.resources, agent, **settings), belief
