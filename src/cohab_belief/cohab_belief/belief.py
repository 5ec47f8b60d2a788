"""The belief component (section 2.1): bel(α, φ), goal(α, φ), Ψ_α and observation progression.

For each human α the robot instantiates π_α = <O_α, I_α, G_α>: I_α = {φ | bel(α, φ)},
G_α = {φ | goal(α, φ)}, and O_α the objects mentioned in I_α ∪ G_α (typed as declared).
Observed actions advance the believed state with δ in the order of their clock steps.

The step rule (README, "Observations on the clock"; docs/closed_loop.md, "The step clock"):
an observation's ``step`` is the clock step the human acted in. Steps without an observation
are steps he waited (or failed): gaps are allowed, apply nothing and are never waited for.
The believed state is δ applied to the observations in step order, one not applicable where
it falls skipped: it stays pending while an observation of an earlier step may still arrive
and make it apply (else it is rejected at once). Within the REORDER_WINDOW steps before the
newest accepted one the arrival order does not matter: an observation of an earlier step is
put in its place and the later ones are applied again after it. Past the window a step is
closed: a new observation for it is rejected as late, a pending one left there is rejected.
A step already holding an observation takes no other: the same action again is a duplicate
(ignored), another one a conflict (rejected; a pending one gives way to one that applies). A
step more than MAX_STEP_GAP after the belief's is rejected. Step 0 means unstamped: the step
after the newest one, applied or rejected at once.
"""

from __future__ import annotations

import bisect
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from cohab_core.errors import BeliefModelError, clipped
from cohab_core.human import BeliefSnapshot, Hypothesis, Observation, check_action
from cohab_core.names import load_agent
from cohab_core.pddl import Domain, Problem, ground
from cohab_core.scenario import AgentSpec, Scenario
from cohab_core.task import Fact, Goal, GroundTask, State
from cohab_core.transition import apply, unmet_preconditions

from .hypotheses import extend_goal, load_hypotheses, priors

REORDER_WINDOW = 100
"""Steps before the newest accepted one in which an observation may still arrive in any order."""

MAX_STEP_GAP = 1_000_000
"""Steps an observation may lie after the belief's step: the longest episode of the step clock."""

REJECTIONS_KEPT = 1000
"""Rejected observations a belief remembers in ``rejected`` (the newest)."""

ACCEPTED, PENDING, DUPLICATE = 'accepted', 'pending', 'duplicate'
NOT_APPLICABLE, CONFLICT, LATE, AHEAD = 'not applicable', 'conflict', 'late', 'ahead'
OUTCOMES = (ACCEPTED, PENDING, DUPLICATE, NOT_APPLICABLE, CONFLICT, LATE, AHEAD)
"""What ``HumanBelief.observe`` can do with an observation (``ObservationResult.outcome``)."""


@dataclass(frozen=True, slots=True)
class Rejection:
    """An observation the belief did not apply, and why."""

    observation: Observation
    reason: str


@dataclass(frozen=True, slots=True)
class ObservationResult:
    """What ``HumanBelief.observe`` did with one observation, and to the others in the window.

    ``outcome`` is one of OUTCOMES: applied in its place (``accepted``); not applicable but
    kept in the window, where an observation of an earlier step may still make it apply
    (``pending``); or not applied: ``duplicate``, ``not applicable``, ``conflict``, ``late``,
    ``ahead`` (its step is more than MAX_STEP_GAP after the belief's).
    ``step`` is the clock step it was taken at. Put before later observations, it may apply
    pending ones (``applied``) or leave applied ones not applicable, pending again
    (``withdrawn``); pending ones leave the window unapplied (``dropped``, rejected) when it
    moves past them or when an observation of their step that applies replaces them.
    """

    outcome: str
    reason: str = ''
    step: int = 0
    applied: tuple[Observation, ...] = ()
    withdrawn: tuple[Observation, ...] = ()
    dropped: tuple[Rejection, ...] = ()

    @property
    def accepted(self) -> bool:
        """Whether the observation is applied."""
        return self.outcome == ACCEPTED

    @property
    def duplicate(self) -> bool:
        """Whether it re-sent an observation already held for its step."""
        return self.outcome == DUPLICATE

    @property
    def pending(self) -> bool:
        """Whether it waits in the window for an earlier step."""
        return self.outcome == PENDING


