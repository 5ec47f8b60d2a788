"""Hostile ResourceProfiles messages into the planner (property-based, hypothesis).

Every generated message goes the planner node's way, without the node: ``profiles_from_msg``,
then, as in the closed loop, rebased onto a robot state's step with lost fluents forgotten
(or, open loop, as it came), the accepted negotiation steps kept, and a ``PlanningProblem``
built for the bundled USAR robot at a horizon and behaviour of its own; a refused
negotiation falls back to compromise. Values are NaN, ±inf, negative, above 1, subnormal;
arrays empty, of different lengths, up to a million values; resources and fluents unknown
or malformed; steps at the uint32 edges. Nothing is solved (the encodings have their own
property tests): what is checked is that a message is accepted into a problem whose tables
are in [0, 1] over 0..T, or refused with one ``CohabError`` line of at most
``MESSAGE_LIMIT`` characters. Derandomised, no example database.
"""

from __future__ import annotations

import array
import math

import pytest
from cohab_core.errors import CohabError, PlanningError
from cohab_core.names import load_agent_task
from cohab_core.scenario import load_scenario
from cohab_core.task import Fact
from cohab_planner.execution import forget_fluents, keep_agreements
from cohab_planner.negotiation import without_negotiation
from cohab_planner.problem import BEHAVIOURS, MAX_HORIZON, PlanningProblem, preset
from cohab_planner.profiles_io import loads
from cohab_ros.convert.names import MAX_PROFILE_STEPS
from cohab_ros.convert.profiles import profiles_from_msg
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from cohab_msgs.msg import GroundAtom, ResourceProfile, ResourceProfiles

