"""The paper protocol's T curve on a 52-location building: ``auto`` keeps the state graph."""

from __future__ import annotations

from pathlib import Path

import pytest
from cohab_core.building import BuildingSpec, generate, write
from cohab_eval.configs import CONFIGS, Config
from cohab_eval.instances import generate_scenario_set
from cohab_eval.protocol import planning_problem, prepare, robot_side
from cohab_planner.solve import Planner
from cohab_recognition.benchmark import load_instance


@pytest.fixture(scope='module')
def building_set(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One instance per cell of the building the README's curves were measured on."""
    world = write(generate(BuildingSpec(30, 10, 3, 1)), tmp_path_factory.mktemp('b') / 'b')
    out = tmp_path_factory.mktemp('set') / 'set'
    generate_scenario_set(out, world.parent, seed=2, per_cell=1)
    return out


def test_a_long_horizon_after_a_tracked_solve_stays_on_the_state_graph(building_set) -> None:
    # r0.05 makes the planner track four locks; T30 of the curve (T = 40 for this robot)
    # then explores ~10^5 edges, which the state graph solves in about a second while the
    # factored model proves nothing within 10 s; at T60 (T = 70) the four locks take the
    # graph past its bound: the solve starts again with none and tracks what T60 needs
    robot = robot_side(building_set / 'robot')
    case = prepare(load_instance(building_set / 'test_001_2_1'), robot, 'paper')
    planner = Planner()
    low_k1 = next(c for c in CONFIGS if c.name == 'r0.05_T16')
    for config in (low_k1, Config('T30', 30), Config('T60', 60)):
        result = planner.solve(planning_problem(case, robot, config), time_limit=10.0)
        assert (result.status, result.encoding) == ('OPTIMAL', 'stategraph'), result.reason
        assert planner.last_choice.encoding == 'stategraph'
        if config is low_k1:
            assert planner.graphs.tracked(planning_problem(case, robot, low_k1))[0]  # locks
