"""Round trips between cohab_msgs messages and core types (cohab_ros.convert)."""

import math

import pytest
from cohab_core.errors import MessageError
from cohab_core.human import BeliefSnapshot, Hypothesis, Observation
from cohab_core.plan import Step
from cohab_core.prediction import PredictedPlan
from cohab_core.profile import ProfileKind, ProfileSet, ResourceProfile
from cohab_core.scenario import resolve
from cohab_core.task import Fact, Literal
from cohab_ros.convert.goals import fact_from_msg, fact_to_msg, goal_from_msg, goal_to_msg
from cohab_ros.convert.observations import (
    belief_from_msg,
    belief_to_msg,
    observation_from_msg,
    observation_to_msg,
)
from cohab_ros.convert.predicted import predicted_plans_from_msg, predicted_plans_to_msg
from cohab_ros.convert.profiles import profiles_from_msg, profiles_to_msg

from cohab_msgs.msg import GroundAtom, HumanAction, PredictedPlans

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
    with pytest.raises(MessageError, match=r'GroundAtom\.predicate'):
        fact_from_msg(GroundAtom(predicate='', arguments=['mk1']))
    with pytest.raises(MessageError, match=r'GroundAtom\.arguments\[1\]'):
        fact_from_msg(GroundAtom(predicate='at', arguments=['mk1', 'a b']))


def test_goal_round_trip() -> None:
    goal = (Literal(Fact('conducted_triage', ('commander', 'room1'))),
            Literal(Fact('has_medkit', ('commander',)), positive=False))
    msg = goal_to_msg(goal, 0.25)
    assert msg.name == '(conducted_triage commander room1) & (not (has_medkit commander))'
    assert [lit.negated for lit in msg.literals] == [False, True]
    assert goal_from_msg(msg) == (goal, 0.25)
    msg.probability = math.nan
    with pytest.raises(MessageError, match=r'Goal\.probability'):
        goal_from_msg(msg)


def test_observation_round_trip_and_blank_argument() -> None:
    obs = Observation('commander', 'move', ('commander', 'room8', 'room5'), 1)
    assert observation_from_msg(observation_to_msg(obs)) == obs
    msg = HumanAction(agent='commander', action='move', arguments=['commander', ''], step=1)
    with pytest.raises(MessageError, match=r'HumanAction\.arguments\[1\]'):
        observation_from_msg(msg)


def test_belief_round_trip() -> None:
    goal = (Literal(Fact('conducted_triage', ('commander', 'room5'))),
            Literal(Fact('has_medkit', ('commander',)), False))
    belief = BeliefSnapshot(
        'commander', (Fact('at', ('commander', 'room5')), Fact('at', ('mk1', 'room2'))),
        (Hypothesis(goal, 0.75), Hypothesis(goal[:1], 0.25)),
        (Observation('commander', 'move', ('commander', 'room8', 'room5'), 1),), 1, 3)
    msg = belief_to_msg(belief)
    assert (msg.step, msg.heard_step) == (1, 3)
    assert belief_from_msg(msg) == belief
    msg.step = 5
    with pytest.raises(MessageError, match=r'BeliefState\.step'):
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
    with pytest.raises(MessageError,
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
    with pytest.raises(MessageError, match=error):
        profiles_from_msg(msg)


TRIAGE = (Literal(Fact('conducted_triage', ('commander', 'room1')), True),)
MEDKIT = (Literal(Fact('has_medkit', ('commander',)), False),
          Literal(Fact('at', ('commander', 'hall4')), True))


def moves(*halls: int) -> tuple[Step, ...]:
    return tuple(Step(i, 'move', ('commander', f'hall{h}', f'hall{h + 1}'))
                 for i, h in enumerate(halls, start=1))


def predicted() -> tuple[PredictedPlan, ...]:
    return (PredictedPlan('commander', MEDKIT, 0.4, 0.4, moves(1, 2, 3, 4), 4, 5),
            PredictedPlan('commander', TRIAGE, 0.6, 0.3, moves(1, 2), 2, 5),
            PredictedPlan('commander', TRIAGE, 0.6, 0.3, moves(2, 3), 3, 5))


def test_predicted_plans_round_trip() -> None:
    """Step i of a plan is the action of clock step origin + i; capped plans keep length."""
    msg = predicted_plans_to_msg('commander', 5, predicted())
    assert isinstance(msg, PredictedPlans)
    assert (msg.agent, msg.origin_step, len(msg.plans)) == ('commander', 5, 3)
    assert [p.weight for p in msg.plans] == [0.4, 0.3, 0.3]
    assert [s.step for s in msg.plans[0].steps] == [6, 7, 8, 9]
    assert msg.plans[0].steps[0].agent == 'commander'
    assert msg.plans[0].goal.probability == 0.4 and msg.plans[2].length == 3
    agent, origin, plans = predicted_plans_from_msg(msg)
    assert (agent, origin, plans) == ('commander', 5, predicted())
    assert predicted_plans_to_msg('commander', 0, ()).plans == []


@pytest.mark.parametrize(('change', 'error'), [
    (lambda m: setattr(m, 'agent', ' '), r"PredictedPlans.agent: ' '"),
    (lambda m: setattr(m.plans[0], 'weight', math.nan), r'plans\[0\].weight: nan'),
    (lambda m: setattr(m.plans[1], 'weight', 1.5), r'plans\[1\].weight: 1.5'),
    (lambda m: setattr(m.plans[0].steps[1], 'step', 9), r'plans\[0\].steps\[1\].step: 9, '
                                                        r'expected 7'),
    (lambda m: setattr(m.plans[0].steps[0], 'action', 'fly away'),
     r"plans\[0\].steps\[0\].action: 'fly away'"),
    (lambda m: setattr(m.plans[0].steps[0], 'arguments', ['a', '']),
     r'plans\[0\].steps\[0\].arguments\[1\]'),
    (lambda m: setattr(m.plans[0], 'length', 1), r'plans\[0\].length: 1 < 4 steps'),
    (lambda m: m.plans[0].goal.literals.clear(), r'plans\[0\].goal.literals: empty goal'),
])
def test_bad_predicted_plans_are_rejected(change, error: str) -> None:
    msg = predicted_plans_to_msg('commander', 5, predicted())
    change(msg)
    with pytest.raises(MessageError, match=error):
        predicted_plans_from_msg(msg)


def test_logged_values_are_clipped():
    """A 100 KB field is cut to LOG_VALUE_LIMIT characters in a log line."""
    from cohab_ros.node_setup import LOG_VALUE_LIMIT, clipped

    assert clipped('move') == 'move' and clipped(['a', 'b']) == "['a', 'b']"
    huge = 'x' * 100_000
    text = clipped(huge)
    assert len(text) < LOG_VALUE_LIMIT + 40 and text.endswith('... (100000 characters)')
