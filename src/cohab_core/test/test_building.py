"""Generated buildings: deterministic by seed, bounded sizes, loadable scenarios, the CLI."""

from __future__ import annotations

import pytest
from cohab_core.building import (
    MAX_HORIZON,
    BuildingSpec,
    distances,
    files,
    generate,
    plan,
    write,
)
from cohab_core.errors import BeliefModelError
from cohab_core.pddl import check_literals, load_domain, load_problem
from cohab_core.scenario import load_scenario
from cohab_core.scenario_cli import main
from cohab_core.task import Fact, parse_goal


def test_same_spec_same_files_other_seed_other_world():
    spec = BuildingSpec(20, 6, 2, 7)
    assert files(generate(spec)) == files(generate(BuildingSpec(20, 6, 2, 7)))
    assert files(generate(BuildingSpec(20, 6, 2, 8))) != files(generate(spec))


def test_the_world_has_every_resource_kind_and_a_connected_map():
    world = generate(BuildingSpec(40, 10, 3, 1))
    medkits, tools, doors = world.spec.kinds
    assert (medkits, tools, doors) == (6, 2, 2)
    assert len(world.rooms) == 40 and len(world.doors) == doors
    assert sorted(k for k, _ in world.items.values()) == ['medkit'] * 6 + ['tool'] * 2
    assert set(distances(world, world.robot.start)) == set(world.locations)
    assert set(world.positions) == set(world.locations)
    for door in world.doors:  # a doorway lies between two halls, on the corridor
        assert sorted(n[:4] for n in world.neighbours[door]) == ['hall', 'hall']


def test_plans_reach_the_goals_and_fit_the_horizon():
    world = generate(BuildingSpec(30, 8, 2, 5))
    steps = plan(world, 'robot', world.robot.start, world.robot.goals)
    assert len(steps) < world.horizon <= MAX_HORIZON
    assert steps[-1].held is None
    assert {s.action.split()[0] for s in steps} >= {'(conduct_triage', '(repair', '(move'}


@pytest.mark.parametrize(('spec', 'message'), [
    ((3, 5, 1), 'rooms: expected an integer in 4..1000, got 3'),
    ((10, 2, 1), 'resources: expected an integer in 3..100'),
    ((10, 5, 0), 'humans: expected an integer in 1..10'),
    ((10, 5, 1, -1), 'seed: expected an integer'),
    ((True, 5, 1), 'rooms: expected an integer'),
    ((4, 60, 1), 'doors, but 4 rooms give only'),
    ((6, 12, 1), 'medkits and tools need as many rooms'),
    ((4, 3, 4), '4 humans and the robot need as many rooms'),
])
def test_bad_sizes_are_one_clear_error(spec, message):
    with pytest.raises(BeliefModelError, match=message.replace('(', r'\(').replace(')', r'\)')):
        generate(BuildingSpec(*spec))


def test_the_scenario_loads_with_its_problems_and_hypotheses(tmp_path):
    world = generate(BuildingSpec(16, 5, 2, 3))
    scenario = load_scenario(write(world, tmp_path / 'b'))
    assert [h.agent for h in scenario.humans] == ['human1', 'human2']
    assert scenario.resources.objects == world.resources
    assert scenario.parameters['horizon'] == world.horizon
    assert scenario.resources.in_use_by(Fact('at', ('human1', 'door1')), 'human1') == 'door1'
    assert scenario.resources.in_use_by(Fact('has', ('human1', 'mk1')), 'human1') == 'mk1'
    assert scenario.resources.influenced(Fact('at', ('mk1', 'room1'))) == 'mk1'
    domain = load_domain(scenario.robot.domain)
    for spec in (*scenario.humans, scenario.robot):
        problem = load_problem(spec.problem, domain)
        assert problem.name == spec.agent
    human = scenario.humans[0]
    problem = load_problem(human.problem, domain)
    goals = [parse_goal(line) for line in human.hypotheses.file.read_text().splitlines()]
    for goal in goals:
        check_literals(problem, goal, str(human.hypotheses.file))
    assert len(goals) == 4 and set(problem.goal) in [set(g) for g in goals]
    assert set(scenario.layout) == set(world.locations)


def test_write_replaces_a_building_and_refuses_other_folders(tmp_path):
    out = tmp_path / 'b'
    write(generate(BuildingSpec(16, 5, 3, 1)), out)
    write(generate(BuildingSpec(16, 5, 1, 1)), out)
    assert not (out / 'human3.pddl').exists() and (out / 'human1.pddl').exists()
    (out / 'notes.txt').write_text('mine')
    with pytest.raises(BeliefModelError, match='does not write'):
        write(generate(BuildingSpec(16, 5, 1, 1)), out)


def test_cli_writes_and_reports(tmp_path, capsys):
    assert main(['generate', 'building', '--rooms', '12', '--resources', '5', '--humans', '2',
                 '--seed', '3', str(tmp_path / 'b')]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == str(tmp_path / 'b' / 'scenario.yaml')
    assert out[1].startswith('building_r12_k5_h2_s3: ') and '2 humans' in out[1]


def test_cli_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    assert main(['generate', 'building', '--rooms', '2000', '--resources', '5',
                 str(tmp_path / 'b')]) == 2
    err = capsys.readouterr().err
    assert err == 'scenario: error: rooms: expected an integer in 4..1000, got 2000\n'
