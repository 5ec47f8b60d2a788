"""Planning problems on generated buildings (``cohab_core.building``) for the tests."""

from __future__ import annotations

from pathlib import Path

from cohab_core.building import Building, BuildingSpec, generate, write
from cohab_core.names import load_agent_task
from cohab_core.profile import ProfileKind, ResourceProfile, make_set
from cohab_core.scenario import load_scenario
from cohab_core.task import Fact
from cohab_planner.problem import PlanningProblem, preset


def building_problem(folder: Path, spec: BuildingSpec, horizon: int,
                     behaviour: str = 'compromise') -> tuple[Building, PlanningProblem]:
    """The robot's problem in the building of ``spec``: every item stays where it lies.

    One human's profiles say each item is at its place throughout and nothing is in use.
    """
    building = generate(spec)
    scenario = load_scenario(write(building, folder / spec.name))
    task = load_agent_task(scenario, scenario.robot)
    steps = horizon + 1
    profiles = [ResourceProfile(item, ProfileKind.FLUENT, (1.0,) * steps,
                                Fact('at', (item, where)), 'human1')
                for item, (_, where) in building.items.items()]
    profiles += [ResourceProfile(lam, ProfileKind.USAGE, (0.0,) * steps, None, 'human1')
                 for lam in building.resources]
    weights, _ = preset(behaviour)
    return building, PlanningProblem(task, horizon, make_set(0, profiles), scenario.resources,
                                     'robot', weights, behaviour)
