"""Round trips between cohab_msgs messages and core types (msg_convert)."""

import math

import pytest
from cohab_core.errors import BeliefModelError, ProfileError
from cohab_core.human import BeliefSnapshot, Hypothesis, Observation
from cohab_core.profile import ProfileKind, ProfileSet, ResourceProfile
from cohab_core.scenario import resolve
from cohab_core.task import Fact, Literal
from cohab_ros.msg_convert import (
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

from cohab_msgs.msg import GroundAtom, HumanAction

USAR = resolve('usar').parent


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
    goal = (Literal(Fact('conducted_triage', ('commander', 'room5'))),
            Literal(Fact('has_medkit', ('commander',)), False))
    belief = BeliefSnapshot(
        'commander', (Fact('at', ('commander', 'room5')), Fact('at', ('mk1', 'room2'))),
        (Hypothesis(goal, 0.75), Hypothesis(goal[:1], 0.25)),
        (Observation('commander', 'move', ('commander', 'room8', 'room5'), 1),), 1)
    msg = belief_to_msg(belief)
    assert msg.step == 1
    assert belief_from_msg(msg) == belief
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
