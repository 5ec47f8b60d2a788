"""Headless closed loop: world_node, human_sim and plan_executive as processes.

The probe plays the planner: it publishes a fixed RobotPlan (section 3.1's compromise plan,
mk2 from room3) and one negotiation request to the commander; the plan executive sends each
step's action to the world's ExecutePlanStep server, and the robot's RobotState (the
executive's, from the world's results) must advance along the plan step by step while the
commander follows his own optimal plan.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator

import pytest
from cohab_bringup.harness import Probe, free_domain, spawn
from cohab_core.pddl import load_task
from cohab_core.scenario import load_scenario
from cohab_core.search import astar
from cohab_core.transition import run_plan
from cohab_ros.qos import NEGOTIATION_QOS, STATE_QOS
from cohab_sim.world import World
from cohab_testing.paper_plans import PLANS

from cohab_msgs.msg import (
    HumanAction,
    NegotiationRequest,
    NegotiationResponse,
    PlanStep,
    RobotPlan,
    RobotState,
    StepInterval,
    WorldStep,
)

pytestmark = [pytest.mark.ros, pytest.mark.slow]

PERIOD = 0.4
STEPS = 16  # the commander: 12 actions and 4 steps waiting for mk1


def plan_msg(actions: list[str]) -> RobotPlan:
    steps = []
    for i, text in enumerate(actions, start=1):
        words = text.split()
        steps.append(PlanStep(index=i, action=words[0], arguments=words[1:],
                              name='_'.join(words).upper(), cost=1.0))
    return RobotPlan(steps=steps, status='OPTIMAL', horizon=len(steps), behaviour='compromise',
                     origin_step=0, total_cost=float(len(steps)))


def atoms(msg: RobotState, but: str = '') -> set[str]:
    """The state's atoms as text, without those mentioning ``but``."""
    return {'(' + ' '.join((a.predicate, *a.arguments)) + ')' for a in msg.state
            if not but or but not in a.arguments}


@contextlib.contextmanager
def closed_loop(plan: list[str], world_params: list[str], until: int,
                request: NegotiationRequest | None = None) -> Iterator[dict]:
    """The three nodes as processes, the probe's plan latched; inboxes once step ``until``."""
    echo = bool(os.environ.get('COHAB_TEST_ECHO'))
    with free_domain() as domain, Probe(domain, 'sim_probe') as probe:
        boxes = {
            'probe': probe,
            'steps': probe.inbox('/world/steps', WorldStep),
            'states': probe.inbox('/robot/state', RobotState),
            'observations': probe.inbox('/human/observations', HumanAction, latched=False),
            'answers': probe.inbox('/human/negotiation_response', NegotiationResponse,
                                   latched=False),
        }
        plan_pub = probe.node.create_publisher(RobotPlan, '/robot/plan', STATE_QOS)
        plan_pub.publish(plan_msg(plan))
        nego_pub = probe.node.create_publisher(NegotiationRequest, '/robot/negotiation',
                                               NEGOTIATION_QOS)
        procs = []
        try:
            # the world's action server comes up last, after the human's answer: on a loaded
            # machine later than the default 10 s, and with no planner here to re-plan, the
            # executive would then wait for ever (a missing server fails the step)
            for name, params in (('plan_executive', ['server_timeout:=120.0']),
                                 ('human_sim', ['agent:=commander']),
                                 ('world_node', [f'step_period:={PERIOD}', *world_params])):
                args = ['--ros-args', *(a for p in params for a in ('-p', p))]
                proc = spawn(name, name, *args, domain=domain, echo=echo)
                procs.append(proc)
                client = probe.lifecycle(name)
                try:
                    client.wait(30.0, alive=lambda proc=proc: proc.alive)
                    client.configure(30.0)
                    client.activate(30.0)
                except Exception as err:
                    raise RuntimeError(f'{name} did not become active: {err}\n'
                                       f'{proc.tail()}') from err
                if name == 'human_sim' and request is not None:
                    probe.spin_until(lambda: nego_pub.get_subscription_count() > 0, 10.0,
                                     'human_sim subscribed to /robot/negotiation')
                    nego_pub.publish(request)
                    probe.spin_until(lambda: boxes['answers'].last, 10.0, 'the answer')
            try:
                probe.spin_until(lambda: (boxes['states'].last
                                          and boxes['states'].last.step >= until),
                                 until * PERIOD + 30.0, f'robot state at step {until}')
            except TimeoutError as err:
                raise TimeoutError(f'{err}\n' + '\n'.join(f'--- {p.name}:\n{p.tail()}'
                                                          for p in procs)) from None
            boxes['procs'] = {p.name: p for p in procs}
            yield boxes
        finally:
            for proc in reversed(procs):
                proc.stop()


@pytest.fixture(scope='module')
def loop() -> Iterator[dict]:
    request = NegotiationRequest(
        resource='mk1', agent='commander', sentence='Can you please not use mk1 from step 7 '
        'to 10?', intervals=[StepInterval(first=7, last=10)])
    with closed_loop(PLANS['compromise'], [], STEPS, request) as boxes:
        boxes['probe'].spin_until(lambda: len(boxes['observations']) >= 12, 5.0,
                                  '12 observations')
        yield boxes


