"""Hostile messages into the conversions nodes read them with (property-based, hypothesis).

``observation_from_msg`` (HumanAction, the belief node), ``profiles_from_msg``
(ResourceProfiles, the planner) and ``robot_state_from_msg`` (RobotState, the planner and
viz) get arbitrary fields: empty, blank, huge (100 000 characters, 10 000 arguments), any
Unicode (control characters, NUL, line and paragraph separators, characters whose lower
case is longer), valid names in odd cases and spaces, steps at the uint32 edges, NaN and
infinite values. A message converts field for field (names stripped and lower-cased, each
at most ``MAX_NAME_LENGTH`` characters) or is refused with one ``CohabError`` line of at
most ``MESSAGE_LIMIT`` characters naming the field. What the belief node does after the
conversion is fuzzed in cohab_belief's test_fuzz_intake.py. Hypothesis runs derandomised
without an example database: the same cases on every run.
"""

from __future__ import annotations

import array

from cohab_core.errors import BeliefModelError, CohabError
from cohab_core.pddl import load_domain, load_problem
from cohab_ros.convert.names import MAX_ARGUMENTS, MAX_NAME_LENGTH
from cohab_ros.convert.observations import observation_from_msg
from cohab_ros.convert.profiles import profiles_from_msg
from cohab_ros.convert.robot import robot_state_from_msg
from cohab_testing.fixtures import USAR
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from cohab_msgs.msg import AgentAction, GroundAtom, HumanAction, ResourceProfile, RobotState
from cohab_msgs.msg import ResourceProfiles as ProfilesMsg

MESSAGE_LIMIT = 1000
"""The longest error text accepted: one clear line, not an echo of a huge field."""
UINT32_MAX = 2**32 - 1
FUZZ = settings(deadline=None,  # the number of examples: the profile (conftest.py)
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.large_base_example])

COMMANDER = load_problem(USAR / 'commander.pddl', load_domain(USAR / 'domain.pddl'))
ACTIONS = sorted(COMMANDER.domain.actions)
OBJECTS = sorted(COMMANDER.objects)

ODD = ['', ' ', '\t', '\n', '\r\n', '\x00', '\x1b[31m', '\u2028', '\u2029', '\x85', '\x0b',
       '\x1c', 'İ', 'ß', 'ǅ', '\ufeff', '\U0001f600', '()', '(', ')', ';', '?l', '-', '{}',
       "'", '"', '\\', '%s', '{0}']
"""Characters and snippets that have broken parsers, terminals and log formats."""


def huge() -> st.SearchStrategy[str]:
    """One character (or a name) repeated up to 100 000 times."""
    return st.builds(lambda unit, n: unit * n,
                     st.sampled_from(['x', 'ä', '\x00', ' ', '\n', 'commander', 'İ']),
                     st.sampled_from([MAX_NAME_LENGTH, MAX_NAME_LENGTH + 1, 1000, 100_000]))


def name_like(pool: list[str]) -> st.SearchStrategy[str]:
    """A name of ``pool`` as is, in odd case or padding, glued to odd text, or anything."""
    valid = st.sampled_from(pool)
    return st.one_of(
        valid,
        valid.map(str.upper),
        st.builds(lambda a, b, c: a + b + c, st.sampled_from(ODD), valid, st.sampled_from(ODD)),
        st.sampled_from(ODD),
        st.text(max_size=40),
        st.text(st.characters(codec='utf-8'), max_size=20),
        huge())


AGENTS = name_like(['commander', 'robot', 'medic'])
ACTION_NAMES = name_like(ACTIONS)
ARGUMENTS = st.one_of(
    st.lists(name_like(OBJECTS), max_size=6),
    st.builds(lambda a, n: [a] * n, name_like(OBJECTS), st.sampled_from([100, 10_000])))
STEPS = st.one_of(st.sampled_from([0, 1, 2, 2**31 - 1, 2**31, UINT32_MAX - 1, UINT32_MAX]),
                  st.integers(0, UINT32_MAX))


def one_line(err: CohabError) -> None:
    text = str(err)
    assert text and '\n' not in text and len(text.splitlines()) == 1, repr(text[:300])


def one_clear_line(err: CohabError) -> None:
    one_line(err)
    text = str(err)
    assert len(text) <= MESSAGE_LIMIT, f'{len(text)} characters: {text[:300]!r}...'


