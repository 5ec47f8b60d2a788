"""Recognition, prediction and profiles for one human in one call (sections 2.2, 2.3).

The recognition node, the ``plan`` CLI and the tests build the pipelines of a scenario's
humans with ``scenario_pipelines``; only the settings' source differs (node parameters,
the scenario's ``parameters``)::

    scenario = load_scenario('usar')
    beliefs = load_beliefs(scenario)
    pipelines = scenario_pipelines(scenario, RecognitionSettings.of_scenario(scenario), beliefs)
    belief = beliefs['commander']
    out = pipelines['commander'].run(belief.hypotheses, belief.observations,
                                     belief.believed_facts(), belief.step)
    out.posterior      # GoalPosterior per goal of Ψ (order of Ψ); out.ranked() best first
    out.predictions    # GoalPrediction per goal: weighted predicted plans from "now"
    out.profiles       # ProfileSet, origin_step = the belief's step

The posterior comes from θ = ``observations``; the predictions start from the believed
state (facts), which the belief node publishes and a reset or a corrected observation
changes. Without one (benchmark files) it is θ applied from the initial state, and the
origin step the number of observations.

``run`` is incremental: when ``observations`` extends the previous call's list it reuses
the costs of the shared prefix (and every cached search, h_max table and prediction);
any other list restarts from it, still reusing what it shares. A pipeline given a ``stop``
event is interruptible: once it is set, for good, any search ``run`` still has to do raises
SearchInterruptedError at its first check (``search``).
"""

from __future__ import annotations

import dataclasses
import threading
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from cohab_belief.belief import HumanBelief, load_beliefs
from cohab_core.errors import BeliefModelError, RecognitionError
from cohab_core.human import Hypothesis, Observation
from cohab_core.prediction import PredictedPlan
from cohab_core.profile import ProfileSet
from cohab_core.scenario import ResourceSpec, Scenario
from cohab_core.search import DEFAULT_LIMITS, HmaxCache, SearchLimits, SearchResult
from cohab_core.task import Fact, Goal, GroundTask, State

from .compile import follow, observation_operators
from .costs import (
    DEFAULT_PLANNER,
    DEFAULT_TOLERANCE,
    FD_HEURISTIC,
    ExactCosts,
    Probing,
    check_jobs,
    check_planner,
    check_tolerance,
)
from .prediction import (
    DEFAULT_LIKELIHOOD,
    Continuations,
    GoalPrediction,
    Progress,
    check_likelihood,
    check_max_plans,
    predict,
    published,
)
from .profiles import resource_profiles
from .recognizer import GoalPosterior, Recognizer, check_beta, check_method

DEFAULT_MAX_PLANS = 8
DEFAULT_PLAUSIBILITY = 0.2
MAX_EXACT_OBSERVATIONS = 1000
"""Most observations the exact method takes (``RecognitionPipeline.run``)."""
MAX_PLAN_STEPS = 200
"""Most actions of a published predicted plan when there are no profiles to cap it."""
SETTINGS = ('method', 'beta', 'max_plans_per_goal', 'likelihood', 'planner', 'jobs',
            'search_seconds', 'plausibility')
"""The recognition settings a scenario's ``parameters`` or the node's parameters name."""
UNSET: dict[str, object] = {'method': '', 'beta': 0.0, 'max_plans_per_goal': 0,
                            'likelihood': '', 'planner': '', 'jobs': 0, 'search_seconds': 0.0,
                            'plausibility': -1.0}
"""The value of each of SETTINGS that means "not given" (recognition_node's defaults): the
scenario's ``parameters`` then decide, else RecognitionSettings' defaults."""
SETTING_TEXTS = {
    'method': 'goal posterior: exact (optimal plans with and without the observations), fast '
              '(plan-graph cost estimates) or landmarks (fact landmarks, Pereira et al. 2017)',
    'beta': 'rationality beta > 0 of the cost-gap likelihood (section 2.2.2)',
    'max_plans_per_goal': 'most predicted plans per goal that the profiles average over',
    'likelihood': 'weight of each predicted plan of a goal (spread, goal, length)',
    'planner': 'search backend of the exact method: auto (in-process, Fast Downward past a '
               'node budget), internal, fd',
    'jobs': 'goals searched in parallel (worker processes)',
    'search_seconds': 'time limit of one search; past it the goal is unknown',
    'plausibility': 'goals with a posterior below this fraction of the most likely goal are '
                    'not predicted (their plans leave the profiles); 0 = every goal'}
