"""PlanResult -> RobotPlan and NegotiationRequest messages (planner_node's conversions)."""

from cohab_core.task import Operator
from cohab_planner.result import NegotiationRequest, PlanResult, StepInterval

from cohab_planner import planner_node


def test_plan_result_to_robot_plan() -> None:
    move = Operator.make('move', ('robot', 'room1', 'hall1'), 1, (), (), (), ())
    result = PlanResult('OPTIMAL', (move, None), objective=1.5,
                        terms={'cost': 1.0, 'conflict': 0.5}, seconds=0.02, horizon=2,
                        behaviour='negotiation', encoding='factored')
    msg = planner_node.plan_to_msg(result, origin_step=4)
    assert [(s.index, s.name, s.action, list(s.arguments), s.cost) for s in msg.steps] == [
        (1, 'MOVE_ROBOT_ROOM1_HALL1', 'move', ['robot', 'room1', 'hall1'], 1.0),
        (2, 'NOOP', 'noop', [], 0.0)]
    assert (msg.status, msg.horizon, msg.origin_step, msg.behaviour, msg.encoding) == (
        'OPTIMAL', 2, 4, 'negotiation', 'factored')
    assert msg.total_cost == 1.0 and msg.objective == 1.5 and msg.solve_time == 0.02
    assert {t.name: t.value for t in msg.terms} == {'cost': 1.0, 'conflict': 0.5}
    request = NegotiationRequest('mk1', (StepInterval(7, 9),), 'commander')
    nego = planner_node.request_to_msg(request, origin_step=4)
    assert (nego.resource, nego.agent) == ('mk1', 'commander')
    assert [(i.first, i.last) for i in nego.intervals] == [(11, 13)]
    assert nego.sentence == 'Can you please not use mk1 from step 11 to 13?'  # clock steps


def test_only_accepted_requests_let_the_negotiated_plan_be_acted_on() -> None:
    mk1 = planner_node.request_to_msg(
        NegotiationRequest('mk1', (StepInterval(7, 9),), 'commander'), origin_step=0)
    mk2 = planner_node.request_to_msg(
        NegotiationRequest('mk2', (StepInterval(3, 4),), 'commander'), origin_step=0)
    key1 = planner_node.request_key('mk1', 'commander', mk1.intervals)
    # unanswered: asked, not agreed
    assert planner_node.to_ask([mk1], set(), set(), set()) == ([mk1], False)
    # accepted: not asked again, agreed
    assert planner_node.to_ask([mk1], {key1}, {key1}, set()) == ([], True)
    # refused (answered, not accepted), e.g. while the negotiated plan was being solved:
    # neither asked again nor acted on
    assert planner_node.to_ask([mk1], {key1}, set(), {'mk1'}) == ([], False)
    # a resource refused at other steps is not asked for again
    assert planner_node.to_ask([mk1], set(), set(), {'mk1'}) == ([], False)
    # one of two accepted: the other is asked, the plan is not yet agreed
    assert planner_node.to_ask([mk1, mk2], {key1}, {key1}, set()) == ([mk2], False)
    assert planner_node.to_ask([], set(), set(), set()) == ([], True)
