"""Conversions between cohab_msgs messages and the core types shared by several nodes.

This is the only module outside the ``*_node.py`` shells that imports messages: it needs
the generated ``cohab_msgs`` Python classes but never rclpy, so it can be tested without a
running ROS graph. Conversions used by one node only live in that node's module.

Incoming messages are checked field by field; a bad one raises ``BeliefModelError`` (or
``ProfileError`` for profiles) whose text is one line naming the message field, e.g.
``ResourceProfiles.profiles[2].probability[5]: nan is not in [0, 1]``; a bad value is
quoted as a ``repr`` cut to ``SHOWN_LENGTH`` characters. PDDL names are case-insensitive:
names read from messages are lower-cased. Sizes are bounded: a name has at most
``MAX_NAME_LENGTH`` characters, an action or atom at most ``MAX_ARGUMENTS`` arguments, a
profile at most ``MAX_PROFILE_STEPS`` values.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from cohab_core.errors import BeliefModelError, CohabError, ProfileError, clipped
from cohab_core.execution import NOOP, Outcome, PlanView, RobotStatus, StepGoal, StepResult
from cohab_core.human import BeliefSnapshot, Hypothesis, Observation
from cohab_core.plan import NegotiationRequest, PlanResult, StepInterval
from cohab_core.profile import ProfileKind, ProfileSet, ResourceProfile
from cohab_core.task import Fact, Goal, Literal, Operator, goal_name
from geometry_msgs.msg import PoseStamped

from cohab_msgs.action import ExecutePlanStep
from cohab_msgs.msg import (
    AgentAction,
    BeliefState,
    GoalLiteral,
    GroundAtom,
    HumanAction,
    NegotiationResponse,
    ObjectiveTerm,
    PlanStep,
    PredictedPlans,
    ResourceProfiles,
    RobotPlan,
    RobotState,
)
from cohab_msgs.msg import Goal as GoalMsg
from cohab_msgs.msg import NegotiationRequest as NegotiationRequestMsg
from cohab_msgs.msg import PredictedPlan as PredictedPlanMsg
from cohab_msgs.msg import ResourceProfile as ProfileMsg
from cohab_msgs.msg import StepInterval as StepIntervalMsg

MAX_NAME_LENGTH = 256
"""The longest name (agent, action, object, predicate, resource) a message may carry."""
MAX_ARGUMENTS = 64
"""The most arguments of one action or atom in a message."""
MAX_PROFILE_STEPS = 100_000
"""The most values of one resource profile (and the most steps of one plan) in a message."""
MAX_ATOMS = 100_000
"""The most atoms of one perceived state in a message."""
SHOWN_LENGTH = 60
"""The most characters of a bad value quoted in an error message."""


# -- names ------------------------------------------------------------------------------
def _shown(text: str) -> str:
    """``repr(text)``, cut to SHOWN_LENGTH characters (with the full length) if longer."""
    return clipped(repr(text), SHOWN_LENGTH)


def _is_name(text: str) -> bool:
    """Whether a lower-cased, stripped text can be a PDDL name (no blanks, no parentheses)."""
    return bool(text) and len(text) <= MAX_NAME_LENGTH and \
        not any(c.isspace() or c in '()' for c in text)


def _name(text: str, what: str, where: str, error: type[CohabError] = BeliefModelError,
          blank: str = '') -> str:
    """A name read from a message field, stripped and lower-cased; a bad one is an error.

    ``blank``, if given, is the message for an empty or blank name.
    """
    name = text.strip().lower()
    if blank and not name:
        raise error(f'{where}: {blank}')
    if not _is_name(name):
        longer = f' (more than {MAX_NAME_LENGTH} characters)' if \
            len(name) > MAX_NAME_LENGTH else ''
        raise error(f'{where}: {_shown(text)} is not {what}{longer}')
    return name


def _arguments(texts: Sequence[str], where: str) -> tuple[str, ...]:
    """The arguments of an action or atom: object names, at most MAX_ARGUMENTS of them."""
    if len(texts) > MAX_ARGUMENTS:
        raise BeliefModelError(f'{where}: {len(texts)} arguments, at most {MAX_ARGUMENTS}')
    return _object_names(texts, where)


def _object_names(texts: Sequence[str], where: str) -> tuple[str, ...]:
    """Object names read from a message field, lower-cased; a bad one is an error."""
    return tuple(_name(t, 'an object name', f'{where}[{i}]') for i, t in enumerate(texts))


# -- atoms and goals --------------------------------------------------------------------
def fact_to_msg(fact: Fact) -> GroundAtom:
    """Fact -> GroundAtom."""
    return GroundAtom(predicate=fact.predicate, arguments=list(fact.args))


def fact_from_msg(msg: GroundAtom, where: str = 'GroundAtom') -> Fact:
    """GroundAtom -> Fact; an empty or blank name is an error naming ``where``."""
    predicate = _name(msg.predicate, 'a predicate name', f'{where}.predicate')
    return Fact(predicate, _arguments(msg.arguments, f'{where}.arguments'))


def goal_to_msg(goal: Goal, probability: float) -> GoalMsg:
    """A conjunctive goal and its probability -> Goal."""
    return GoalMsg(name=goal_name(goal), probability=float(probability),
                   literals=[GoalLiteral(atom=fact_to_msg(lit.fact), negated=not lit.positive)
                             for lit in goal])


def goal_from_msg(msg: GoalMsg, where: str = 'Goal') -> tuple[Goal, float]:
    """Goal -> (conjunction of literals, probability)."""
    if not msg.literals:
        raise BeliefModelError(f'{where}.literals: empty goal')
    goal = tuple(Literal(fact_from_msg(lit.atom, f'{where}.literals[{i}].atom'), not lit.negated)
                 for i, lit in enumerate(msg.literals))
    p = msg.probability
    if math.isnan(p) or not 0.0 <= p <= 1.0:
        raise BeliefModelError(f'{where}.probability: {p!r} is not in [0, 1]')
    return goal, p


def hypotheses_to_msgs(hypotheses: Iterable[Hypothesis]) -> list[GoalMsg]:
    """Ψ with priors -> Goal[]."""
    return [goal_to_msg(h.goal, h.prior) for h in hypotheses]


def hypotheses_from_msgs(msgs: Sequence[GoalMsg],
                         where: str = 'hypotheses') -> tuple[Hypothesis, ...]:
    """Goal[] -> Ψ with priors."""
    return tuple(Hypothesis(*goal_from_msg(m, f'{where}[{i}]')) for i, m in enumerate(msgs))


# -- observations ---------------------------------------------------------------------
def observation_to_msg(obs: Observation) -> HumanAction:
    """Observation -> HumanAction (header left for the publisher to stamp)."""
    return HumanAction(agent=obs.agent, action=obs.action, arguments=list(obs.args),
                       step=int(obs.step))


def observation_from_msg(msg: HumanAction, where: str = 'HumanAction') -> Observation:
    """HumanAction -> Observation; names are lower-cased, blank names are an error.

    Whether the action and its arguments exist in the human's domain is checked by
    ``HumanBelief.check``, not here.
    """
    agent = _name(msg.agent, 'an agent name', f'{where}.agent', blank='empty agent name')
    action = _name(msg.action, 'an action name', f'{where}.action')
    return Observation(agent, action, _arguments(msg.arguments, f'{where}.arguments'),
                       int(msg.step))


# -- belief -----------------------------------------------------------------------------
def belief_to_msg(belief: BeliefSnapshot) -> BeliefState:
    """BeliefSnapshot -> BeliefState (header left for the publisher to stamp)."""
    return BeliefState(
        agent=belief.agent,
        state=[fact_to_msg(f) for f in belief.state],
        hypotheses=hypotheses_to_msgs(belief.hypotheses),
        observations=[observation_to_msg(o) for o in belief.observations],
        step=belief.step, heard_step=max(belief.heard_step, belief.step))


def belief_from_msg(msg: BeliefState) -> BeliefSnapshot:
    """BeliefState -> BeliefSnapshot; ``step`` must be the step of the last observation."""
    agent = _name(msg.agent, 'an agent name', 'BeliefState.agent', blank='empty agent name')
    if not msg.hypotheses:
        raise BeliefModelError('BeliefState.hypotheses: empty hypothesis set')
    observations = tuple(observation_from_msg(o, f'BeliefState.observations[{i}]')
                         for i, o in enumerate(msg.observations))
    steps = [o.step for o in observations]
    if any(b <= a for a, b in itertools.pairwise(steps)):
        raise BeliefModelError(f'BeliefState.observations: steps {steps} are not increasing')
    if msg.step != (steps[-1] if steps else 0):
        raise BeliefModelError(f'BeliefState.step: {msg.step} but the last observation is at '
                               f'step {steps[-1] if steps else 0}')
    return BeliefSnapshot(
        agent,
        tuple(fact_from_msg(a, f'BeliefState.state[{i}]') for i, a in enumerate(msg.state)),
        hypotheses_from_msgs(msg.hypotheses, 'BeliefState.hypotheses'),
        observations, int(msg.step), max(int(msg.heard_step), int(msg.step)))


# -- resource profiles ------------------------------------------------------------------
def profile_to_msg(profile: ResourceProfile) -> ProfileMsg:
    """ResourceProfile -> ResourceProfile message."""
    return ProfileMsg(
        resource=profile.resource, kind=profile.kind.value,
        fluent=fact_to_msg(profile.fluent) if profile.fluent else GroundAtom(),
        probability=list(profile.values), source_agent=profile.source_agent,
        priority=float(profile.priority), zero_conflict=bool(profile.zero_conflict))


def profiles_to_msg(profiles: ProfileSet) -> ResourceProfiles:
    """ProfileSet -> ResourceProfiles (header left for the publisher to stamp)."""
    return ResourceProfiles(origin_step=int(profiles.origin_step),
                            profiles=[profile_to_msg(p) for p in profiles.profiles])


def profile_from_msg(msg: ProfileMsg, where: str = 'ResourceProfile') -> ResourceProfile:
    """ResourceProfile message -> ResourceProfile; ProfileError names the bad field."""
    resource = _name(msg.resource, 'a resource name', f'{where}.resource', ProfileError,
                     blank='empty resource name')
    source = ''
    if msg.source_agent.strip():
        source = _name(msg.source_agent, 'an agent name', f'{where}.source_agent', ProfileError)
    try:
        kind = ProfileKind(msg.kind)
    except ValueError:
        raise ProfileError(f'{where}.kind: {msg.kind} is not USAGE (0) or FLUENT (1)') from None
    fluent = None
    if kind is ProfileKind.FLUENT:
        try:
            fluent = fact_from_msg(msg.fluent, f'{where}.fluent')
        except BeliefModelError as err:
            raise ProfileError(str(err)) from None
    elif msg.fluent.predicate or msg.fluent.arguments:
        raise ProfileError(f'{where}.fluent: a USAGE profile has no fluent')
    if len(msg.probability) > MAX_PROFILE_STEPS:
        raise ProfileError(f'{where}.probability: {len(msg.probability)} values, at most '
                           f'{MAX_PROFILE_STEPS}')
    values = tuple(float(v) for v in msg.probability)
    if not values:
        raise ProfileError(f'{where}.probability: no values')
    for i, v in enumerate(values):
        if math.isnan(v) or not 0.0 <= v <= 1.0:
            raise ProfileError(f'{where}.probability[{i}]: {v!r} is not in [0, 1]')
    if math.isnan(msg.priority) or not 0.0 <= msg.priority <= 1.0:
        raise ProfileError(f'{where}.priority: {msg.priority!r} is not in [0, 1]')
    try:
        return ResourceProfile(resource, kind, values, fluent, source, float(msg.priority),
                               bool(msg.zero_conflict))
    except ProfileError as err:
        raise ProfileError(f'{where}: {err}') from None


def profiles_from_msg(msg: ResourceProfiles) -> ProfileSet:
    """ResourceProfiles -> ProfileSet; all profiles have the same length, none is repeated.

    A repeated profile is one with the resource, kind, fluent and source agent of an earlier
    one.
    """
    profiles = tuple(profile_from_msg(p, f'ResourceProfiles.profiles[{i}]')
                     for i, p in enumerate(msg.profiles))
    seen: dict[tuple, int] = {}
    for i, p in enumerate(profiles):
        if len(p.values) != len(profiles[0].values):
            raise ProfileError(f'ResourceProfiles.profiles: lengths differ (profiles[{i}] has '
                               f'{len(p.values)} values, profiles[0] {len(profiles[0].values)}); '
                               'every probability array must cover the same steps')
        first = seen.setdefault((*p.key, p.source_agent), i)
        if first != i:
            raise ProfileError(f'ResourceProfiles.profiles[{i}]: repeats profiles[{first}] (the '
                               'same resource, kind, fluent and source_agent)')
    try:
        return ProfileSet(int(msg.origin_step), profiles)
    except ProfileError as err:
        raise ProfileError(f'ResourceProfiles: {err}') from None


# -- predicted plans ---------------------------------------------------------------------
PlanEntry = tuple[Goal, float, float, Sequence[Operator]]
"""A predicted plan as the core has it: (goal, its posterior, the plan's weight, actions)."""
PlanStepTuple = tuple[int, str, tuple[str, ...]]
"""A step of a predicted plan read from a message: (clock step, action, arguments)."""


@dataclass(frozen=True, slots=True)
class PlanData:
    """A PredictedPlan message read back: goal, posterior, weight, steps, whole length."""

    goal: Goal
    posterior: float
    weight: float
    steps: tuple[PlanStepTuple, ...]
    length: int


def predicted_plans_to_msg(agent: str, origin_step: int, plans: Iterable[PlanEntry], *,
                           max_plans: int, max_steps: int) -> PredictedPlans:
    """A human's predicted plans -> PredictedPlans (header left for the publisher to stamp).

    Plans of weight 0 are left out; the rest go heaviest first (ties: the given order), at
    most ``max_plans`` of them, each with its first ``max_steps`` actions (``length`` keeps
    the whole plan's). Action ``i`` (1-based) is executed at clock step ``origin_step + i``.
    """
    if max_plans < 0 or max_steps < 0:
        raise ValueError(f'max_plans = {max_plans}, max_steps = {max_steps} must be >= 0')
    kept = sorted((p for p in plans if p[2] > 0.0), key=lambda p: -p[2])[:max_plans]
    origin = int(origin_step)
    return PredictedPlans(agent=agent, origin_step=origin, plans=[
        PredictedPlanMsg(
            goal=goal_to_msg(goal, posterior), weight=float(weight), length=len(actions),
            steps=[AgentAction(agent=agent, action=op.schema, arguments=list(op.args),
                               step=origin + i)
                   for i, op in enumerate(actions[:max_steps], start=1)])
        for goal, posterior, weight, actions in kept])


def predicted_plans_from_msg(msg: PredictedPlans) -> tuple[str, int, tuple[PlanData, ...]]:
    """PredictedPlans -> (agent, origin step, plans); names lower-cased, bad fields errors."""
    agent = _name(msg.agent, 'an agent name', 'PredictedPlans.agent')
    origin = int(msg.origin_step)
    plans = []
    for i, plan in enumerate(msg.plans):
        where = f'PredictedPlans.plans[{i}]'
        goal, posterior = goal_from_msg(plan.goal, f'{where}.goal')
        weight = plan.weight
        if math.isnan(weight) or not 0.0 <= weight <= 1.0:
            raise BeliefModelError(f'{where}.weight: {weight!r} is not in [0, 1]')
        steps = []
        for j, step in enumerate(plan.steps):
            at = f'{where}.steps[{j}]'
            action = _name(step.action, 'an action name', f'{at}.action')
            if step.step != origin + j + 1:
                raise BeliefModelError(f'{at}.step: {step.step}, expected {origin + j + 1} '
                                       f'(origin_step {origin} + {j + 1})')
            steps.append((int(step.step), action, _arguments(step.arguments, f'{at}.arguments')))
        if plan.length < len(steps):
            raise BeliefModelError(f'{where}.length: {plan.length} < {len(steps)} steps')
        plans.append(PlanData(goal, posterior, float(weight), tuple(steps), int(plan.length)))
    return agent, origin, tuple(plans)


# -- robot execution ----------------------------------------------------------------------
def robot_state_from_msg(msg: RobotState, where: str = 'RobotState') -> RobotStatus:
    """RobotState -> RobotStatus; a bad atom or outcome is an error naming the field."""
    agent = _name(msg.agent, 'an agent name', f'{where}.agent')
    try:
        outcome = Outcome(msg.outcome)
    except ValueError:
        raise BeliefModelError(f'{where}.outcome: {msg.outcome} is not NONE (0), SUCCEEDED (1) '
                               'or FAILED (2)') from None
    action = ''
    if msg.last_action.action.strip():
        action = _name(msg.last_action.action, 'an action name', f'{where}.last_action.action')
    return RobotStatus(
        agent, int(msg.step),
        tuple(fact_from_msg(a, f'{where}.state[{i}]') for i, a in enumerate(msg.state)),
        action, _arguments(msg.last_action.arguments, f'{where}.last_action.arguments'),
        outcome, msg.reason)


def robot_state_to_msg(status: RobotStatus) -> RobotState:
    """RobotStatus -> RobotState (header left for the publisher to stamp)."""
    msg = RobotState(agent=status.agent, step=int(status.step),
                     state=[fact_to_msg(f) for f in status.state], outcome=status.outcome.value,
                     reason=status.reason)
    if status.outcome is not Outcome.NONE:
        msg.last_action = AgentAction(agent=status.agent, action=status.action or NOOP,
                                      arguments=list(status.args), step=int(status.step))
    return msg


def plan_view_from_msg(msg: RobotPlan, where: str = 'RobotPlan') -> PlanView:
    """RobotPlan -> PlanView (what the executive follows); a bad step is an error."""
    if len(msg.steps) > MAX_PROFILE_STEPS:
        raise BeliefModelError(f'{where}.steps: {len(msg.steps)} steps, at most '
                               f'{MAX_PROFILE_STEPS}')
    steps = []
    for i, step in enumerate(msg.steps):
        at = f'{where}.steps[{i}]'
        action = _name(step.action, 'an action name', f'{at}.action') if step.action.strip() \
            else NOOP
        steps.append((int(step.index), action, _arguments(step.arguments, f'{at}.arguments')))
    return PlanView(msg.status.strip().upper(), int(msg.origin_step), tuple(steps),
                    int(msg.awaiting_answers))


def step_goal_to_msg(goal: StepGoal) -> ExecutePlanStep.Goal:
    """StepGoal -> ExecutePlanStep.Goal."""
    return ExecutePlanStep.Goal(agent=goal.agent, action=goal.action,
                                arguments=list(goal.args), step=int(goal.step))


def step_goal_from_msg(msg: ExecutePlanStep.Goal,
                       where: str = 'ExecutePlanStep.Goal') -> StepGoal:
    """ExecutePlanStep.Goal -> StepGoal, names lower-cased; a bad name is an error."""
    return StepGoal(_name(msg.agent, 'an agent name', f'{where}.agent', blank='empty agent name'),
                    _name(msg.action, 'an action name', f'{where}.action',
                          blank='empty action name'),
                    _arguments(msg.arguments, f'{where}.arguments'), int(msg.step))


def step_result_to_msg(result: StepResult) -> ExecutePlanStep.Result:
    """StepResult -> ExecutePlanStep.Result."""
    return ExecutePlanStep.Result(
        success=result.success, reason=result.reason,
        clock_step=-1 if result.clock_step is None else int(result.clock_step),
        holds=[fact_to_msg(f) for f in result.holds],
        absent=[fact_to_msg(f) for f in result.absent], complete=result.complete)


def step_result_from_msg(msg: ExecutePlanStep.Result,
                         where: str = 'ExecutePlanStep.Result') -> StepResult:
    """ExecutePlanStep.Result -> StepResult; a bad atom is an error naming the field."""
    for name in ('holds', 'absent'):
        if len(getattr(msg, name)) > MAX_ATOMS:
            raise BeliefModelError(f'{where}.{name}: {len(getattr(msg, name))} atoms, at most '
                                   f'{MAX_ATOMS}')
    return StepResult(
        bool(msg.success), msg.reason, None if msg.clock_step < 0 else int(msg.clock_step),
        tuple(fact_from_msg(a, f'{where}.holds[{i}]') for i, a in enumerate(msg.holds)),
        tuple(fact_from_msg(a, f'{where}.absent[{i}]') for i, a in enumerate(msg.absent)),
        bool(msg.complete))


def pose_to_msg(x: float, y: float, quaternion: Sequence[float], frame: str) -> PoseStamped:
    """A 2-D pose (x, y, heading quaternion x y z w) in ``frame`` -> PoseStamped (z = 0)."""
    msg = PoseStamped()
    msg.header.frame_id = frame
    msg.pose.position.x, msg.pose.position.y = float(x), float(y)
    o = msg.pose.orientation
    o.x, o.y, o.z, o.w = (float(q) for q in quaternion)
    return msg


# -- plans and negotiation ----------------------------------------------------------------
def plan_to_msg(result: PlanResult, origin_step: int | None = None) -> RobotPlan:
    """PlanResult -> RobotPlan (header left for the publisher to stamp).

    ``origin_step`` defaults to the result's origin (the profiles' origin it was made at).
    """
    origin_step = result.origin if origin_step is None else origin_step
    steps = [PlanStep(index=t, action='noop', arguments=[], name='NOOP', cost=0.0)
             if op is None else
             PlanStep(index=t, action=op.schema, arguments=list(op.args), name=op.listing_name,
                      cost=float(op.cost))
             for t, op in enumerate(result.steps, start=1)]
    return RobotPlan(
        steps=steps, total_cost=result.cost, objective=float(result.objective),
        terms=[ObjectiveTerm(name=k, value=float(v)) for k, v in result.terms.items()],
        status=result.status, reason=result.reason, solve_time=float(result.seconds),
        horizon=int(result.horizon), behaviour=result.behaviour, origin_step=int(origin_step),
        encoding=result.encoding)


def request_to_msg(request: NegotiationRequest) -> NegotiationRequestMsg:
    """A negotiation request on absolute (clock) steps -> NegotiationRequest."""
    return NegotiationRequestMsg(
        resource=request.resource, agent=request.agent,
        intervals=[StepIntervalMsg(first=i.first, last=i.last) for i in request.intervals],
        sentence=request.sentence)


def negotiation_answer_from_msg(msg: NegotiationResponse,
                                where: str = 'NegotiationResponse'
                                ) -> tuple[NegotiationRequest, bool, str]:
    """NegotiationResponse -> (the request answered, on absolute steps; accepted; reason)."""
    resource = _name(msg.resource, 'a resource name', f'{where}.resource')
    agent = _name(msg.agent, 'an agent name', f'{where}.agent')
    spans = []
    for i, span in enumerate(msg.intervals):
        if span.last < span.first:
            raise BeliefModelError(f'{where}.intervals[{i}]: last {span.last} < first '
                                   f'{span.first}')
        spans.append(StepInterval(int(span.first), int(span.last)))
    return NegotiationRequest(resource, tuple(spans), agent), bool(msg.accepted), msg.reason