"""What each of SETTINGS is (the recognition node's parameter descriptions)."""


def check_plausibility(value: object) -> float:
    """``plausibility`` as a float in [0, 1]; RecognitionError otherwise."""
    if (isinstance(value, bool) or not isinstance(value, int | float)
            or not 0.0 <= value <= 1.0):
        raise RecognitionError(f'plausibility must be a number in [0, 1], got {value!r}')
    return float(value)


@dataclass(frozen=True, slots=True)
class RecognitionSettings:
    """How a pipeline recognises: cost method, β of P(θ|G), plans per goal, l(π), search.

    ``planner``: the search backend of the exact method (``costs.PLANNERS``); ``jobs``:
    goals worked on in parallel (1..``costs.MAX_JOBS``); ``search_seconds``: the time limit
    of one search, past which its cost is unknown (``recognizer``); ``plausibility``: the
    plausible goals are those whose posterior is at least this fraction of the most likely
    goal's (``plausible``): only their plans are predicted and enter the profiles;
    ``tolerance``: the exact method's posterior tolerance (``costs.ExactCosts.costs_many``;
    0: none; not a node or scenario parameter).
    """

    method: str = 'exact'
    beta: float = 1.0
    max_plans_per_goal: int = DEFAULT_MAX_PLANS
    likelihood: str = DEFAULT_LIKELIHOOD
    planner: str = DEFAULT_PLANNER
    jobs: int = 1
    search_seconds: float = DEFAULT_LIMITS.max_seconds
    plausibility: float = DEFAULT_PLAUSIBILITY
    tolerance: float = DEFAULT_TOLERANCE

    def __post_init__(self) -> None:
        check_method(self.method)
        check_tolerance(self.tolerance)
        check_likelihood(self.likelihood)
        check_planner(self.planner)
        check_jobs(self.jobs)
        object.__setattr__(self, 'max_plans_per_goal',
                           int(check_max_plans(self.max_plans_per_goal)))
        object.__setattr__(self, 'beta', check_beta(self.beta))
        if isinstance(self.search_seconds, bool) or not isinstance(self.search_seconds,
                                                                   int | float):
            raise RecognitionError(f'search_seconds must be a number, got '
                                   f'{self.search_seconds!r}')
        object.__setattr__(self, 'search_seconds', float(self.search_seconds))
        SearchLimits(max_seconds=self.search_seconds)  # checks the range
        object.__setattr__(self, 'plausibility', check_plausibility(self.plausibility))

    @property
    def limits(self) -> SearchLimits:
        """The limits of one search."""
        return SearchLimits(DEFAULT_LIMITS.max_nodes, self.search_seconds)

    @classmethod
    def of_scenario(cls, scenario: Scenario, **overrides: object) -> RecognitionSettings:
        """The SETTINGS a scenario's ``parameters`` give, then ``overrides``; others default."""
        given = {k: v for k, v in scenario.parameters.items() if k in SETTINGS}
        try:
            cls(**given)
        except (RecognitionError, TypeError, ValueError) as err:
            raise RecognitionError(f'parameters: {getattr(err, "reason", err)}',
                                   str(scenario.path)) from None
        return cls(**{**given, **overrides})


