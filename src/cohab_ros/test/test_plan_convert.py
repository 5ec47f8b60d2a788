"""PlanResult -> RobotPlan and PlanRequest.Response, negotiation answers <- messages."""

import pytest
from cohab_core.errors import MessageError
from cohab_core.plan import NegotiationAnswer, NegotiationRequest, PlanResult, StepInterval
from cohab_core.task import Operator
from cohab_ros.convert.negotiation import answer_from_msg, request_to_msg
from cohab_ros.convert.robot import (
    invalid_plan_response,
    plan_response,
    plan_to_msg,
    plan_view_from_msg,
)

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
    assert plan_to_msg(result, awaiting=2).awaiting_answers == 2


def test_the_plan_read_back_keeps_steps_costs_and_solve_time() -> None:
    move = Operator.make('move', ('robot', 'room1', 'hall1'), 2, (), (), (), ())
    result = PlanResult('FEASIBLE', (move, None), seconds=0.5, horizon=2, origin=3)
    view = plan_view_from_msg(plan_to_msg(result, awaiting=1))
    assert (view.status, view.origin_step, view.awaiting, view.seconds) == ('FEASIBLE', 3, 1, 0.5)
    assert [(s.index, s.action, s.args, s.cost) for s in view.steps] == [
        (1, 'move', ('robot', 'room1', 'hall1'), 2.0), (2, 'noop', (), 0.0)]
    assert view.action_at(4) == ('move', ('robot', 'room1', 'hall1'))


def test_plan_request_responses() -> None:
    move = Operator.make('move', ('robot', 'room1', 'hall1'), 1, (), (), (), ())
    solved = plan_response(PlanResult('OPTIMAL', (move,), horizon=1, behaviour='compromise'))
    assert solved.success and solved.message == 'OPTIMAL T=1 compromise cost 1'
    refused = plan_response(PlanResult('INFEASIBLE', (), reason='goal out of reach'))
    assert not refused.success and refused.message == 'goal out of reach'
    invalid = invalid_plan_response('bad horizon', 5)
    assert not invalid.success and (invalid.plan.status, invalid.plan.reason,
                                    invalid.plan.origin_step) == ('MODEL_INVALID',
                                                                  'bad horizon', 5)


def test_request_to_msg_and_the_answer_back() -> None:
    request = NegotiationRequest('mk1', (StepInterval(11, 13),), 'commander')
    nego = request_to_msg(request)
    assert (nego.resource, nego.agent) == ('mk1', 'commander')
    assert [(i.first, i.last) for i in nego.intervals] == [(11, 13)]
    assert nego.sentence == 'Can you please not use mk1 from step 11 to 13?'
    answer = NegotiationResponse(resource='MK1 ', agent='Commander', accepted=True,
                                 intervals=nego.intervals, reason='ok')
    assert answer_from_msg(answer) == (request, NegotiationAnswer(True, 'ok'))


@pytest.mark.parametrize('field, value, where', [
    ('resource', '', 'NegotiationResponse.resource'),
    ('agent', 'two words', 'NegotiationResponse.agent'),
    ('intervals', [StepIntervalMsg(first=5, last=4)], r'NegotiationResponse.intervals\[0\]'),
])
def test_a_bad_answer_names_its_field(field, value, where) -> None:
    answer = NegotiationResponse(resource='mk1', agent='commander', accepted=True)
    setattr(answer, field, value)
    with pytest.raises(MessageError, match=where):
        answer_from_msg(answer)
