"""Re-planning from where the robot is: the one core of planner_node, plan, sim and eval.

A :class:`Replanner` holds everything the robot's planner keeps between two solves of the
closed loop (docs/closed_loop.md): the robot's latest state and step on the shared clock,
the plan in effect, the resource fluents it found lost and those of resources it has used,
the negotiation ledger (requests asked, answered, granted steps), and the solver state
(:class:`~cohab_planner.solve.Planner`: state graphs reused across solves). Every entry
point builds its problems and plans through it, so they cannot disagree:
``planner_node`` (topics in, topics out), the ``plan`` CLI (one solve from the scenario's
initial state) and the evaluation's closed loop (in-process, step by step).

One rule for the settings (:func:`resolve_settings`): a value the caller gives (node
parameter, command-line option, plan request) wins; otherwise the scenario's
``parameters`` (``behaviour``, ``horizon``); otherwise the behaviour's preset
(``problem.PRESETS``: T = 12, or 20 for opportunism).

Each solve is the problem of section 2.4 from the robot's state at its step: the profiles
rebased onto that step (index 0 = now), the lost and used fluents' profiles 0
(``execution.forget_fluents``), the granted steps' usage 0 (``execution.keep_agreements``).
The choice among optimal plans is lexicographic (README, "Choosing among optimal plans"):

1. the paper's objective, unchanged;
2. acting early: the smallest Σ_t t·[step t is not NOOP] (every encoding's tie-break), so
   that among plans rated equal the one that does its actions soonest, and so reaches the
   goal soonest, wins and waiting is never put first;
3. stability: the plan in effect, shifted to the current step, is kept while it is still a
   plan of the new problem and the solver's plan does not beat it on 1 and 2 (its real
   objective and tie-break, compared exactly: where the solver's rounding of the objective
   prefers a plan that is worse in real terms, the plan in effect stays). A re-plan then
   changes what the robot does only when new information makes the old plan worse.

A resource the robot has locked once (picked up) is never relied on again through the
humans' predictions: its Γ(λ) fluents are *used*, their profiles 0 in every later solve.
That is (9), "every λ is locked at most once", kept over the episode instead of within one
plan (``problem``): without it a re-plan that holds λ may drop it and pick it up again, which
(9) allows across solves, for a demand reward each time.

Negotiation (section 3.3): a plan that asks a human to leave λ free is acted on only once a
human accepted every request it makes; until then, after a refusal, and when the negotiation
problem has no plan (restoring every demanded fluent by T (5a) may be impossible), the plan
in effect is the compromise one. An acceptance binds the human in the granted steps: his
usage of λ is 0 there in every later solve.

Thread safety: one lock guards the state; solves run one at a time under a second lock, so
a node may feed robot states and answers from its executor thread while a worker thread and
a service thread solve.
"""

from __future__ import annotations

import dataclasses
import threading
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from cohab_core.errors import PlanningError
from cohab_core.execution import RobotStatus
from cohab_core.plan import NegotiationRequest, PlanResult, StepInterval
from cohab_core.profile import ProfileSet
from cohab_core.scenario import ResourceSpec
from cohab_core.task import Fact, GroundTask, State

from .execution import (
    PlanInEffect,
    forget_fluents,
    keep_agreements,
    lost_fluents,
    perceived,
    replan_reason,
)
from .negotiation import without_negotiation
from .oracle import plan_violations
from .problem import (
    BEHAVIOURS,
    MAX_HORIZON,
    WEIGHTS,
    PlanningProblem,
    Weights,
    preset,
    task_tables,
)
from .solve import ENCODINGS, Planner, plan_indices, shift_hint, with_plan

MAX_TASKS = 64
"""Robot tasks from a state kept per Replanner (each keeps its state graph for later solves)."""
DEFAULT_BEHAVIOUR = 'compromise'


# -- settings ---------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class PlanSettings:
    """The behaviour, horizon T and weights every solve of a Replanner uses."""

    behaviour: str
    horizon: int
    weights: Weights