def test_the_robot_state_advances_along_the_plan(loop):
    usar_scenario = load_scenario('usar')
    plan = PLANS['compromise']
    states = {m.step: m for m in loop['states'].messages}
    assert list(states) == list(range(len(states))), list(states)  # one per step, from 0
    task = load_task(usar_scenario.robot.domain, usar_scenario.robot.problem)
    path = run_plan([task.variants(a.split()[0], a.split()[1:]) for a in plan], task.init).states
    assert states[0].outcome == RobotState.NONE and not states[0].last_action.action
    assert atoms(states[0]) == {str(f) for f in task.facts_of(path[0])}
    # the robot's view, mk1 aside (the commander moves it: not in the robot's own simulation)
    for k, action in enumerate(plan, start=1):
        msg = states[k]
        assert msg.agent == 'robot'
        assert ' '.join((msg.last_action.action, *msg.last_action.arguments)) == action, k
        assert msg.last_action.step == k
        assert msg.outcome == RobotState.SUCCEEDED, (k, msg.reason)
        assert atoms(msg, 'mk1') == {str(f) for f in task.facts_of(path[k])
                                     if 'mk1' not in f.args}, k
        assert ('(at mk1 room2)' in atoms(msg)) == (k < 11), k  # the commander took it at 11
    after = states[len(plan) + 1]
    assert after.last_action.action == 'noop' and after.outcome == RobotState.SUCCEEDED
    assert '(conducted_triage robot hall3)' in atoms(after)
    assert '(at mk2 hall3)' in atoms(after)


def test_world_steps_arrive_in_order_without_conflicts(loop):
    steps = loop['steps'].messages
    assert [m.step for m in steps] == list(range(len(steps)))
    assert len(steps) > STEPS
    for msg in steps[1:]:
        assert [o.action.agent for o in msg.outcomes] == ['commander', 'robot']
        assert all(o.succeeded for o in msg.outcomes), msg
        assert not msg.conflicts
        assert {h.resource for h in msg.holders} == {'mk1', 'mk2'}
    assert {h.resource: h.holder for h in steps[8].holders} == {'mk1': '', 'mk2': 'robot'}


def test_the_commander_negotiated_and_was_observed(loop):
    usar_scenario = load_scenario('usar')
    answer = loop['answers'].messages[0]
    assert answer.agent == 'commander' and answer.accepted and answer.resource == 'mk1'
    assert [(i.first, i.last) for i in answer.intervals] == [(7, 10)]
    steps = loop['steps'].messages
    commander = [next(o for o in m.outcomes if o.action.agent == 'commander') for m in steps[1:]]
    assert [o.action.action for o in commander[6:11]] == ['noop'] * 4 + ['pick_up_medkit']
    observations = loop['observations'].messages
    # Stamped with the world step: the four steps he waited are not observed.
    assert [o.step for o in observations] == [*range(1, 7), *range(11, 17)]
    task = World(usar_scenario).planning_task('commander')
    expected = [op.label for op in astar(task, task.goal).plans[0]]
    assert ['(' + ' '.join((o.action, *o.arguments)) + ')' for o in observations] == expected
    assert all(o.agent == 'commander' for o in observations)


def test_parameters_are_checked_by_the_running_world(loop):
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters

    def set_param(name: str, value: ParameterValue) -> list:
        request = SetParameters.Request(parameters=[Parameter(name=name, value=value)])
        return loop['probe'].call(SetParameters, '/world_node/set_parameters', request).results

    fault = ParameterValue(type=ParameterType.PARAMETER_STRING_ARRAY,
                           string_array_value=['take mk1 at 3'])
    result = set_param('faults', fault)[0]
    assert not result.successful and 'configured' in result.reason
    period = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=0.0)
    assert not set_param('step_period', period)[0].successful  # out of range


def test_a_fault_makes_the_robots_pick_up_fail_and_the_human_stays_in_sync():
    # mk2 is taken from room3 at step 3: the compromise plan's pick-up at step 7 fails
    with closed_loop(PLANS['compromise'], ['faults:=["take mk2 by intruder at 3"]'],
                     8) as boxes:
        boxes['probe'].spin_until(lambda: len(boxes['observations']) >= 7, 5.0,
                                  '7 observations')
        human = boxes['procs']['human_sim']
        assert 'out of sync' not in human.output, human.tail()
    states = {m.step: m for m in boxes['states'].messages}
    assert all(states[k].outcome == RobotState.SUCCEEDED for k in range(1, 7))
    assert states[7].last_action.action == 'pick_up_medkit'
    assert states[7].outcome == RobotState.FAILED
    assert states[7].reason == 'unmet (at mk2 room3)'
    assert '(has robot mk2)' not in atoms(states[7]) and '(at robot room3)' in atoms(states[7])
    steps = {m.step: m for m in boxes['steps'].messages}
    assert {h.resource: h.holder for h in steps[3].holders} == {'mk1': '', 'mk2': 'intruder'}
    # the commander (replica replays the take from the holders) went on unhindered
    assert [o.step for o in boxes['observations'].messages][:7] == list(range(1, 8))
    commander = [next(o for o in steps[k].outcomes if o.action.agent == 'commander')
                 for k in range(1, 8)]
    assert all(o.succeeded for o in commander)
    assert commander[6].action.action == 'pick_up_medkit'