def human_actions(test):
    """The fuzzed HumanAction fields, and hand-picked hostile ones (huge, a line break)."""
    for case in [dict(agent='commander', action='move ' * 20_000, arguments=[], step=1),
                 dict(agent='commander', action='move', arguments=['commander', 'x\ny' * 50_000],
                      step=1),
                 dict(agent='a\nb', action='move', arguments=[], step=UINT32_MAX),
                 dict(agent='commander', action='x' * 100_000, arguments=[], step=0),
                 dict(agent='commander', action='move', arguments=['room1'] * 10_000, step=3),
                 dict(agent=' Commander', action='MOVE', arguments=['x' * MAX_NAME_LENGTH] * 3,
                      step=2)]:
        test = example(**case)(test)
    return FUZZ(given(agent=AGENTS, action=ACTION_NAMES, arguments=ARGUMENTS, step=STEPS)(test))


@human_actions
def test_human_action_conversion(agent, action, arguments, step):
    msg = HumanAction(agent=agent, action=action, arguments=arguments, step=step)
    try:
        obs = observation_from_msg(msg)
    except BeliefModelError as err:
        one_clear_line(err)
    else:
        assert len(obs.args) == len(arguments) <= MAX_ARGUMENTS and obs.step == step
        for name in (obs.agent, obs.action, *obs.args):
            assert 0 < len(name) <= MAX_NAME_LENGTH, name[:100]
            assert not any(c.isspace() or c in '()' for c in name), repr(name[:100])
        assert obs.action == action.strip().lower() and obs.agent == agent.strip().lower()


# -- the other messages nodes read: ResourceProfiles (planner), RobotState (planner, viz) ----
FLOATS = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                   st.sampled_from([0.0, -0.0, 1.0, 0.5, 1.0000000000000002, -1e-300, 5e-324]))
KINDS = st.one_of(st.sampled_from([0, 1]), st.integers(0, 255))
FLUENTS = st.one_of(st.just(GroundAtom()), st.builds(
    GroundAtom, predicate=name_like(['at', 'has']),
    arguments=st.lists(name_like(['mk1', 'room2']), max_size=3)))
PROBABILITIES = st.one_of(*(st.lists(FLOATS, min_size=n, max_size=n) for n in (0, 1, 3, 13)))
PROFILE_MSGS = st.builds(
    ResourceProfile, resource=name_like(['mk1', 'mk2', 'mk9']), kind=KINDS, fluent=FLUENTS,
    probability=PROBABILITIES.map(lambda values: array.array('d', values)),
    source_agent=st.one_of(st.just(''), AGENTS), priority=FLOATS, zero_conflict=st.booleans())


@FUZZ
@given(origin=STEPS, profiles=st.lists(PROFILE_MSGS, max_size=4))
@example(origin=0, profiles=[ResourceProfile(resource='x' * 100_000,
                                             probability=array.array('d', [0.5]))] * 2)
@example(origin=0, profiles=[ResourceProfile(resource='mk1', source_agent=f'h{i}',
                                             probability=[0.5] * (1 + i // 1999))
                             for i in range(2000)])
@example(origin=UINT32_MAX, profiles=[ResourceProfile(
    resource='mk1', kind=1, probability=[0.5], fluent=GroundAtom(
        predicate='at', arguments=['x' * MAX_NAME_LENGTH] * MAX_ARGUMENTS))] * 2)
def test_resource_profiles_conversion(origin, profiles):
    try:
        converted = profiles_from_msg(ProfilesMsg(origin_step=origin, profiles=profiles))
    except CohabError as err:
        one_clear_line(err)
        return
    assert converted.origin_step == origin and len(converted.profiles) == len(profiles)
    for p, m in zip(converted.profiles, profiles, strict=True):
        assert (p.resource, p.kind.value) == (m.resource.strip().lower(), m.kind)
        assert list(p.values) == list(m.probability) and p.priority == m.priority
        assert all(0.0 <= v <= 1.0 for v in (*p.values, p.priority))


@FUZZ
@given(agent=AGENTS, step=STEPS, outcome=st.integers(0, 255), action=ACTION_NAMES,
       arguments=ARGUMENTS, state=st.lists(st.builds(
           GroundAtom, predicate=name_like(['at', 'has']),
           arguments=st.lists(name_like(OBJECTS), max_size=3)), max_size=4),
       reason=st.text(max_size=20))
def test_robot_state_conversion(agent, step, outcome, action, arguments, state, reason):
    msg = RobotState(agent=agent, step=step, outcome=outcome, state=state, reason=reason,
                     last_action=AgentAction(agent=agent, action=action, arguments=arguments))
    try:
        status = robot_state_from_msg(msg)
    except CohabError as err:
        one_clear_line(err)
    else:
        assert status.agent == agent.strip().lower()
