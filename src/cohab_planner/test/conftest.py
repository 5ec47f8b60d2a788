"""Shared fixtures and helpers: the paper's USAR problem, profiles and listings (section 3)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import pytest
from cohab_core.pddl import load_task
from cohab_core.profile import ProfileKind, ProfileSet, ResourceProfile, make_set
from cohab_core.scenario import load_scenario, resolve
from cohab_core.task import Fact, Operator
from cohab_planner.problem import PlanningProblem, preset
from cohab_planner.profiles_io import read_profiles

USAR = resolve('usar').parent
DATA = Path(__file__).parent / 'data' / 'commander_profiles.yaml'
"""The commander's predicted plan as a profiles file; ``commander_profiles()`` checks it."""

COMPROMISE = """01 MOVE_ROBOT_ROOM1_HALL1
02 MOVE_ROBOT_HALL1_HALL2
03 MOVE_ROBOT_HALL2_HALL3
04 MOVE_ROBOT_HALL3_HALL4
05 MOVE_REVERSE_ROBOT_HALL4_ROOM4
06 MOVE_REVERSE_ROBOT_ROOM4_ROOM3
07 PICK_UP_MEDKIT_ROBOT_MK2_ROOM3
08 MOVE_ROBOT_ROOM3_ROOM4
09 MOVE_ROBOT_ROOM4_HALL4
10 MOVE_REVERSE_ROBOT_HALL4_HALL3
11 CONDUCT_TRIAGE_ROBOT_HALL3
12 DROP_OFF_ROBOT_MK2_HALL3""".splitlines()
"""Section 3.1, T = 12."""

OPPORTUNISM = [f'{t:02d} NOOP' for t in range(1, 14)] + """14 PICK_UP_MEDKIT_ROBOT_MK1_ROOM1
15 MOVE_ROBOT_ROOM1_HALL1
16 MOVE_ROBOT_HALL1_HALL2
17 MOVE_ROBOT_HALL2_HALL3
18 CONDUCT_TRIAGE_ROBOT_HALL3
19 DROP_OFF_ROBOT_MK1_HALL3
20 NOOP""".splitlines()
"""Section 3.2, T = 20."""

NEGOTIATION = """01 MOVE_ROBOT_ROOM1_HALL1
02 MOVE_ROBOT_HALL1_HALL2
03 MOVE_REVERSE_ROBOT_HALL2_ROOM2
04 PICK_UP_MEDKIT_ROBOT_MK1_ROOM2
05 MOVE_ROBOT_ROOM2_HALL2
06 MOVE_ROBOT_HALL2_HALL3
07 CONDUCT_TRIAGE_ROBOT_HALL3
08 MOVE_REVERSE_ROBOT_HALL3_HALL2
09 MOVE_REVERSE_ROBOT_HALL2_ROOM2
10 DROP_OFF_ROBOT_MK1_ROOM2
11 NOOP
12 NOOP""".splitlines()
"""Section 3.3, T = 12."""

LISTINGS = {'compromise': COMPROMISE, 'opportunism': OPPORTUNISM, 'negotiation': NEGOTIATION}


def commander_profiles(length: int = 14) -> ProfileSet:
    """Build the commander's predicted plan (mk1 held 7..12, dropped in room1) by hand."""
    usage, fluent = ProfileKind.USAGE, ProfileKind.FLUENT
    steps = range(length)
    return make_set(0, [
        ResourceProfile('mk1', usage, [float(7 <= t <= 12) for t in steps], None, 'commander'),
        ResourceProfile('mk1', fluent, [float(t <= 6) for t in steps],
                        Fact('at', ('mk1', 'room2')), 'commander'),
        ResourceProfile('mk1', fluent, [float(t >= 13) for t in steps],
                        Fact('at', ('mk1', 'room1')), 'commander'),
        ResourceProfile('mk2', fluent, [1.0] * length, Fact('at', ('mk2', 'room3')),
                        'commander'),
    ])


@pytest.fixture(scope='session')
def usar():
    """The bundled scenario and the robot's ground task."""
    scenario = load_scenario(USAR)
    return scenario, load_task(scenario.robot.domain, scenario.robot.problem)


def paper(usar, behaviour: str = 'compromise', horizon: int | None = None,
          profiles: ProfileSet | None = None, **weights: float) -> PlanningProblem:
    """The robot's problem of section 3 (default: the profiles of ``DATA``, preset T)."""
    scenario, task = usar
    w, default = preset(behaviour, **weights)
    return PlanningProblem(task, horizon or default, profiles or read_profiles(DATA),
                           scenario.resources, 'robot', w, behaviour)


def indices(problem: PlanningProblem, steps: Sequence[Operator | None]) -> list[int | None]:
    """A plan's steps as operator indices of ``problem`` (None: a no-op)."""
    index = {op: k for k, op in enumerate(problem.operators)}
    return [None if op is None else index[op] for op in steps]
