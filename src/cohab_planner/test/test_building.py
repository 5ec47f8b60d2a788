"""The planner on generated buildings: encodings agree, doors are resources, auto chooses."""

from __future__ import annotations

import pytest
from cohab_core.building import BuildingSpec, plan
from cohab_planner.oracle import plan_violations
from cohab_planner.solve import Planner

from .building_helpers import building_problem
from .conftest import indices


def test_both_encodings_find_the_same_optimum_on_a_small_building(tmp_path):
    building, problem = building_problem(tmp_path, BuildingSpec(6, 3, 1, 4), 20)
    results = {enc: Planner().solve(problem, encoding=enc, time_limit=60.0)
               for enc in ('stategraph', 'factored')}
    assert {r.status for r in results.values()} == {'OPTIMAL'}
    sg, fa = results['stategraph'], results['factored']
    assert sg.objective == pytest.approx(fa.objective, abs=1e-6)
    assert plan_violations(problem, indices(problem, sg.steps)) == []
    # nothing is in use: the plan is as short as the generator's own optimal plan
    assert sg.cost == len(plan(building, 'robot', building.robot.start, building.robot.goals))


def test_a_door_in_use_is_a_conflict(tmp_path):
    building, problem = building_problem(tmp_path, BuildingSpec(12, 5, 1, 3), 24)
    door = building.doors[0]
    assert door in problem.usage_atom  # (at robot door1) is the robot's in-use atom of door1
    crossing = [k for k in problem.lock[door]]
    assert crossing and all(problem.operators[k].args[-1] == door for k in crossing)


def test_the_robot_plans_in_a_building_of_sixty_locations(tmp_path):
    building, problem = building_problem(tmp_path, BuildingSpec(36, 10, 3, 1), 40)
    assert len(building.locations) >= 60
    planner = Planner()
    result = planner.solve(problem, time_limit=60.0)
    assert result.status == 'OPTIMAL' and result.encoding == 'stategraph'
    assert planner.last_choice.encoding == 'stategraph'
    assert plan_violations(problem, indices(problem, result.steps)) == []