DEFAULT_SETTINGS = RecognitionSettings()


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

    def published_plans(self, max_plans_per_goal: int) -> tuple[PredictedPlan, ...]:
        """The predicted plans published (``prediction.published``).

        At most ``max_plans_per_goal`` × |predictions| of them, each capped at the profiles'
        length, or at MAX_PLAN_STEPS actions.
        """
        return published(self.agent, self.profiles.origin_step, self.predictions,
                         max_plans=max_plans_per_goal * len(self.predictions),
                         max_steps=min(self.profiles.length or MAX_PLAN_STEPS, MAX_PLAN_STEPS))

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

    def __init__(self, task: GroundTask, resources: ResourceSpec, agent: str,
                 settings: RecognitionSettings = DEFAULT_SETTINGS, *, priority: float = 1.0,
                 zero_conflict: bool = False, stop: threading.Event | None = None) -> None:
        if not 0.0 <= priority <= 1.0:
            raise RecognitionError(f'priority must be in [0, 1], got {priority!r}')
        self.task = task
        self.resources = resources
        self.agent = agent
        self.settings = settings
        self.limits = dataclasses.replace(settings.limits, stop=stop)
        """The limits of each search, with the ``stop`` event."""
        self.priority = float(priority)
        self.zero_conflict = bool(zero_conflict)
        self._cache = HmaxCache(task)
        self._memo: dict[tuple, Continuations] = {}
        self._probing = Probing()  # what ``auto`` learns of the prediction searches
        self._previous: dict[Goal, Continuations] = {}  # each goal's latest prediction
        self._recognizers: dict[str, Recognizer] = {}
        self._last: dict[str, list[tuple[str, tuple[str, ...]]]] = {}

    def close(self) -> None:
        """Stop the worker processes of parallel searches, if any (``jobs`` > 1)."""
        for rec in self._recognizers.values():
            rec.close()

    def run(self, hypotheses: Sequence[Hypothesis], observations: Sequence[Observation],
            state: Iterable[Fact] | None = None, step: int | None = None,
            idle: int = 0, deadline: float | None = None,
            progress: Progress | None = None) -> RecognitionOutput:
        """Posterior over Ψ after θ = ``observations``; plans and profiles from ``state``.

        ``state``: the believed current state as facts (default: θ applied from the
        initial state); ``step``: its clock step (default: the number of observations);
        ``idle``: clock steps the human has since been seen waiting (``Recognizer.posterior``).
        The profiles' origin is ``step + idle``: the predicted plans start now, from the
        believed state. ``deadline`` (``time.monotonic()`` seconds): searches still to
        run then leave their goals unknown and their predictions empty. ``progress`` is
        told of each stage (one line each).

        The exact method takes at most MAX_EXACT_OBSERVATIONS observations: past them the
        posterior is the landmarks method's (``RecognitionOutput.method`` says so), and
        without a believed state the predictions start where θ leads when each
        observation is applied where it applies (the others skipped).
        """
        if idle < 0:
            raise RecognitionError(f'idle = {idle} must be >= 0')
        start = time.perf_counter()
        believed = None if state is None else task_state(self.task, state)
        hypotheses = tuple(hypotheses)
        if not hypotheses:
            raise RecognitionError('empty hypothesis goal set Ψ')
        for obs in observations:
            if obs.agent and obs.agent != self.agent:
                raise RecognitionError(f'observation {obs.label} is of {obs.agent!r}, '
                                       f'this pipeline recognises {self.agent!r}')
        settings = self.settings
        method = settings.method
        if method == 'exact' and len(observations) > MAX_EXACT_OBSERVATIONS:
            method = 'landmarks'
            if believed is None:
                believed = follow(self.task, observation_operators(self.task, observations),
                                  skip=True)[-1]
        say = progress if progress is not None else (lambda _: None)
        say(f'{self.agent}: recognising {len(hypotheses)} goal(s) from '
            f'{len(observations)} observation(s), method {method}')
        rec = self._recognizer_for(method, hypotheses, observations)
        posterior = rec.posterior(idle, believed, deadline)
        if len(self._memo) > 10_000:
            self._memo.clear()
        follow_on = settings.planner in FD_HEURISTIC or not self._probing.on
        say(f'{self.agent}: predicting the plans of {len(posterior)} goal(s)')
        predictions = predict(self.task, [g.goal for g in posterior],
                              plausible([g.posterior for g in posterior],
                                        settings.plausibility), rec.observed,
                              max_plans=settings.max_plans_per_goal,
                              likelihood=settings.likelihood, limits=self.limits,
                              cache=self._cache, memo=self._memo, state=believed,
                              planner=settings.planner, deadline=deadline,
                              progress=None if progress is None else
                              (lambda text: say(f'{self.agent}: {text}')),
                              probing=self._probing, previous=self._previous,
                              follow=follow_on, known=self._known(rec) if follow_on else None,
                              jobs=settings.jobs if follow_on else 1)
        origin = (len(observations) if step is None else int(step)) + idle
        profiles = resource_profiles(self.task, self.resources, self.agent, predictions,
                                     origin, priority=self.priority,
                                     zero_conflict=self.zero_conflict)
        return RecognitionOutput(self.agent, posterior, predictions, profiles,
                                 len(observations), method, settings.beta,
                                 time.perf_counter() - start)

    @staticmethod
    def _known(rec: Recognizer) -> Mapping[Goal, SearchResult] | None:
        """The exact method's optimal searches from the initial state (C*), if any."""
        oracle = rec.oracle
        return oracle.optimal_found if isinstance(oracle, ExactCosts) else None

    def _recognizer_for(self, method: str, hypotheses: tuple[Hypothesis, ...],
                        observations: Sequence[Observation]) -> Recognizer:
        """The recognizer of ``method``, brought to θ = ``observations`` (incrementally)."""
        labels = [(o.action, o.args) for o in observations]
        rec = self._recognizers.get(method)
        settings = self.settings
        if rec is None:
            rec = self._recognizers[method] = Recognizer(
                self.task, hypotheses, beta=settings.beta, method=method,
                limits=self.limits, cache=self._cache, planner=settings.planner,
                jobs=settings.jobs, tolerance=settings.tolerance)
            rec.reset(observations)
        else:
            if rec.hypotheses != hypotheses:
                rec.with_hypotheses(hypotheses)
            last = self._last.get(method, [])
            if labels[:len(last)] == last:
                for obs in observations[len(last):]:
                    rec.extend(obs)
            else:
                rec.reset(observations)
        self._last[method] = labels
        return rec


