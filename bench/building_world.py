"""Planning problems on generated buildings (``cohab_core.building``) for the benchmarks.

``building_case(spec, horizon, behaviour)`` writes the scenario to a temporary folder,
grounds the robot's task once and returns a :class:`Case`; ``case.problem(update)`` is the
robot's problem after ``update`` profile updates: every human has done ``update`` steps of
his optimal plan for his believed goal (``building.plan``) and the profiles are those of
the rest of it, origin = ``update``, as recognition with his believed goal as the
singleton Ψ predicts them (README "Step convention": usage in s_{t-1} or s_t, fluents in
both, step 0 reads s_0, the final state persists). The robot stays in its initial state,
as in ``bench/replan.py``. Profiles come from the plans, not from running recognition:
on the largest buildings recognition takes minutes, the planner milliseconds.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

from cohab_core.building import Building, BuildingSpec, RouteStep, generate, plan, write
from cohab_core.names import load_agent_task
from cohab_core.profile import ProfileKind, ResourceProfile, make_set
from cohab_core.scenario import load_scenario
from cohab_core.task import Fact, GroundTask
from cohab_planner.problem import PlanningProblem, preset


@dataclass
class Case:
    """A generated building, its grounded robot task and the humans' plans."""

    building: Building
    task: GroundTask
    resources: object
    horizon: int
    behaviour: str
    plans: dict[str, list[RouteStep]]

    @property
    def locations(self) -> int:
        """Locations of the map."""
        return len(self.building.locations)

    def problem(self, update: int = 0) -> PlanningProblem:
        """The robot's problem after ``update`` profile updates (see the module docstring)."""
        profiles = []
        for human in self.building.humans:
            profiles += _profiles(self.building, human.name, human.start, self.plans[human.name],
                                  update, self.horizon, human.priority)
        weights, _ = preset(self.behaviour)
        return PlanningProblem(self.task, self.horizon, make_set(update, profiles),
                               self.resources, 'robot', weights, self.behaviour)


def building_case(spec: BuildingSpec, horizon: int, behaviour: str = 'compromise') -> Case:
    """Generate, write and load the building of ``spec`` (grounding takes seconds)."""
    building = generate(spec)
    with tempfile.TemporaryDirectory(prefix='cohab_building_') as folder:
        scenario = load_scenario(write(building, Path(folder) / spec.name))
        task = load_agent_task(scenario, scenario.robot)
        resources = scenario.resources
    plans = {h.name: plan(building, h.name, h.start, h.goals) for h in building.humans}
    return Case(building, task, resources, horizon, behaviour, plans)


def _states(building: Building, start: str,
            steps: list[RouteStep]) -> list[tuple[str, str | None, dict[str, str]]]:
    """s_0, s_1, ...: (location, held item, item -> location) after each step."""
    where = {item: loc for item, (_, loc) in building.items.items()}
    out = [(start, None, dict(where))]
    for step in steps:
        if step.held is None and out[-1][1] is not None:  # a drop
            where[out[-1][1]] = step.location
        elif step.held is not None:
            where.pop(step.held, None)
        out.append((step.location, step.held, dict(where)))
    return out


def _profiles(building: Building, agent: str, start: str, steps: list[RouteStep], update: int,
              horizon: int, priority: float) -> list[ResourceProfile]:
    """The agent's usage and fluent profiles over T + 1 steps from his state s_update."""
    states = _states(building, start, steps)

    def state(t: int) -> tuple[str, str | None, dict[str, str]]:
        return states[min(update + t, len(states) - 1)]

    def using(s: tuple[str, str | None, dict[str, str]], resource: str) -> bool:
        return s[1] == resource or s[0] == resource

    out = []
    for resource in (*building.items, *building.doors):
        usage = tuple(float(using(state(0), resource)) if t == 0 else
                      float(using(state(t - 1), resource) or using(state(t), resource))
                      for t in range(horizon + 1))
        out.append(ResourceProfile(resource, ProfileKind.USAGE, usage, None, agent, priority))
    for item in building.items:
        spots = sorted({s[2][item] for s in states if item in s[2]})
        for spot in spots:
            values = tuple(float(state(0)[2].get(item) == spot) if t == 0 else
                           float(state(t - 1)[2].get(item) == spot == state(t)[2].get(item))
                           for t in range(horizon + 1))
            out.append(ResourceProfile(item, ProfileKind.FLUENT, values,
                                       Fact('at', (item, spot)), agent, priority))
    return out
