"""Conversions between the simulator's core values and cohab_msgs messages (no rclpy).

Shared by the three nodes of cohab_sim; the only module of the package besides the
``*_node``/``*_sim`` shells that imports messages. Names read from messages
are lower-cased; a malformed one raises SimulationError naming the field.
"""

from __future__ import annotations

from cohab_core.errors import SimulationError

from cohab_msgs.msg import (
    ActionOutcome,
    AgentAction,
    NegotiationRequest,
    NegotiationResponse,
    ResourceConflict,
    ResourceHolder,
    StepInterval,
    WorldStep,
)

from .human_model import Answer, Request
from .world import Outcome, StepRecord


# -- actions and steps ---------------------------------------------------------------------
def action_to_msg(agent: str, action: str, args: tuple[str, ...], step: int) -> AgentAction:
    """An agent's action at a step -> AgentAction."""
    return AgentAction(agent=agent, action=action, arguments=list(args), step=int(step))


def action_from_msg(msg: AgentAction,
                    where: str = 'AgentAction') -> tuple[str, tuple[str, tuple[str, ...]]]:
    """AgentAction -> (agent, (schema, args)) lower-cased; blank names are an error."""
    agent = msg.agent.strip().lower()
    if not agent:
        raise SimulationError(f'{where}.agent: empty agent name')
    action = msg.action.strip().lower()
    if not action or any(c.isspace() or c in '()' for c in action):
        raise SimulationError(f'{where}.action: {msg.action!r} is not an action name')
    return agent, (action, tuple(a.strip().lower() for a in msg.arguments))


def outcome_to_msg(outcome: Outcome, step: int) -> ActionOutcome:
    """Outcome -> ActionOutcome."""
    return ActionOutcome(action=action_to_msg(outcome.agent, outcome.action, outcome.args, step),
                         succeeded=outcome.succeeded, reason=outcome.reason)


def record_to_msg(record: StepRecord) -> WorldStep:
    """StepRecord -> WorldStep (header left for the publisher to stamp)."""
    return WorldStep(
        step=record.step,
        outcomes=[outcome_to_msg(o, record.step) for o in record.outcomes],
        holders=[ResourceHolder(resource=r, holder=h) for r, h in record.holders.items()],
        conflicts=[ResourceConflict(step=c.step, resource=c.resource, agents=list(c.agents))
                   for c in record.conflicts])


def record_from_msg(msg: WorldStep) -> StepRecord:
    """WorldStep -> StepRecord (what a replica of the world replays; demands not carried)."""
    outcomes = []
    for i, out in enumerate(msg.outcomes):
        agent, (action, args) = action_from_msg(out.action, f'WorldStep.outcomes[{i}].action')
        outcomes.append(Outcome(agent, action, args, bool(out.succeeded), (), out.reason))
    return StepRecord(
        int(msg.step), tuple(sorted(outcomes, key=lambda o: o.agent)),
        {h.resource.strip().lower(): h.holder.strip().lower() for h in msg.holders})


# -- negotiation ------------------------------------------------------------------------------
def request_from_msg(msg: NegotiationRequest,
                     where: str = 'NegotiationRequest') -> tuple[str, Request]:
    """NegotiationRequest -> (addressed agent, Request); empty or reversed intervals are errors."""
    resource = msg.resource.strip().lower()
    if not resource:
        raise SimulationError(f'{where}.resource: empty resource name')
    if not msg.intervals:
        raise SimulationError(f'{where}.intervals: no interval')
    intervals = []
    for i, span in enumerate(msg.intervals):
        if span.last < span.first:
            raise SimulationError(f'{where}.intervals[{i}]: last {span.last} < first '
                                  f'{span.first}')
        intervals.append((int(span.first), int(span.last)))
    return msg.agent.strip().lower(), Request(resource, tuple(intervals))


def answer_to_msg(agent: str, request: Request, answer: Answer) -> NegotiationResponse:
    """A human's Answer to a Request -> NegotiationResponse (header left to stamp)."""
    return NegotiationResponse(
        agent=agent, resource=request.resource,
        intervals=[StepInterval(first=a, last=b) for a, b in request.intervals],
        accepted=answer.accepted, reason=answer.reason)
