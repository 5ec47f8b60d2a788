"""Round trips between cohab_msgs messages and core types (msg_convert, planner_node)."""

import math
from pathlib import Path

import pytest
from cohab_belief.belief import Observation, load_beliefs
from cohab_belief.errors import BeliefModelError
from cohab_belief.msg_convert import (
    belief_from_msg,
    belief_to_msg,
    fact_from_msg,
    fact_to_msg,
    goal_from_msg,
    goal_to_msg,
    observation_from_msg,
    observation_to_msg,
    profiles_from_msg,
    profiles_to_msg,
)
from cohab_belief.profile import ProfileError, ProfileKind, ProfileSet, ResourceProfile
from cohab_belief.scenario import load_scenario
from cohab_belief.task import Fact, Literal, Operator

from cohab_msgs.msg import GroundAtom, HumanAction

USAR = Path(__file__).resolve().parents[1] / 'scenarios' / 'usar'


def profile_set() -> ProfileSet:
    return ProfileSet(3, (
        ResourceProfile('mk1', ProfileKind.USAGE, (0.0, 0.25, 1.0), None, 'commander', 1.0),
        ResourceProfile('mk1', ProfileKind.FLUENT, (1.0, 0.75, 0.0), Fact('at', ('mk1', 'room2')),
                        'commander', 0.5, True),
    ))


def test_fact_round_trip_and_bad_name() -> None:
    fact = Fact('at', ('mk1', 'room1'))
    assert fact_from_msg(fact_to_msg(fact)) == fact
    assert fact_from_msg(GroundAtom(predicate='AT', arguments=['MK1', 'Room1'])) == fact
    with pytest.raises(BeliefModelError, match=r'GroundAtom\.predicate'):
        fact_from_msg(GroundAtom(predicate='', arguments=['mk1']))
    with pytest.raises(BeliefModelError, match=r'GroundAtom\.arguments\[1\]'):
        fact_from_msg(GroundAtom(predicate='at', arguments=['mk1', 'a b']))


def test_goal_round_trip() -> None:
    goal = (Literal(Fact('conducted_triage', ('commander', 'room1'))),
            Literal(Fact('has_medkit', ('commander',)), positive=False))
    msg = goal_to_msg(goal, 0.25)
    assert msg.name == '(conducted_triage commander room1) & (not (has_medkit commander))'
    assert [lit.negated for lit in msg.literals] == [False, True]
    assert goal_from_msg(msg) == (goal, 0.25)
    msg.probability = math.nan
    with pytest.raises(BeliefModelError, match=r'Goal\.probability'):
        goal_from_msg(msg)


def test_observation_round_trip_and_blank_argument() -> None:
    obs = Observation('commander', 'move', ('commander', 'room8', 'room5'), 1)
    assert observation_from_msg(observation_to_msg(obs)) == obs
    msg = HumanAction(agent='commander', action='move', arguments=['commander', ''], step=1)
    with pytest.raises(BeliefModelError, match=r'HumanAction\.arguments\[1\]'):
        observation_from_msg(msg)


def test_belief_round_trip() -> None:
    belief = load_beliefs(load_scenario(USAR))['commander']
    assert belief.observe(Observation('commander', 'move', ('commander', 'room8', 'room5'))
                          ).accepted
    belief.observe(Observation('commander', 'move', ('commander', 'room1', 'hall1')))  # rejected
    msg = belief_to_msg(belief)
    assert msg.step == 1 and len(msg.rejected) == 1
    snap = belief_from_msg(msg)
    assert snap.agent == 'commander'
    assert snap.observations == tuple(belief.observations)
    assert snap.hypotheses == belief.hypotheses
    assert list(snap.state) == belief.believed_facts()
    msg.step = 5
    with pytest.raises(BeliefModelError, match=r'BeliefState\.step'):
        belief_from_msg(msg)


def test_profiles_round_trip() -> None:
    profiles = profile_set()
    msg = profiles_to_msg(profiles)
    assert msg.origin_step == 3
    assert msg.profiles[0].kind == msg.profiles[0].USAGE and msg.profiles[0].fluent.predicate == ''
    assert msg.profiles[1].kind == msg.profiles[1].FLUENT and msg.profiles[1].zero_conflict
    assert profiles_from_msg(msg) == profiles


def test_nan_profile_is_rejected_naming_the_field() -> None:
    msg = profiles_to_msg(profile_set())
    msg.profiles[1].probability = [1.0, math.nan, 0.0]
    with pytest.raises(ProfileError,
                       match=r'ResourceProfiles\.profiles\[1\]\.probability\[1\]: nan'):
        profiles_from_msg(msg)


@pytest.mark.parametrize(('field', 'value', 'error'), [
    ('probability', [0.0, 1.5, 0.0], r'profiles\[0\]\.probability\[1\]: 1\.5 is not in'),
    ('probability', [0.0, 0.5], r'ResourceProfiles\.profiles: lengths differ'),
    ('probability', [], r'profiles\[0\]\.probability: no values'),
    ('kind', 7, r'profiles\[0\]\.kind: 7'),
    ('priority', 2.0, r'profiles\[0\]\.priority'),
    ('resource', '', r'profiles\[0\]\.resource'),
    ('fluent', GroundAtom(predicate='at', arguments=['mk1', 'room2']),
     r'profiles\[0\]\.fluent: a USAGE profile has no fluent'),
])
def test_bad_profiles_are_rejected(field: str, value: object, error: str) -> None:
    msg = profiles_to_msg(profile_set())
    setattr(msg.profiles[0], field, value)
    with pytest.raises(ProfileError, match=error):
        profiles_from_msg(msg)


def test_plan_result_to_robot_plan() -> None:
    planner_node = pytest.importorskip('cohab_planner.planner_node')
    from cohab_planner.result import NegotiationRequest, PlanResult, StepInterval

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
    assert nego.sentence == 'Can you please not use mk1 from step 7 to 9?'
