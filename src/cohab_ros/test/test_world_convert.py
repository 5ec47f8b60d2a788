"""AgentAction, WorldStep and the negotiation messages <-> core values; bad fields named."""

import pytest
from cohab_core.errors import MessageError
from cohab_core.plan import NegotiationAnswer, NegotiationRequest, StepInterval
from cohab_core.world_step import ActionOutcome, Conflict, StepRecord
from cohab_ros.convert.negotiation import answer_to_msg, request_from_msg, request_to_msg
from cohab_ros.convert.world import action_from_msg, step_from_msg, step_to_msg

from cohab_msgs.msg import AgentAction, ResourceHolder, WorldStep
from cohab_msgs.msg import NegotiationRequest as RequestMsg
from cohab_msgs.msg import StepInterval as StepIntervalMsg


def test_a_step_record_round_trip() -> None:
    record = StepRecord(4, (ActionOutcome('commander', 'noop'),
                            ActionOutcome('robot', 'pick', ('robot', 'mk1'), False, (),
                                          'unmet (at mk1 r)')),
                        {'mk1': 'commander', 'mk2': ''},
                        (Conflict(4, 'mk1', ('commander', 'robot')),))
    back, reached = step_from_msg(step_to_msg(record, ('commander',)))
    assert back == record and reached == ('commander',)


@pytest.mark.parametrize('msg, where', [
    (AgentAction(agent=' ', action='move'), r'AgentAction\.agent: empty agent name'),
    (AgentAction(agent='robot', action='(move'), r'AgentAction\.action'),
    (AgentAction(agent='robot', action='move', arguments=['a b']),
     r'AgentAction\.arguments\[0\]'),
])
def test_a_bad_action_names_its_field(msg, where) -> None:
    with pytest.raises(MessageError, match=where):
        action_from_msg(msg)


def test_names_are_lower_cased() -> None:
    assert action_from_msg(AgentAction(agent='Robot', action='NOOP')) == ('robot', ('noop', ()))


def test_a_bad_world_step_names_its_field() -> None:
    msg = WorldStep(step=1, holders=[ResourceHolder(resource='mk 1', holder='robot')])
    with pytest.raises(MessageError, match=r'WorldStep\.holders\[0\]\.resource'):
        step_from_msg(msg)
    msg = WorldStep(step=1, goals_reached=['(robot)'])
    with pytest.raises(MessageError, match=r'WorldStep\.goals_reached\[0\]'):
        step_from_msg(msg)


def test_a_request_round_trip_and_its_answer() -> None:
    request = NegotiationRequest('mk1', (StepInterval(7, 9), StepInterval(12, 12)), 'commander')
    msg = request_to_msg(request)
    assert msg.sentence == 'Can you please not use mk1 from step 7 to 9 and at step 12?'
    msg.resource, msg.agent = 'MK1', 'Commander '
    assert request_from_msg(msg) == request
    response = answer_to_msg(request, NegotiationAnswer(True, 'ok'))
    assert (response.agent, response.resource, response.accepted, response.reason) == (
        'commander', 'mk1', True, 'ok')
    assert [(i.first, i.last) for i in response.intervals] == [(7, 9), (12, 12)]
    assert request.covers(8) and request.covers(12) and not request.covers(10)
    assert request.promise == 'not use mk1 in step(s) 7 to 9, 12'


def test_an_unaddressed_request_is_read_with_no_agent() -> None:
    msg = RequestMsg(resource='mk1', intervals=[StepIntervalMsg(first=3, last=3)])
    assert request_from_msg(msg).agent == ''


@pytest.mark.parametrize('msg, where', [
    (RequestMsg(agent='commander'), r'NegotiationRequest\.resource: empty resource name'),
    (RequestMsg(resource='mk1', agent='commander'), r'NegotiationRequest\.intervals: no'),
    (RequestMsg(resource='mk1', agent='commander',
                intervals=[StepIntervalMsg(first=9, last=7)]),
     r'NegotiationRequest\.intervals\[0\]: last 7 < first 9'),
])
def test_a_bad_request_names_its_field(msg, where) -> None:
    with pytest.raises(MessageError, match=where):
        request_from_msg(msg)