MESSAGE_LIMIT = 1000
"""The longest error text accepted: one clear line, not an echo of a huge field."""
UINT32_MAX = 2**32 - 1
FUZZ = settings(deadline=None,  # the number of examples: the profile (conftest.py)
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

SCENARIO = load_scenario('usar')
TASK = load_agent_task(SCENARIO, SCENARIO.robot)
XI = [f for f in TASK.facts if SCENARIO.resources.influenced(f) is not None]
"""The robot's resource fluents ξ, e.g. (at mk1 room2)."""

STEPS = st.one_of(st.sampled_from([0, 1, 2, 2**31 - 1, 2**31, UINT32_MAX - 1, UINT32_MAX]),
                  st.integers(0, UINT32_MAX))
GOOD = st.sampled_from([0.0, 1.0, 0.5, 0.25, 0.01, 0.009999, 1e-9])
BAD = st.sampled_from([math.nan, -math.nan, math.inf, -math.inf, -0.0, -1e-300, 5e-324,
                       1.0000000000000002, 2.0, -1.0, 1e308, -1e308])
VALUES = st.one_of(GOOD, GOOD, GOOD, BAD, st.floats())
RESOURCES = st.one_of(st.sampled_from(['mk1', 'mk2']), st.sampled_from(
    ['MK1', ' mk2 ', 'mk9', 'robot', 'room1', '', ' ', 'mk1\n', 'mk 1', 'mk1()', '\x00',
     'x' * 256, 'x' * 257, 'ä' * 100_000]))
FLUENT_ATOMS = st.one_of(
    st.sampled_from(XI).map(lambda f: GroundAtom(predicate=f.predicate, arguments=list(f.args))),
    st.builds(GroundAtom, predicate=st.sampled_from(['at', 'AT', 'has', 'nowhere', '', '(at']),
              arguments=st.lists(st.sampled_from(['mk1', 'mk2', 'room2', 'room99', 'robot', '',
                                                  'a b', 'x' * 300]), max_size=3)))
AGENTS = st.sampled_from(['commander', 'medic', '', 'robot', 'Commander ', 'com mander',
                          'y' * 300])
PRIORITIES = st.one_of(st.sampled_from([1.0, 0.5, 0.0, 5e-324]), BAD)
HUGE = st.sampled_from([MAX_PROFILE_STEPS, MAX_PROFILE_STEPS + 1, 1_000_000])
LENGTHS = st.integers(0, 49).flatmap(lambda dice: HUGE if dice == 0 else st.one_of(
    st.sampled_from([0, 1, 2, 13, 14, 201, 202]), st.integers(1, 40)))
"""Profile lengths, one in 50 at or above the bound (each costs tens of milliseconds)."""


@st.composite
def profile_messages(draw) -> ResourceProfiles:
    """A message of 0..4 profiles, mostly of one length and valid kinds, fluents, values."""
    common = draw(LENGTHS)
    profiles = []
    for _ in range(draw(st.integers(0, 4))):
        kind = draw(st.one_of(st.sampled_from([0, 1]), st.integers(2, 255)))
        wrong = draw(st.integers(0, 9)) == 0  # a fluent on a USAGE profile or none on FLUENT
        fluent = draw(FLUENT_ATOMS) if (kind == 1) != wrong else GroundAtom()
        length = common if draw(st.integers(0, 9)) else draw(LENGTHS)
        pattern = draw(st.lists(VALUES, min_size=1, max_size=5))
        values = array.array('d', pattern) * (length // len(pattern) + 1)
        profiles.append(ResourceProfile(
            resource=draw(RESOURCES), kind=kind, fluent=fluent, probability=values[:length],
            source_agent=draw(AGENTS), priority=draw(PRIORITIES),
            zero_conflict=draw(st.booleans())))
    return ResourceProfiles(origin_step=draw(STEPS), profiles=profiles)


def one_clear_line(err: CohabError) -> None:
    text = str(err)
    assert text and '\n' not in text and len(text.splitlines()) == 1, repr(text[:300])
    assert len(text) <= MESSAGE_LIMIT, f'{len(text)} characters: {text[:300]!r}...'


def planner_intake(msg: ResourceProfiles, robot_step: int | None, lost: list[Fact],
                   granted: dict, horizon: int, behaviour: str,
                   refused: bool) -> PlanningProblem:
    """The profiles of a message as the planner node plans with them (``_problem``)."""
    profiles = profiles_from_msg(msg)
    weights, horizon = preset(behaviour, horizon)
    if robot_step is not None:
        profiles = forget_fluents(profiles.rebased(robot_step, horizon + 1), lost)
    profiles = keep_agreements(profiles, granted)
    problem = PlanningProblem(TASK, horizon, profiles, SCENARIO.resources,
                              SCENARIO.robot.agent, weights, behaviour)
    return without_negotiation(problem) if behaviour == 'negotiation' and refused else problem


def grants(origin_steps: st.SearchStrategy[int]) -> st.SearchStrategy[dict]:
    """Accepted negotiation steps: (human, resource) -> absolute steps."""
    return st.dictionaries(st.tuples(AGENTS, RESOURCES), st.lists(origin_steps, max_size=4),
                           max_size=2)


@FUZZ
@given(msg=profile_messages(), robot_step=st.one_of(st.none(), STEPS),
       lost=st.lists(st.sampled_from(XI), max_size=3), granted=grants(STEPS),
       horizon=st.one_of(st.sampled_from([1, 12, 20, MAX_HORIZON]), st.integers(1, 40)),
       behaviour=st.sampled_from(BEHAVIOURS), refused=st.booleans())
@example(msg=ResourceProfiles(origin_step=UINT32_MAX, profiles=[ResourceProfile(
    resource='mk1', probability=array.array('d', [0.5]) * MAX_PROFILE_STEPS)]),
    robot_step=0, lost=[], granted={('', 'mk1'): [UINT32_MAX]}, horizon=MAX_HORIZON,
    behaviour='negotiation', refused=False)
@example(msg=ResourceProfiles(origin_step=0, profiles=[ResourceProfile(
    resource='mk1', probability=array.array('d', [0.5]) * 1_000_000)]),
    robot_step=None, lost=[], granted={}, horizon=1, behaviour='compromise', refused=False)
@example(msg=ResourceProfiles(origin_step=0, profiles=[ResourceProfile(
    resource='mk1', probability=[0.5, 0.5]), ResourceProfile(
    resource='mk1', probability=[0.5, 0.5])]),
    robot_step=None, lost=[], granted={}, horizon=1, behaviour='compromise', refused=False)
def test_resource_profiles_into_the_planner(msg, robot_step, lost, granted, horizon, behaviour,
                                            refused):
    try:
        problem = planner_intake(msg, robot_step, lost, granted, horizon, behaviour, refused)
    except CohabError as err:
        one_clear_line(err)
        return
    T = problem.horizon
    tables = [*problem.usage.values(), *problem.fluent.values()]
    assert all(len(t) == T + 1 and all(0.0 <= v <= 1.0 for v in t) for t in tables)
    assert all(0 <= t <= T for steps in problem.forbidden.values() for t in steps)
    assert set(problem.usage) == set(SCENARIO.resources.objects)
    terms = problem.objective([None] * T)  # the all-NOOP plan is always valid
    assert all(math.isfinite(v) for v in terms.values()), terms



def test_profiles_file_reader_error_is_one_line():
    with pytest.raises(PlanningError) as info:
        loads('origin_step: 0\x0b\nprofiles: []\n', 'profiles.yaml')
    assert '\n' not in str(info.value) and str(info.value).startswith('profiles.yaml:1: ')
