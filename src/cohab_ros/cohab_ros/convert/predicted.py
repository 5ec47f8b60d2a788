"""PredictedPlan and PredictedPlans <-> cohab_core.prediction.PredictedPlan (section 2.3)."""

from __future__ import annotations

from collections.abc import Sequence

from cohab_core.errors import MessageError
from cohab_core.plan import Step
from cohab_core.prediction import PredictedPlan

from cohab_msgs.msg import AgentAction, PredictedPlans
from cohab_msgs.msg import PredictedPlan as PredictedPlanMsg

from .goals import goal_from_msg, goal_to_msg
from .names import MAX_PROFILE_STEPS, arguments, bounded, fraction, name


def predicted_plans_to_msg(agent: str, origin_step: int,
                           plans: Sequence[PredictedPlan]) -> PredictedPlans:
    """A human's predicted plans -> PredictedPlans (header left for the publisher to stamp).

    Step i of a plan is the AgentAction at clock step ``origin_step + i``.
    """
    origin = int(origin_step)
    return PredictedPlans(agent=agent, origin_step=origin, plans=[
        PredictedPlanMsg(
            goal=goal_to_msg(plan.goal, plan.posterior), weight=float(plan.weight),
            length=int(plan.length),
            steps=[AgentAction(agent=agent, action=s.action, arguments=list(s.args),
                               step=origin + s.index) for s in plan.steps])
        for plan in plans])


def predicted_plans_from_msg(msg: PredictedPlans, where: str = 'PredictedPlans'
                             ) -> tuple[str, int, tuple[PredictedPlan, ...]]:
    """PredictedPlans -> (agent, origin step, plans); names lower-cased, bad fields errors."""
    agent = name(msg.agent, 'an agent name', f'{where}.agent')
    origin = int(msg.origin_step)
    plans = []
    for i, plan in enumerate(msg.plans):
        at = f'{where}.plans[{i}]'
        goal, posterior = goal_from_msg(plan.goal, f'{at}.goal')
        weight = fraction(plan.weight, f'{at}.weight')
        bounded(plan.steps, MAX_PROFILE_STEPS, f'{at}.steps', 'steps')
        steps = []
        for j, step in enumerate(plan.steps):
            there = f'{at}.steps[{j}]'
            action = name(step.action, 'an action name', f'{there}.action')
            if step.step != origin + j + 1:
                raise MessageError(f'{there}.step: {step.step}, expected {origin + j + 1} '
                                   f'(origin_step {origin} + {j + 1})')
            steps.append(Step(j + 1, action, arguments(step.arguments, f'{there}.arguments')))
        if plan.length < len(steps):
            raise MessageError(f'{at}.length: {plan.length} < {len(steps)} steps')
        plans.append(PredictedPlan(agent, goal, posterior, weight, tuple(steps),
                                   int(plan.length), origin))
    return agent, origin, tuple(plans)