def resolve_settings(parameters: Mapping[str, Any] | None = None, *,
                     behaviour: str | None = None, horizon: int | None = None,
                     where: str = '', **weights: float | None) -> PlanSettings:
    """Behaviour, T and weights: the caller's value, else ``parameters``, else the preset.

    ``parameters`` are a scenario's (``behaviour``, ``horizon``); ``where`` names their file
    in errors about them. ``behaviour`` and ``horizon`` None, and ``weights`` None, are not
    given. Raises PlanningError naming what is wrong and whose value it is.
    """
    params = parameters or {}
    unknown = sorted(set(weights) - set(WEIGHTS))
    if unknown:
        raise PlanningError(f'unknown weight(s) {", ".join(unknown)} (known: '
                            f'{", ".join(WEIGHTS)})')
    if behaviour is None:
        behaviour = params.get('behaviour', DEFAULT_BEHAVIOUR)
        if not isinstance(behaviour, str) or behaviour not in BEHAVIOURS:
            raise PlanningError(f'parameters.behaviour: unknown behaviour {behaviour!r} '
                                f'(known: {", ".join(BEHAVIOURS)})', where or None)
    elif behaviour not in BEHAVIOURS:
        raise PlanningError(f'unknown behaviour {behaviour!r} (known: {", ".join(BEHAVIOURS)})')
    if horizon is None:
        horizon = params.get('horizon')
        if horizon is not None and (not isinstance(horizon, int) or isinstance(horizon, bool)
                                    or not 1 <= horizon <= MAX_HORIZON):
            raise PlanningError(f'parameters.horizon: expected an integer in 1..{MAX_HORIZON},'
                                f' got {horizon!r}', where or None)
    elif not isinstance(horizon, int) or isinstance(horizon, bool) or horizon < 1:
        raise PlanningError(f'horizon T = {horizon!r} must be an integer >= 1')
    elif horizon > MAX_HORIZON:
        raise PlanningError(f'horizon T = {horizon} is above the limit {MAX_HORIZON}')
    resolved, T = preset(behaviour, horizon, **weights)
    return PlanSettings(behaviour, T, resolved)


# -- negotiation ledger -----------------------------------------------------------------------
def absolute(request: NegotiationRequest, origin: int) -> NegotiationRequest:
    """A request on plan steps 1..T as the human counts them: absolute clock steps."""
    return dataclasses.replace(request, intervals=tuple(
        StepInterval(origin + i.first, origin + i.last) for i in request.intervals))


def request_key(request: NegotiationRequest) -> tuple:
    """Identity of a request (asked and answered on the same absolute steps)."""
    return (request.resource, request.agent,
            tuple((i.first, i.last) for i in request.intervals))


@dataclass
class NegotiationLedger:
    """Requests asked and answered, the refused resources, the steps humans granted."""

    asked: set[tuple] = field(default_factory=set)
    answered: set[tuple] = field(default_factory=set)
    accepted: set[tuple] = field(default_factory=set)
    refused: set[str] = field(default_factory=set)
    granted: dict[tuple[str, str], set[int]] = field(default_factory=dict)
    """(human, λ) -> absolute steps he agreed to leave λ free."""

    def to_ask(self, requests: Sequence[NegotiationRequest]
               ) -> tuple[list[NegotiationRequest], bool]:
        """The requests to send now, and whether a human accepted every one of them.

        Answered requests are not asked again, nor those for a resource a human refused.
        """
        asked = [r for r in requests
                 if request_key(r) not in self.answered and r.resource not in self.refused]
        self.asked.update(request_key(r) for r in asked)
        return asked, all(request_key(r) in self.accepted for r in requests)

    @property
    def awaiting(self) -> int:
        """Requests asked and not answered yet."""
        return len(self.asked - self.answered)

    def answer(self, request: NegotiationRequest, accepted: bool) -> bool:
        """Record a human's answer to ``request`` (absolute steps); whether it was awaited.

        An answer to a request not asked, or already answered, changes nothing: the topic
        repeats its history to a reader matched late, and a human may answer a repeat.
        """
        key = request_key(request)
        if key not in self.asked or key in self.answered:
            return False
        self.answered.add(key)
        if accepted:
            self.accepted.add(key)
            self.granted.setdefault((request.agent, request.resource), set()).update(
                t for i in request.intervals for t in range(i.first, i.last + 1))
        else:
            self.refused.add(request.resource)
        return True


