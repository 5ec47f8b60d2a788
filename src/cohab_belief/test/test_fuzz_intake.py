"""Hostile HumanAction messages into the belief node's intake (property-based, hypothesis).

Every generated message goes through what ``belief_node._on_observation`` does with one,
without the node: the agent check, ``observation_from_msg``, ``HumanBelief.check`` and
``HumanBelief.observe`` on the USAR commander's belief (reset before each case). Fields are
arbitrary: empty, blank, huge, any Unicode (control characters, NUL, line separators),
known names in odd cases and padding, steps at the uint32 edges. The only exception
allowed is ``CohabError``, its text one line (of at most ``MESSAGE_LIMIT`` characters: a
known failure, marked xfail). Derandomised, no example database.
"""

from __future__ import annotations

import pytest
from cohab_belief.belief import load_beliefs
from cohab_core.errors import BeliefModelError, CohabError
from cohab_core.scenario import load_scenario
from cohab_ros.convert.names import MAX_ARGUMENTS, MAX_NAME_LENGTH
from cohab_ros.convert.observations import observation_from_msg
from hypothesis import HealthCheck, event, example, given, settings
from hypothesis import strategies as st

from cohab_msgs.msg import HumanAction

MESSAGE_LIMIT = 1000
"""The longest error text accepted: one clear line, not an echo of a huge field."""
UINT32_MAX = 2**32 - 1
FUZZ = settings(deadline=None,  # the number of examples: the profile (conftest.py)
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.large_base_example])

BELIEF = load_beliefs(load_scenario('usar'))['commander']
ACTIONS = sorted(BELIEF.problem.domain.actions)
OBJECTS = sorted(BELIEF.problem.objects)
ODD = ['', ' ', '\t', '\n', '\r\n', '\x00', '\x1b[31m', '\u2028', '\x85', '\x0b', 'İ', 'ß',
       '\ufeff', '()', '(', ')', ';', '?l', '-', "'", '\\', '%s', '{0}']
"""Characters and snippets that have broken parsers, terminals and log formats."""


def name_like(pool: list[str]) -> st.SearchStrategy[str]:
    """A name of ``pool`` as is, in odd case or padding, glued to odd text, huge, or anything."""
    valid = st.sampled_from(pool)
    return st.one_of(
        valid, valid, valid.map(str.upper),
        st.builds(lambda a, b, c: a + b + c, st.sampled_from(ODD), valid, st.sampled_from(ODD)),
        st.sampled_from(ODD), st.text(max_size=30),
        st.builds(lambda unit, n: unit * n, st.sampled_from(['x', 'ä', ' ', 'room1']),
                  st.sampled_from([MAX_NAME_LENGTH, MAX_NAME_LENGTH + 1, 100_000])))




def mostly(usual: st.SearchStrategy, other: st.SearchStrategy) -> st.SearchStrategy:
    """``usual`` three times in four, else ``other`` (one_of would weigh their branches)."""
    return st.tuples(st.integers(0, 3), usual, other).map(lambda t: t[1] if t[0] else t[2])


AGENTS = mostly(st.sampled_from(['commander', ' Commander ', 'COMMANDER']),
                name_like(['commander', 'robot']))
"""The belief's agent mostly: other agents are dropped before the conversion."""
ACTION_NAMES = mostly(st.sampled_from(ACTIONS), name_like(ACTIONS))
ARGUMENTS = st.one_of(
    st.permutations(['commander', 'room8', 'room5']),  # (move commander room8 room5) applies
    st.lists(st.sampled_from(OBJECTS), min_size=2, max_size=3),
    st.lists(name_like(OBJECTS), max_size=5),
    st.builds(lambda a, n: [a] * n, name_like(OBJECTS),
              st.sampled_from([MAX_ARGUMENTS, MAX_ARGUMENTS + 1, 10_000])))
STEPS = st.one_of(st.sampled_from([0, 1, 2, 2**31, UINT32_MAX - 1, UINT32_MAX]),
                  st.integers(0, UINT32_MAX))


def one_line(err: CohabError) -> str:
    text = str(err)
    assert text and '\n' not in text and len(text.splitlines()) == 1, repr(text[:300])
    return text


def belief_node_intake(msg: HumanAction) -> str:
    """What belief_node._on_observation does with a message: the verdict, or an error."""
    BELIEF.reset()
    if msg.agent.strip().lower() != BELIEF.agent:
        return 'another agent'
    obs = observation_from_msg(msg)
    BELIEF.check(obs)
    result = BELIEF.observe(obs)
    return 'accepted' if result.accepted else result.reason


def human_actions(test):
    """The fuzzed HumanAction fields, and hand-picked hostile cases."""
    for case in [dict(agent='commander', action='move ' * 20_000, arguments=[], step=1),
                 dict(agent='commander', action='x' * 100_000, arguments=[], step=0),
                 dict(agent='commander', action='move', arguments=['room1'] * 10_000, step=3),
                 dict(agent=' Commander', action='MOVE', arguments=['x' * MAX_NAME_LENGTH] * 3,
                      step=2),
                 dict(agent='commander', action='move', arguments=['commander', 'room8',
                                                                   'room5'], step=UINT32_MAX)]:
        test = example(**case)(test)
    return FUZZ(given(agent=AGENTS, action=ACTION_NAMES, arguments=ARGUMENTS,
                      step=STEPS)(test))


@human_actions
def test_human_action_into_the_belief_node(agent, action, arguments, step):
    msg = HumanAction(agent=agent, action=action, arguments=arguments, step=step)
    try:
        verdict = belief_node_intake(msg)
    except CohabError as err:
        event('refused: ' + str(err).split(':', 2)[-1 if ': ' in str(err) else 0][:40])
        one_line(err)
    else:
        event(verdict if verdict in ('accepted', 'another agent') else 'not applicable')
        assert verdict and '\n' not in verdict


@example(agent='commander', action='move', arguments=['x' * MAX_NAME_LENGTH] * MAX_ARGUMENTS,
         step=1)
@human_actions
def test_belief_node_rejections_are_short(agent, action, arguments, step):
    msg = HumanAction(agent=agent, action=action, arguments=arguments, step=step)
    try:
        belief_node_intake(msg)
    except CohabError as err:
        text = one_line(err)
        assert len(text) <= MESSAGE_LIMIT, f'{len(text)} characters: {text[:200]!r}...'


@FUZZ
@given(action=st.sampled_from(ACTIONS), arguments=st.lists(st.sampled_from(OBJECTS),
                                                            max_size=4), step=STEPS)
def test_known_names_are_judged_not_refused(action, arguments, step):
    """Known names never raise once arity and types fit the schema; else one short line."""
    msg = HumanAction(agent='Commander ', action=action.upper(), arguments=arguments, step=step)
    obs = observation_from_msg(msg)
    assert (obs.agent, obs.action, obs.args, obs.step) == ('commander', action,
                                                           tuple(arguments), step)
    schema = BELIEF.problem.domain.actions[action]
    fits = len(arguments) == len(schema.parameters) and all(
        BELIEF.problem.domain.is_subtype(BELIEF.problem.object_type(a), t)
        for a, (_, t) in zip(arguments, schema.parameters, strict=False))
    if fits:
        assert belief_node_intake(msg)  # accepted or a reason, never an exception
    else:
        with pytest.raises(BeliefModelError) as info:
            belief_node_intake(msg)
        assert len(one_line(info.value)) <= MESSAGE_LIMIT
