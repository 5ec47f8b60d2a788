"""The robot: RobotState, RobotPlan, PlanRequest, ExecutePlanStep, its pose <-> core values.

RobotState <-> RobotStatus; PlanResult -> RobotPlan (and PlanRequest.Response) -> PlanView,
what the executive and the scene follow; StepGoal / StepResult <-> ExecutePlanStep goal /
result; a 2-D map pose -> PoseStamped (``cohab_executive.pose_server``).
"""

from __future__ import annotations

from collections.abc import Sequence

from cohab_core.errors import MessageError
from cohab_core.execution import NOOP, Outcome, PlanView, RobotStatus, StepGoal, StepResult
from cohab_core.plan import PlanResult, Step
from geometry_msgs.msg import PoseStamped

from cohab_msgs.action import ExecutePlanStep
from cohab_msgs.msg import AgentAction, ObjectiveTerm, PlanStep, RobotPlan, RobotState
from cohab_msgs.srv import PlanRequest

from .goals import fact_to_msg, facts_from_msgs
from .names import MAX_PROFILE_STEPS, arguments, bounded, name, optional_name


# -- robot state ----------------------------------------------------------------------------
def robot_state_from_msg(msg: RobotState, where: str = 'RobotState',
                         robot: str = '') -> RobotStatus:
    """RobotState -> RobotStatus; a bad atom or outcome is an error naming the field.

    ``robot``, if given, is the robot's name: a state of another agent is an error.
    """
    agent = name(msg.agent, 'an agent name', f'{where}.agent')
    if robot and agent != robot:
        raise MessageError(f'{where}.agent: {agent!r} is not the robot {robot!r}')
    try:
        outcome = Outcome(msg.outcome)
    except ValueError:
        raise MessageError(f'{where}.outcome: {msg.outcome} is not NONE (0), SUCCEEDED (1) or '
                           'FAILED (2)') from None
    action = optional_name(msg.last_action.action, 'an action name',
                           f'{where}.last_action.action')
    return RobotStatus(
        agent, int(msg.step), facts_from_msgs(msg.state, f'{where}.state'),
        action, arguments(msg.last_action.arguments, f'{where}.last_action.arguments'),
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


# -- the robot's plan -------------------------------------------------------------------------
def plan_to_msg(result: PlanResult, origin_step: int | None = None,
                awaiting: int = 0) -> RobotPlan:
    """PlanResult -> RobotPlan (header left for the publisher to stamp).

    ``origin_step`` defaults to the result's origin (the profiles' origin it was made at);
    ``awaiting``: the negotiation requests asked and not answered yet.
    """
    origin_step = result.origin if origin_step is None else origin_step
    steps = [PlanStep(index=t, action=NOOP, arguments=[], name='NOOP', cost=0.0)
             if op is None else
             PlanStep(index=t, action=op.schema, arguments=list(op.args), name=op.listing_name,
                      cost=float(op.cost))
             for t, op in enumerate(result.steps, start=1)]
    return RobotPlan(
        steps=steps, total_cost=result.cost, objective=float(result.objective),
        terms=[ObjectiveTerm(name=k, value=float(v)) for k, v in result.terms.items()],
        status=result.status, reason=result.reason, solve_time=float(result.seconds),
        horizon=int(result.horizon), behaviour=result.behaviour, origin_step=int(origin_step),
        encoding=result.encoding, awaiting_answers=int(awaiting))


def invalid_plan_msg(reason: str, origin_step: int) -> RobotPlan:
    """The RobotPlan saying that no plan could be made (status MODEL_INVALID) and why."""
    return RobotPlan(status='MODEL_INVALID', reason=reason, origin_step=int(origin_step))


def plan_response(result: PlanResult) -> PlanRequest.Response:
    """A solve on request -> PlanRequest.Response (the plan's header left to stamp)."""
    return PlanRequest.Response(success=result.solved, plan=plan_to_msg(result),
                                message=result.summary if result.solved else result.reason)


def invalid_plan_response(reason: str, origin_step: int) -> PlanRequest.Response:
    """A request no plan could be made for -> PlanRequest.Response saying why."""
    return PlanRequest.Response(success=False, message=reason,
                                plan=invalid_plan_msg(reason, origin_step))


def plan_view_from_msg(msg: RobotPlan, where: str = 'RobotPlan') -> PlanView:
    """RobotPlan -> PlanView (what the executive follows); a bad step is an error."""
    bounded(msg.steps, MAX_PROFILE_STEPS, f'{where}.steps', 'steps')
    steps = []
    for i, step in enumerate(msg.steps):
        at = f'{where}.steps[{i}]'
        action = optional_name(step.action, 'an action name', f'{at}.action') or NOOP
        steps.append(Step(int(step.index), action, arguments(step.arguments, f'{at}.arguments'),
                          float(step.cost)))
    return PlanView(msg.status.strip().upper(), int(msg.origin_step), tuple(steps),
                    int(msg.awaiting_answers), float(msg.solve_time))


# -- plan steps on the action server ------------------------------------------------------------
def step_goal_to_msg(goal: StepGoal) -> ExecutePlanStep.Goal:
    """StepGoal -> ExecutePlanStep.Goal."""
    return ExecutePlanStep.Goal(agent=goal.agent, action=goal.action,
                                arguments=list(goal.args), step=int(goal.step))


def step_goal_from_msg(msg: ExecutePlanStep.Goal,
                       where: str = 'ExecutePlanStep.Goal') -> StepGoal:
    """ExecutePlanStep.Goal -> StepGoal, names lower-cased; a bad name is an error."""
    return StepGoal(name(msg.agent, 'an agent name', f'{where}.agent', blank='empty agent name'),
                    name(msg.action, 'an action name', f'{where}.action',
                         blank='empty action name'),
                    arguments(msg.arguments, f'{where}.arguments'), int(msg.step))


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
    return StepResult(
        bool(msg.success), msg.reason, None if msg.clock_step < 0 else int(msg.clock_step),
        facts_from_msgs(msg.holds, f'{where}.holds'),
        facts_from_msgs(msg.absent, f'{where}.absent'), bool(msg.complete))


def feedback_to_msg(phase: str, progress: float = 0.0) -> ExecutePlanStep.Feedback:
    """What a server is doing for a goal, e.g. "waiting for step 4" -> ExecutePlanStep.Feedback.

    ``progress``: the fraction done, 0..1, or -1 for unknown.
    """
    return ExecutePlanStep.Feedback(phase=phase, progress=float(progress))


def pose_to_msg(x: float, y: float, quaternion: Sequence[float], frame: str) -> PoseStamped:
    """A 2-D pose (x, y, heading quaternion x y z w) in ``frame`` -> PoseStamped (z = 0)."""
    msg = PoseStamped()
    msg.header.frame_id = frame
    msg.pose.position.x, msg.pose.position.y = float(x), float(y)
    o = msg.pose.orientation
    o.x, o.y, o.z, o.w = (float(q) for q in quaternion)
    return msg