@dataclass
class HumanBelief:
    """The robot's model of one human α: task, believed state, Ψ_α, observations.

    ``observations`` are the accepted ones in increasing step order and ``state`` is δ
    applied to them from the initial state; ``pending`` are the observations of the window
    not applicable where they fall (the step rule: module docstring).
    """

    agent: str
    problem: Problem
    objects: dict[str, str]
    task: GroundTask
    hypotheses: tuple[Hypothesis, ...]
    priority: float = 1.0
    zero_conflict: bool = False
    state: State = 0
    observations: list[Observation] = field(default_factory=list)
    rejected: deque[Rejection] = field(default_factory=lambda: deque(maxlen=REJECTIONS_KEPT))
    # The window: steps up to _closed are final (_closed_count accepted observations, leading
    # to _closed_state); _open holds the observations of later steps, _steps their steps in
    # order, _after the state after each accepted one, _pending the steps of the others.
    _closed: int = field(default=0, repr=False)
    _closed_count: int = field(default=0, repr=False)
    _closed_state: State = field(default=0, repr=False)
    _open: dict[int, Observation] = field(default_factory=dict, repr=False)
    _steps: list[int] = field(default_factory=list, repr=False)
    _after: dict[int, State] = field(default_factory=dict, repr=False)
    _pending: set[int] = field(default_factory=set, repr=False)
    heard_step: int = 0
    """The newest clock step of an observation received, applied or not (0: none)."""

    def __post_init__(self) -> None:
        if not self.state:
            self.state = self.task.init
        self._closed_state = self.state

    @property
    def believed_goal(self) -> Goal:
        """G_α."""
        return self.task.goal

    @property
    def step(self) -> int:
        """Clock step of the believed state: that of the last accepted observation (0: none).

        The origin step of predictions. Observations are stamped with the shared step clock
        (module docstring); without stamps it is the number of accepted observations.
        """
        return self.observations[-1].step if self.observations else 0

    @property
    def pending(self) -> list[Observation]:
        """Observations of the window not applicable where they fall, in step order."""
        return [self._open[t] for t in self._steps if t in self._pending]

    def believed_facts(self) -> list[Fact]:
        """The believed current state as fluent facts (statics left out)."""
        return self.task.facts_of(self.state)

    def snapshot(self) -> BeliefSnapshot:
        """The believed state, Ψ and observations as the BeliefState message carries them."""
        return BeliefSnapshot(self.agent, tuple(self.believed_facts()), self.hypotheses,
                              tuple(self.observations), self.step,
                              max(self.heard_step, self.step))

    def check(self, obs: Observation) -> None:
        """Raise BeliefModelError if the observation is malformed for this human's domain."""
        where = f'observation {clipped(obs.label)} of {clipped(repr(obs.agent))}'
        if obs.agent != self.agent:
            raise BeliefModelError(f'{where}: belief is about {self.agent!r}')
        if obs.step < 0:
            raise BeliefModelError(f'{where}: step {obs.step} < 0')
        try:
            check_action(self.problem, obs)
        except BeliefModelError as err:
            raise BeliefModelError(f'{where}: {clipped(err.reason)}') from None

    def observe(self, obs: Observation) -> ObservationResult:
        """Put an observed action in its place on the step clock (δ of section 2.1).

        Malformed observations (``check``) raise BeliefModelError and change nothing; the
        module docstring has the step rule, ObservationResult says what happened.
        """
        self.check(obs)
        if obs.step == 0:
            return self._observe_next(obs)
        step = obs.step
        if step <= self.step + MAX_STEP_GAP:
            self.heard_step = max(self.heard_step, step)
        if step > self.step + MAX_STEP_GAP:
            return self._reject(obs, AHEAD, f'more than {MAX_STEP_GAP} steps after the '
                                            f"belief's step {self.step} (the longest episode of "
                                            'the step clock)')
        held = self._held(step)
        if held is not None and (held.action, held.args) == (obs.action, obs.args):
            return ObservationResult(DUPLICATE, f'duplicate of step {step}', step)
        replaced = None
        if held is not None:
            if step not in self._pending or not self._applicable(obs, self._before(step)):
                return self._reject(obs, CONFLICT, f'step {step} already holds {held.label}')
            replaced = Rejection(held, f'step {step}: replaced by {obs.label}, which applies')
            self.rejected.append(replaced)
        elif step <= self._closed:
            return self._reject(obs, LATE, f'step {step} arrived after the window closed it '
                                           f'({REORDER_WINDOW} steps before step {self.step})')
        elif step > self.step + REORDER_WINDOW and not self._applicable(obs, self.state):
            return self._reject(obs, NOT_APPLICABLE, self._why_not(obs, self.state))
        last = not self._steps or step >= self._steps[-1]  # nothing after it to re-apply
        was_pending = set() if last else set(self._pending) - {step}
        was_accepted = set() if last else set(self._after)
        if held is None:
            bisect.insort(self._steps, step)
        self._open[step] = obs
        self._refold(step, self.state if last else None)
        if step in self._pending and not self._may_change(step):
            result = self._reject(obs, NOT_APPLICABLE, self._why_not(obs, self._before(step)))
            self._drop(step)
        elif step in self._pending:
            result = ObservationResult(PENDING, f'{self._why_not(obs, self._before(step))}; '
                                                f'kept in case an earlier step arrives', step)
        else:
            result = ObservationResult(ACCEPTED, '', step)
        applied = tuple(self._open[t] for t in sorted(was_pending - self._pending))
        withdrawn = tuple(self._open[t] for t in sorted(was_accepted & self._pending))
        dropped = (replaced,) if replaced else ()
        return ObservationResult(result.outcome, result.reason, step, applied, withdrawn,
                                 dropped + self._close())

    def reset(self) -> None:
        """Forget all observations: back to the believed initial state."""
        self.state = self._closed_state = self.task.init
        self.observations.clear()
        self.rejected.clear()
        self.heard_step = 0
        self._closed = self._closed_count = 0
        self._open.clear()
        self._steps.clear()
        self._after.clear()
        self._pending.clear()

    # -- the window ---------------------------------------------------------------------------
    def _observe_next(self, obs: Observation) -> ObservationResult:
        """An unstamped observation: the step after the newest one, applied or rejected now."""
        step = max(self._closed, self._steps[-1] if self._steps else 0) + 1
        stamped = Observation(obs.agent, obs.action, obs.args, step)
        if not self._applicable(stamped, self.state):
            return self._reject(stamped, NOT_APPLICABLE, self._why_not(stamped, self.state))
        self._steps.append(step)
        self._open[step] = stamped
        self._refold(step, self.state)
        return ObservationResult(ACCEPTED, '', step, dropped=self._close())

    def _held(self, step: int) -> Observation | None:
        """The observation held for a step (accepted or pending), if any."""
        if step in self._open:
            return self._open[step]
        if step > self._closed:
            return None
        accepted = self.observations
        i = bisect.bisect_left(accepted, step, 0, self._closed_count, key=lambda o: o.step)
        return accepted[i] if i < self._closed_count and accepted[i].step == step else None

    def _before(self, step: int) -> State:
        """The believed state before ``step``: after the last accepted observation before it."""
        for t in reversed(self._steps[:bisect.bisect_left(self._steps, step)]):
            if t in self._after:
                return self._after[t]
        return self._closed_state

    def _refold(self, start: int, before: State | None = None) -> None:
        """Apply the window's observations in step order again, from step ``start`` on.

        ``before`` is the believed state before ``start`` when the caller knows it.
        """
        state = self._before(start) if before is None else before
        later = self._steps[bisect.bisect_left(self._steps, start):]
        for t in later:
            obs = self._open[t]
            after = self._apply(obs, state)
            if after is not None:
                state = self._after[t] = after
                self._pending.discard(t)
            else:
                self._after.pop(t, None)
                self._pending.add(t)
        self.state = state
        if later == [start] and start in self._after:
            self.observations.append(self._open[start])
        elif later != [start]:
            self.observations[self._closed_count:] = [
                self._open[t] for t in self._steps if t in self._after]

    def _may_change(self, step: int) -> bool:
        """Whether an observation may still arrive for a step of the window before ``step``."""
        return any(t not in self._open for t in range(self._closed + 1, step))

    def _drop(self, step: int) -> None:
        """Take a pending observation out of the window."""
        del self._open[step]
        self._steps.remove(step)
        self._pending.discard(step)

    def _close(self) -> tuple[Rejection, ...]:
        """Close the steps more than REORDER_WINDOW before the believed state's step."""
        limit = self.step - REORDER_WINDOW
        expired = []
        while self._steps and self._steps[0] <= limit:
            t = self._steps.pop(0)
            obs = self._open.pop(t)
            if t in self._pending:
                self._pending.discard(t)
                rejection = Rejection(obs, f'{self._why_not(obs, self._before(t))}; no earlier '
                                           f'step made it apply within {REORDER_WINDOW} steps')
                self.rejected.append(rejection)
                expired.append(rejection)
            else:
                self._closed_state = self._after.pop(t)
                self._closed_count += 1
        self._closed = max(self._closed, limit)
        return tuple(expired)

    def _apply(self, obs: Observation, state: State) -> State | None:
        """The believed state after ``obs`` (its first applicable variant), or None."""
        return apply(state, self.task.variants(obs.action, obs.args))

    def _applicable(self, obs: Observation, state: State) -> bool:
        return self._apply(obs, state) is not None

    def _why_not(self, obs: Observation, state: State) -> str:
        op = self.task.operator(obs.action, obs.args, state)
        if op is None:
            return f'{obs.label} can never apply from the believed initial state'
        return 'not applicable in the believed state: unmet ' + ', '.join(
            str(m) for m in unmet_preconditions(self.task, op, state))

    def _reject(self, obs: Observation, outcome: str, reason: str) -> ObservationResult:
        self.rejected.append(Rejection(obs, reason))
        return ObservationResult(outcome, reason, obs.step)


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


def load_beliefs(scenario: Scenario,
                 progress: Callable[[str], None] | None = None) -> dict[str, HumanBelief]:
    """One HumanBelief per human of a scenario, keyed by agent name.

    ``progress`` is told of each human's task as it is read and grounded.
    """
    beliefs = {}
    for spec in scenario.humans:
        if progress is not None:
            progress(f'{spec.agent}: reading and grounding his task')
        files = load_agent(spec, scenario)
        beliefs[spec.agent] = human_belief(files.domain, files.problem, spec)
    return beliefs
