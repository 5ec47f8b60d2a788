"""NegotiationRequest and NegotiationResponse <-> the core negotiation (section 3.3).

Intervals are on absolute (clock) steps in both messages.
"""

from __future__ import annotations

from collections.abc import Sequence

from cohab_core.errors import MessageError
from cohab_core.plan import NegotiationAnswer, NegotiationRequest, StepInterval

from cohab_msgs.msg import NegotiationRequest as NegotiationRequestMsg
from cohab_msgs.msg import NegotiationResponse
from cohab_msgs.msg import StepInterval as StepIntervalMsg

from .names import MAX_PROFILE_STEPS, bounded, name, optional_name


def _intervals(msgs: Sequence[StepIntervalMsg], where: str) -> tuple[StepInterval, ...]:
    bounded(msgs, MAX_PROFILE_STEPS, where, 'intervals')
    spans = []
    for i, span in enumerate(msgs):
        if span.last < span.first:
            raise MessageError(f'{where}[{i}]: last {span.last} < first {span.first}')
        spans.append(StepInterval(int(span.first), int(span.last)))
    return tuple(spans)


def _interval_msgs(request: NegotiationRequest) -> list[StepIntervalMsg]:
    return [StepIntervalMsg(first=i.first, last=i.last) for i in request.intervals]


def request_to_msg(request: NegotiationRequest) -> NegotiationRequestMsg:
    """A negotiation request -> NegotiationRequest (header left for the publisher to stamp)."""
    return NegotiationRequestMsg(resource=request.resource, agent=request.agent,
                                 intervals=_interval_msgs(request), sentence=request.sentence)


def request_from_msg(msg: NegotiationRequestMsg,
                     where: str = 'NegotiationRequest') -> NegotiationRequest:
    """NegotiationRequest -> the request (agent '': unaddressed); no interval is an error."""
    resource = name(msg.resource, 'a resource name', f'{where}.resource',
                    blank='empty resource name')
    agent = optional_name(msg.agent, 'an agent name', f'{where}.agent')
    if not msg.intervals:
        raise MessageError(f'{where}.intervals: no interval')
    return NegotiationRequest(resource, _intervals(msg.intervals, f'{where}.intervals'), agent)


def answer_to_msg(request: NegotiationRequest,
                  answer: NegotiationAnswer) -> NegotiationResponse:
    """The addressed human's answer to a request -> NegotiationResponse (header to stamp)."""
    return NegotiationResponse(agent=request.agent, resource=request.resource,
                               intervals=_interval_msgs(request), accepted=answer.accepted,
                               reason=answer.reason)


def answer_from_msg(msg: NegotiationResponse, where: str = 'NegotiationResponse'
                    ) -> tuple[NegotiationRequest, NegotiationAnswer]:
    """NegotiationResponse -> (the request answered, the answer)."""
    resource = name(msg.resource, 'a resource name', f'{where}.resource')
    agent = name(msg.agent, 'an agent name', f'{where}.agent')
    return (NegotiationRequest(resource, _intervals(msg.intervals, f'{where}.intervals'), agent),
            NegotiationAnswer(bool(msg.accepted), msg.reason))
