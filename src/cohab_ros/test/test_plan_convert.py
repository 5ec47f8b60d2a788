"""PlanResult -> RobotPlan, negotiation requests and answers <-> messages (msg_convert)."""

import pytest
from cohab_core.errors import BeliefModelError
from cohab_core.plan import NegotiationRequest, PlanResult, StepInterval
from cohab_core.task import Operator
from cohab_ros.msg_convert import negotiation_answer_from_msg, plan_to_msg, request_to_msg

from cohab_msgs.msg import NegotiationResponse
from cohab_msgs.msg import StepInterval as StepIntervalMsg


def test_plan_result_to_robot_plan() -> None:
    move = Operator.make('move', ('robot', 'room1', 'hall1'), 1, (), (), (), ())
    result = PlanResult('OPTIMAL', (move, None), objective=1.5,
                        terms={'cost': 1.0, 'conflict': 0.5}, seconds=0.02, horizon=2,
                        behaviour='negotiation', encoding='factored', origin=3)
    msg = plan_to_msg(result, origin_step=4)
    assert [(s.index, s.name, s.action, list(s.arguments), s.cost) for s in msg.steps] == [
        (1, 'MOVE_ROBOT_ROOM1_HALL1', 'move', ['robot', 'room1', 'hall1'], 1.0),
        (2, 'NOOP', 'noop', [], 0.0)]
    assert (msg.status, msg.horizon, msg.origin_step, msg.behaviour, msg.encoding) == (
        'OPTIMAL', 2, 4, 'negotiation', 'factored')
    assert msg.total_cost == 1.0 and msg.objective == 1.5 and msg.solve_time == 0.02
    assert {t.name: t.value for t in msg.terms} == {'cost': 1.0, 'conflict': 0.5}
    assert plan_to_msg(result).origin_step == 3 and msg.awaiting_answers == 0


def test_request_to_msg_and_the_answer_back() -> None:
    request = NegotiationRequest('mk1', (StepInterval(11, 13),), 'commander')
    nego = request_to_msg(request)
    assert (nego.resource, nego.agent) == ('mk1', 'commander')
    assert [(i.first, i.last) for i in nego.intervals] == [(11, 13)]
    assert nego.sentence == 'Can you please not use mk1 from step 11 to 13?'
    answer = NegotiationResponse(resource='MK1 ', agent='Commander', accepted=True,
                                 intervals=nego.intervals, reason='ok')
    assert negotiation_answer_from_msg(answer) == (request, True, 'ok')


@pytest.mark.parametrize('field, value, where', [
    ('resource', '', 'NegotiationResponse.resource'),
    ('agent', 'two words', 'NegotiationResponse.agent'),
    ('intervals', [StepIntervalMsg(first=5, last=4)], r'NegotiationResponse.intervals\[0\]'),
])
def test_a_bad_answer_names_its_field(field, value, where) -> None:
    answer = NegotiationResponse(resource='mk1', agent='commander', accepted=True)
    setattr(answer, field, value)
    with pytest.raises(BeliefModelError, match=where):
        negotiation_answer_from_msg(answer)
