"""The belief component (section 2.1): bel(α, φ), goal(α, φ), Ψ_α and observation progression.

For each human α the robot instantiates π_α = <O_α, I_α, G_α>: I_α = {φ | bel(α, φ)},
G_α = {φ | goal(α, φ)}, and O_α the objects mentioned in I_α ∪ G_α (typed as declared).
Observed actions advance the believed state with δ; an action not applicable in the
believed state is recorded as rejected and the state is left as it was.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from cohab_core.errors import BeliefModelError
from cohab_core.human import BeliefSnapshot, Hypothesis, Observation, check_action
from cohab_core.names import check_agent_problem
from cohab_core.pddl import Domain, Problem, ground, load_domain, load_problem
from cohab_core.scenario import AgentSpec, Scenario
from cohab_core.task import Fact, Goal, GroundTask, State
from cohab_core.validate import unmet_preconditions

from .hypotheses import extend_goal, load_hypotheses, priors


@dataclass(frozen=True, slots=True)
class Rejection:
    """An observation the belief did not apply, and why."""

    observation: Observation
    reason: str


@dataclass(frozen=True, slots=True)
class ObservationResult:
    """What ``HumanBelief.observe`` did with one observation."""

    accepted: bool
    duplicate: bool = False
    reason: str = ''


@dataclass
class HumanBelief:
    """The robot's model of one human α: task, believed state, Ψ_α, observations."""

    agent: str
    problem: Problem
    objects: dict[str, str]
    task: GroundTask
    hypotheses: tuple[Hypothesis, ...]
    priority: float = 1.0
    zero_conflict: bool = False
    state: State = 0
    observations: list[Observation] = field(default_factory=list)
    rejected: list[Rejection] = field(default_factory=list)

    def __post_init__(self) -> None:
        if not self.state:
            self.state = self.task.init

    @property
    def believed_goal(self) -> Goal:
        """G_α."""
        return self.task.goal

    @property
    def step(self) -> int:
        """Clock step of the believed state: that of the last accepted observation (0: none).

        The origin step of predictions. Observations are stamped with the shared step clock
        (README, "The step clock"); without stamps it is the number of accepted observations.
        """
        return self.observations[-1].step if self.observations else 0

    def believed_facts(self) -> list[Fact]:
        """The believed current state as fluent facts (statics left out)."""
        return self.task.facts_of(self.state)

    def snapshot(self) -> BeliefSnapshot:
        """The believed state, Ψ and observations as the BeliefState message carries them."""
        return BeliefSnapshot(self.agent, tuple(self.believed_facts()), self.hypotheses,
                              tuple(self.observations), self.step)

    def check(self, obs: Observation) -> None:
        """Raise BeliefModelError if the observation is malformed for this human's domain."""
        where = f'observation {obs.label} of {obs.agent!r}'
        if obs.agent != self.agent:
            raise BeliefModelError(f'{where}: belief is about {self.agent!r}')
        try:
            check_action(self.problem, obs)
        except BeliefModelError as err:
            raise BeliefModelError(f'{where}: {err.reason}') from None

    def observe(self, obs: Observation) -> ObservationResult:
        """Advance the believed state by an observed action (δ of section 2.1).

        Malformed observations raise BeliefModelError and change nothing. A re-sent
        observation (same step and action as one already accepted) is a duplicate and
        ignored. An action not applicable in the believed state is recorded in
        ``rejected`` and not applied. An accepted observation keeps its clock step when it is
        later than the believed state's; an unstamped one (step 0), or one stamped no later,
        is taken as the next step.
        """
        self.check(obs)
        previous = next((o for o in self.observations if o.step == obs.step), None)
        if obs.step > 0 and previous is not None and \
                (previous.action, previous.args) == (obs.action, obs.args):
            return ObservationResult(False, True, f'duplicate of step {obs.step}')
        op = self.task.operator(obs.action, obs.args)
        if op is None:
            reason = f'{obs.label} can never apply from the believed initial state'
        else:
            missing = unmet_preconditions(self.task, op, self.state)
            reason = ('not applicable in the believed state: unmet ' +
                      ', '.join(str(m) for m in missing)) if missing else ''
        if reason:
            self.rejected.append(Rejection(obs, reason))
            return ObservationResult(False, False, reason)
        self.state = op.apply(self.state)
        step = obs.step if obs.step > self.step else self.step + 1
        self.observations.append(Observation(obs.agent, obs.action, obs.args, step))
        return ObservationResult(True)

    def reset(self) -> None:
        """Forget all observations: back to the believed initial state."""
        self.state = self.task.init
        self.observations.clear()
        self.rejected.clear()


def mentioned_objects(problem: Problem, facts: Sequence[Fact], goal: Goal) -> dict[str, str]:
    """O_α: objects mentioned in I_α ∪ G_α, with their declared types (section 2.1)."""
    out: dict[str, str] = {}
    for fact in (*facts, *(lit.fact for lit in goal)):
        for arg in fact.args:
            if arg not in problem.domain.constants:
                out[arg] = problem.objects[arg]
    return out


def human_belief(domain: Domain, problem: Problem, spec: AgentSpec | None = None) -> HumanBelief:
    """Instantiate π_α from a problem file and build Ψ_α with priors."""
    agent = spec.agent if spec else problem.name
    objects = mentioned_objects(problem, problem.init, problem.goal)
    task = ground(domain, objects, problem.init, problem.goal, agent, problem.metric)
    hspec = spec.hypotheses if spec else None
    if hspec and hspec.file:
        goals = load_hypotheses(hspec.file, problem)
    else:
        goals = extend_goal(task, problem.goal, hspec.filter if hspec else (),
                            hspec.extra if hspec else ())
    weights = priors(goals, hspec.priors if hspec else 'uniform')
    hyps = tuple(Hypothesis(g, p) for g, p in zip(goals, weights, strict=True))
    return HumanBelief(agent, problem, objects, task, hyps,
                       spec.priority if spec else 1.0, spec.zero_conflict if spec else False)


def load_beliefs(scenario: Scenario) -> dict[str, HumanBelief]:
    """One HumanBelief per human of a scenario, keyed by agent name."""
    beliefs = {}
    for spec in scenario.humans:
        domain = load_domain(spec.domain)
        problem = load_problem(spec.problem, domain)
        check_agent_problem(scenario, spec, problem)
        beliefs[spec.agent] = human_belief(domain, problem, spec)
    return beliefs