# -- re-planning ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Replan:
    """One re-plan: the problem solved, the plan to act on, the requests to send."""

    problem: PlanningProblem
    result: PlanResult
    """The plan in effect from now (the compromise one while a request is unanswered)."""
    asked: tuple[NegotiationRequest, ...] = ()
    """Requests to send now, on absolute steps."""
    awaiting: int = 0
    """Requests asked (now or before) that no human has answered yet."""
    kept: bool = False
    """The plan in effect before was kept (stable choice)."""
    fallback: str = ''
    """Why the negotiated plan is not the one acted on ('' if it is, or none was made)."""

    @property
    def origin(self) -> int:
        """The absolute step the plan starts from (its step 0)."""
        return self.problem.profiles.origin_step

    @property
    def summary(self) -> str:
        """One log line: the plan's status, cost, objective and solve time, and why kept."""
        result = self.result
        return (f'plan at step {self.origin}: {result.summary} objective '
                f'{result.objective:.3f} in {result.seconds:.3f} s'
                + (' (plan in effect kept)' if self.kept else '')
                + (f' ({result.reason})' if result.reason else '')
                + (f'; negotiated plan not acted on: {self.fallback}' if self.fallback else ''))


def objective_tolerance(value: float) -> float:
    """How far apart two real objectives may be and still be equal (floating-point sums)."""
    return 1e-9 * max(1.0, abs(value))


def tiebreak(steps: Iterable[object]) -> int:
    """Σ_t t·[step t is not NOOP]: the encodings' second objective (acting early)."""
    return sum(t for t, op in enumerate(steps, start=1) if op is not None)