def plausible(posteriors: Sequence[float], ratio: float) -> list[float]:
    """The posterior restricted to the plausible goals, renormalised.

    A goal is plausible when its posterior is at least ``ratio`` times the largest one
    (ratio 0: every goal). The others are the goals θ and the human's idling all but rule
    out: left in, a goal of posterior 0.01 still predicts a use of the resource "from now
    on" at every re-plan, and since waiting costs the robot nothing it waits for that use
    to pass, again and again (docs/closed_loop.md).
    """
    top = max(posteriors, default=0.0)
    if ratio <= 0.0 or top <= 0.0:
        return list(posteriors)
    kept = [p if p >= ratio * top else 0.0 for p in posteriors]
    total = sum(kept)
    return [p / total for p in kept]


def task_state(task: GroundTask, facts: Iterable[Fact]) -> State:
    """The task's state of believed facts; statics that hold are skipped, others refused."""
    try:
        return task.state_of(f for f in facts if f not in task.static)
    except BeliefModelError as err:
        raise RecognitionError(f'believed state: {err.reason} '
                               '(nor a static fact that holds)') from None


def scenario_pipelines(scenario: Scenario, settings: RecognitionSettings,
                       beliefs: Mapping[str, HumanBelief] | None = None,
                       stop: threading.Event | None = None,
                       ) -> dict[str, RecognitionPipeline]:
    """One pipeline per human of a scenario, keyed by agent, in the order of ``humans``.

    Each runs on the human's task from ``beliefs`` (default: ``load_beliefs(scenario)``)
    with the scenario's Λ and Γ and his entry's priority and zero_conflict; ``stop``
    interrupts them all.
    """
    beliefs = load_beliefs(scenario) if beliefs is None else beliefs
    return {h.agent: RecognitionPipeline(beliefs[h.agent].task, scenario.resources, h.agent,
                                         settings, priority=h.priority,
                                         zero_conflict=h.zero_conflict, stop=stop)
            for h in scenario.humans}


def close_all(pipelines: Mapping[str, RecognitionPipeline]) -> None:
    """Close every pipeline (their worker processes end)."""
    for pipeline in pipelines.values():
        pipeline.close()
