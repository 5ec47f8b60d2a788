import pytest
from cohab_core.errors import SimulationError
from cohab_sim.convert import (
    action_from_msg,
    answer_to_msg,
    record_from_msg,
    record_to_msg,
    request_from_msg,
)
from cohab_sim.human_model import Answer, Request
from cohab_sim.world import World

from cohab_msgs.msg import AgentAction, NegotiationRequest, StepInterval


def test_a_world_step_survives_the_message_round_trip(usar_scenario):
    world = World(usar_scenario)
    world.step({'robot': 'move robot room1 hall1', 'commander': 'pick_up_medkit commander mk1 '
                                                                'room2'})
    record = world.history[-1]
    msg = record_to_msg(record)
    assert [o.action.agent for o in msg.outcomes] == ['commander', 'robot']
    assert msg.outcomes[0].reason.startswith('unmet') and not msg.outcomes[0].succeeded
    assert msg.outcomes[1].action.step == 1
    back = record_from_msg(msg)
    assert back.outcomes == tuple(o.__class__(o.agent, o.action, o.args, o.succeeded, (),
                                              o.reason) for o in record.outcomes)
    assert back.holders == record.holders
    replica = World(usar_scenario)
    replica.replay(back)
    assert replica.state == world.state


def test_bad_messages_name_the_field():
    with pytest.raises(SimulationError, match='AgentAction.agent'):
        action_from_msg(AgentAction(agent=' ', action='move'))
    with pytest.raises(SimulationError, match='AgentAction.action'):
        action_from_msg(AgentAction(agent='robot', action='(move'))
    assert action_from_msg(AgentAction(agent='Robot', action='NOOP')) == ('robot', ('noop', ()))
    with pytest.raises(SimulationError, match=r'intervals\[0\]'):
        request_from_msg(NegotiationRequest(resource='mk1', agent='commander',
                                            intervals=[StepInterval(first=9, last=7)]))
    with pytest.raises(SimulationError, match='resource'):
        request_from_msg(NegotiationRequest(agent='commander'))


def test_negotiation_messages():
    agent, request = request_from_msg(NegotiationRequest(
        resource='MK1', agent='Commander', intervals=[StepInterval(first=7, last=9)]))
    assert (agent, request) == ('commander', Request('mk1', ((7, 9),)))
    msg = answer_to_msg('commander', request, Answer(True, 'ok'))
    assert msg.accepted and msg.resource == 'mk1' and msg.intervals[0].last == 9
