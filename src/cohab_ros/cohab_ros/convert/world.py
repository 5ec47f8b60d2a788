"""AgentAction, ActionOutcome and WorldStep <-> the world's step record (section 4.2)."""

from __future__ import annotations

from collections.abc import Iterable

from cohab_core.world_step import ActionOutcome, Conflict, StepRecord

from cohab_msgs.msg import ActionOutcome as ActionOutcomeMsg
from cohab_msgs.msg import AgentAction, HumanAction, ResourceConflict, ResourceHolder, WorldStep

from .names import MAX_ATOMS, arguments, bounded, name, optional_name


def action_to_msg(agent: str, action: str, args: tuple[str, ...], step: int) -> AgentAction:
    """An agent's action at a step -> AgentAction."""
    return AgentAction(agent=agent, action=action, arguments=list(args), step=int(step))


def action_from_msg(msg: AgentAction,
                    where: str = 'AgentAction') -> tuple[str, tuple[str, tuple[str, ...]]]:
    """AgentAction -> (agent, (schema, args)) lower-cased; bad names are an error."""
    agent = name(msg.agent, 'an agent name', f'{where}.agent', blank='empty agent name')
    action = name(msg.action, 'an action name', f'{where}.action')
    return agent, (action, arguments(msg.arguments, f'{where}.arguments'))


def outcome_to_msg(outcome: ActionOutcome, step: int) -> ActionOutcomeMsg:
    """ActionOutcome -> ActionOutcome message."""
    return ActionOutcomeMsg(
        action=action_to_msg(outcome.agent, outcome.action, outcome.args, step),
        succeeded=outcome.succeeded, reason=outcome.reason)


def observation_msgs(record: StepRecord, humans: Iterable[str]) -> list[HumanAction]:
    """The HumanActions a step shows: each human's successful non-NOOP action at its step."""
    humans = set(humans)
    return [HumanAction(agent=o.agent, action=o.action, arguments=list(o.args),
                        step=record.step)
            for o in record.outcomes if o.agent in humans and o.succeeded and not o.noop]


def step_to_msg(record: StepRecord, goals_reached: Iterable[str] = ()) -> WorldStep:
    """StepRecord and the agents whose goal holds after it -> WorldStep (header to stamp)."""
    return WorldStep(
        step=record.step,
        outcomes=[outcome_to_msg(o, record.step) for o in record.outcomes],
        holders=[ResourceHolder(resource=r, holder=h) for r, h in record.holders.items()],
        conflicts=[ResourceConflict(step=c.step, resource=c.resource, agents=list(c.agents))
                   for c in record.conflicts],
        goals_reached=list(goals_reached))


def step_from_msg(msg: WorldStep,
                  where: str = 'WorldStep') -> tuple[StepRecord, tuple[str, ...]]:
    """WorldStep -> (StepRecord, the agents whose goal holds after it); demands not carried."""
    outcomes = []
    for i, out in enumerate(msg.outcomes):
        agent, (action, args) = action_from_msg(out.action, f'{where}.outcomes[{i}].action')
        outcomes.append(ActionOutcome(agent, action, args, bool(out.succeeded), (), out.reason))
    bounded(msg.holders, MAX_ATOMS, f'{where}.holders', 'holders')
    holders = {name(h.resource, 'a resource name', f'{where}.holders[{i}].resource'):
               optional_name(h.holder, 'an agent name', f'{where}.holders[{i}].holder')
               for i, h in enumerate(msg.holders)}
    conflicts = tuple(
        Conflict(int(c.step), name(c.resource, 'a resource name',
                                   f'{where}.conflicts[{i}].resource'),
                 arguments(c.agents, f'{where}.conflicts[{i}].agents'))
        for i, c in enumerate(msg.conflicts))
    reached = arguments(msg.goals_reached, f'{where}.goals_reached')
    return (StepRecord(int(msg.step), tuple(sorted(outcomes, key=lambda o: o.agent)), holders,
                       conflicts), reached)