class Replanner:
    """The robot's planner state across the solves of one episode (module docstring)."""

    def __init__(self, task: GroundTask, resources: ResourceSpec, robot: str,
                 settings: PlanSettings, *, planner: Planner | None = None,
                 encoding: str = 'auto', time_limit: float = 10.0, workers: int = 2) -> None:
        if encoding not in ENCODINGS:
            raise PlanningError(f'unknown encoding {encoding!r} (known: {", ".join(ENCODINGS)})')
        self.task = task
        self.resources = resources
        self.robot = robot
        self.settings = settings
        self.planner = planner or Planner()
        self.encoding = encoding
        self.time_limit = time_limit
        self.workers = workers
        self.negotiation_refused = False
        """The humans refuse to negotiate: negotiation falls back to compromise (3.3)."""
        self._tables = task_tables(task, resources, robot)
        self._lock = threading.Lock()  # the state below
        self._solving = threading.Lock()  # one solve at a time (Planner is not thread-safe)
        self._status: RobotStatus | None = None
        self._state: State | None = None
        self._in_effect: PlanInEffect | None = None
        self._lost: set[Fact] = set()
        self._used: set[Fact] = set()
        self._ledger = NegotiationLedger()
        self._tasks: dict[State, GroundTask] = {}

    # -- state ------------------------------------------------------------------------------
    @property
    def in_effect(self) -> PlanInEffect | None:
        """The plan the robot acts on (None before the first solved plan)."""
        with self._lock:
            return self._in_effect

    @property
    def step(self) -> int | None:
        """The robot's step on the shared clock (None: no robot state yet, open loop)."""
        with self._lock:
            return None if self._status is None else self._status.step

    @property
    def lost(self) -> frozenset[Fact]:
        """ξ fluents a failed action found false, not yet perceived true again."""
        with self._lock:
            return frozenset(self._lost)

    @property
    def used(self) -> frozenset[Fact]:
        """Γ(λ) fluents of every resource the robot has locked."""
        with self._lock:
            return frozenset(self._used)

    @property
    def granted(self) -> dict[tuple[str, str], frozenset[int]]:
        """(human, λ) -> the absolute steps a human agreed to leave λ free."""
        with self._lock:
            return {k: frozenset(v) for k, v in self._ledger.granted.items()}

    @property
    def refused(self) -> frozenset[str]:
        """Resources whose negotiation a human refused."""
        with self._lock:
            return frozenset(self._ledger.refused)

    @property
    def awaiting(self) -> int:
        """Negotiation requests asked that no human has answered yet."""
        with self._lock:
            return self._ledger.awaiting

    def observe(self, status: RobotStatus) -> str:
        """Take the robot's reported state; why it leaves the plan in effect ('' if not).

        Raises BeliefModelError for a state atom that is not a fluent of the robot's task.
        """
        state = self.task.state_of(status.state)
        with self._lock:
            lost = perceived(self._lost, self.task, state)
            self._lost = lost | lost_fluents(self.task, self.resources, status, state)
            held = {lam for lam, i in self._tables.usage_atom.items() if state >> i & 1}
            self._used |= {self.task.facts[i] for i, lam in self._tables.xi.items()
                           if lam in held}
            reason = replan_reason(self._in_effect, self.task, status, state)
            self._status, self._state = status, state
        return reason

    def answer(self, request: NegotiationRequest, accepted: bool) -> bool:
        """A human's answer to a request (absolute steps); whether one was awaited.

        ``NegotiationLedger.answer``: a repeat, or an answer to a request not asked, is ignored.
        """
        with self._lock:
            return self._ledger.answer(request, accepted)

    # -- problems and solves ----------------------------------------------------------------
    def problem(self, profiles: ProfileSet, settings: PlanSettings | None = None
                ) -> PlanningProblem:
        """The problem of the next solve: from the robot's state at its step (module doc).

        Without a robot state (open loop) it starts from the task's initial state at the
        profiles' origin.
        """
        settings = settings or self.settings
        T = settings.horizon
        with self._lock:
            task = self.task
            if self._status is not None:
                task = self._task_from(self._state)
                profiles = profiles.rebased(self._status.step, T + 1)
            profiles = forget_fluents(profiles, self._lost | self._used)
            profiles = keep_agreements(profiles, self._ledger.granted)
            refused = self.negotiation_refused or bool(self._ledger.refused)
        problem = PlanningProblem(task, T, profiles, self.resources, self.robot,
                                  settings.weights, settings.behaviour)
        if problem.weights.negotiate and refused:
            problem = without_negotiation(problem)
        return problem

    def _task_from(self, state: State) -> GroundTask:
        """The task from ``state``: one object per state, so its state graph is reused."""
        if state == self.task.init:
            return self.task
        task = self._tasks.get(state)
        if task is None:
            if len(self._tasks) >= MAX_TASKS:
                self._tasks.pop(next(iter(self._tasks)))
            task = self._tasks[state] = self.task.with_init(state)
        return task

    def solve(self, problem: PlanningProblem) -> PlanResult:
        """One solve of ``problem``, hinted by the plan in effect; the state is not changed."""
        with self._lock:
            hint = None if self._in_effect is None else self._in_effect.result
        with self._solving:
            return self.planner.solve(problem, encoding=self.encoding,
                                      time_limit=self.time_limit, workers=self.workers,
                                      hint=hint)

    def replan(self, profiles: ProfileSet, settings: PlanSettings | None = None) -> Replan:
        """Solve from the robot's state with ``profiles``; the result becomes the plan in effect.

        Stable choice and the negotiation fall-back as the module docstring says.
        """
        problem = self.problem(profiles, settings)
        result = self._stable(problem, self.solve(problem))
        asked: list[NegotiationRequest] = []
        fallback = ''
        if problem.weights.negotiate and not result.solved:
            fallback = f'no negotiated plan ({result.status}: {result.reason})'
        elif problem.weights.negotiate:
            with self._lock:
                asked, agreed = self._ledger.to_ask(
                    [absolute(r, problem.profiles.origin_step) for r in result.requests])
            if not agreed:
                refused = any(r.resource in self.refused for r in result.requests)
                fallback = 'a request was refused' if refused else 'a request is unanswered'
        if fallback:
            problem = without_negotiation(problem)
            result = self._stable(problem, self.solve(problem))
        with self._lock:
            kept = (result.solved and self._in_effect is not None
                    and result.steps == self._shifted_steps(problem))
            if result.solved:
                self._in_effect = PlanInEffect(result, problem.task.init)
            awaiting = self._ledger.awaiting
        return Replan(problem, result, tuple(asked), awaiting, kept, fallback)

    # -- stable choice ----------------------------------------------------------------------
    def _shifted_steps(self, problem: PlanningProblem) -> tuple | None:
        """The plan in effect shifted to the problem's origin, as operators (None: none)."""
        if self._in_effect is None:
            return None
        plan = shift_hint(problem, self._in_effect.result)
        if plan is None:
            return None
        ops = problem.operators
        return tuple(None if k is None else ops[k] for k in plan)

    def _stable(self, problem: PlanningProblem, result: PlanResult) -> PlanResult:
        """``result``, or the plan in effect (shifted) when it is still as good (rule 3)."""
        with self._lock:
            old = None if self._in_effect is None else self._in_effect.result
        if not result.solved or old is None:
            return result
        plan = shift_hint(problem, old)
        if plan is None or plan_violations(problem, plan):
            return result
        new = plan_indices(problem, result.steps)
        if plan == new:
            return result
        old_value = problem.objective(plan)['objective']
        new_value = problem.objective(new)['objective']
        tol = objective_tolerance(new_value)
        if old_value > new_value + tol:
            return result
        if old_value >= new_value - tol and tiebreak(plan) > tiebreak(new):
            return result
        return with_plan(problem, result, plan)
