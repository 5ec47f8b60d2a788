"""An instance set of another scenario's world (``eval generate --scenario``): a building."""

from __future__ import annotations

import io
import math
import sys
from pathlib import Path

import cohab_eval.cli as cli
import pytest
from cohab_core.building import BuildingSpec, generate, write
from cohab_core.scenario import load_scenario
from cohab_core.search import astar
from cohab_core.transition import run_plan
from cohab_eval.configs import CONFIGS, PAPER_ROBOT_LENGTH, horizon
from cohab_eval.instances import (
    generate_scenario_set,
    is_paper_world,
    load_scenario_world,
    robot_dir,
)
from cohab_eval.protocol import optimal_plan, robot_side, robot_task
from cohab_eval.report import read_csv
from cohab_recognition.benchmark import load_instance

SPEC = BuildingSpec(12, 4, 2, 3)


@pytest.fixture(scope='module')
def building(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A small generated building with two humans."""
    return write(generate(SPEC), tmp_path_factory.mktemp('building') / 'b').parent


@pytest.fixture(scope='module')
def building_set(building: Path, tmp_path_factory: pytest.TempPathFactory,
                 ) -> tuple[Path, list[Path]]:
    out = tmp_path_factory.mktemp('bset') / 'set'
    return out, generate_scenario_set(out, building, seed=2, per_cell=1)


def test_the_cells_span_the_humans_hypothesis_set(building: Path, building_set) -> None:
    world = load_scenario_world(building)
    hyps = (building / 'human1_hyps.dat').read_text().splitlines()
    assert world.agent == 'human1' and len(world.candidates) == len(hyps) >= 3
    _, folders = building_set
    cells = sorted({tuple(int(x) for x in f.name.split('_')[2:]) for f in folders})
    assert cells == [(psi, obs) for psi in range(2, len(hyps) + 1) for obs in (1, 3, 5)]


def test_every_instance_observes_an_optimal_plan_of_its_real_goal(building_set) -> None:
    _, folders = building_set
    for folder in folders:
        instance = load_instance(folder)
        task = instance.task
        run = run_plan([task.variants(o.action, o.args) for o in instance.observations],
                       task.init)
        assert run.ok
        rest = astar(task, instance.real_goal, init=run.final)
        best = astar(task, instance.real_goal)
        assert rest.solved and len(run.states) - 1 + rest.cost == best.cost, folder.name


def test_the_robot_folder_is_the_scenario_with_its_one_human(building: Path,
                                                             building_set) -> None:
    out, _ = building_set
    assert robot_dir(out) == out / 'robot'
    scenario = load_scenario(out / 'robot')
    original = load_scenario(building)
    assert [h.agent for h in scenario.humans] == ['human1']
    assert scenario.resources == original.resources and scenario.robot is not None
    assert scenario.parameters == original.parameters
    assert not is_paper_world(scenario) and is_paper_world(load_scenario('usar_eval'))
    assert sorted(p.name for p in (out / 'robot').iterdir()) == [
        'domain.pddl', 'human1.pddl', 'human1_hyps.dat', 'robot.pddl', 'scenario.yaml']


def test_a_bundled_scenario_is_copied_with_its_files(tmp_path: Path) -> None:
    out = tmp_path / 'set'
    generate_scenario_set(out, 'usar_eval', sizes=(2,), observations=(1,), per_cell=1)
    assert sorted(p.name for p in (out / 'robot').iterdir()) == [
        'domain.pddl', 'human.pddl', 'robot.pddl', 'scenario.yaml']
    assert load_scenario(out / 'robot').resources == load_scenario('usar_eval').resources


def test_a_second_human_and_a_regeneration(building: Path, tmp_path: Path) -> None:
    out = tmp_path / 'set'
    first = generate_scenario_set(out, building, human='human2', sizes=(2,),
                                  observations=(1,), per_cell=2)
    texts = [(f / 'hyps.dat').read_text() for f in first]
    assert all('human2' in t and 'human1' not in t for t in texts)
    again = generate_scenario_set(out, building, human='human2', sizes=(2,),
                                  observations=(1,), per_cell=2)
    assert [(f / 'hyps.dat').read_text() for f in again] == texts


def test_horizons_keep_the_papers_slack(building_set) -> None:
    out, folders = building_set
    robot = robot_side(out / 'robot')
    length = len(optimal_plan(robot_task(load_instance(folders[0]), robot)))
    assert length > PAPER_ROBOT_LENGTH
    assert [horizon(c.T, length) - length for c in CONFIGS] == \
        [c.T - PAPER_ROBOT_LENGTH for c in CONFIGS]
    assert all(horizon(c.T, PAPER_ROBOT_LENGTH) == c.T for c in CONFIGS)


@pytest.mark.parametrize('argv, message', [
    (['--scenario', '{b}', '--medkits', '3'], "--medkits is for the paper's world"),
    (['--human', 'human1'], '--human needs --scenario'),
    (['--scenario', '{b}', '--human', 'nobody'], "no human 'nobody' in the scenario"),
    (['--scenario', '{alone}'], 'the scenario has no robot'),
    (['--scenario', '{b}', '--human', 'x' * 100_000], '(100002 characters)'),
])
def test_bad_scenario_arguments_are_one_line(building: Path, tmp_path: Path, argv: list[str],
                                             message: str,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    alone = tmp_path / 'alone'
    alone.mkdir()
    for f in building.iterdir():
        text = f.read_text()
        if f.name == 'scenario.yaml':
            text = '\n'.join(line for line in text.splitlines() if not line.startswith('robot:'))
        (alone / f.name).write_text(text)
    args = [a.replace('{b}', str(building)).replace('{alone}', str(alone)) for a in argv]
    assert cli.main(['generate', str(tmp_path / 'set'), *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith('eval: error: ') and err.count('\n') == 1 and message in err, err


def test_a_quick_run_on_the_building(building_set, tmp_path_factory) -> None:
    out, folders = building_set
    results = tmp_path_factory.mktemp('bres') / 'res'
    mp = pytest.MonkeyPatch()
    stdout, stderr = io.StringIO(), io.StringIO()
    mp.setattr(sys, 'stdout', stdout)
    mp.setattr(sys, 'stderr', stderr)
    try:
        code = cli.main(['run', str(out), '--out', str(results), '--quick', '--jobs', '1'])
    finally:
        mp.undo()
    assert code == 0, stderr.getvalue()
    rows = read_csv(results / 'results.csv')
    robot = robot_side(out / 'robot')
    plan = optimal_plan(robot_task(load_instance(folders[0]), robot))
    by_name = {c.name: c for c in CONFIGS}
    assert rows and {r['protocol'] for r in rows} == {'live'}
    for row in rows:
        assert row['T'] == horizon(by_name[row['config']].T, len(plan))
        if row['config'] == 'optimal':
            assert row['C'] == math.fsum(op.cost for op in plan)
        # a plan fails only where the human got in its way
        assert row['robot_goal'] == 1 or row['conflicts'] > 0 or row['robot_failed'] == 1
    timing = read_csv(results / 'timing.csv')
    assert timing and {t['curve'] for t in timing} == {'horizon'}
    tables = (results / 'tables.md').read_text(encoding='utf-8')
    assert f'World: scenario `{robot.scenario.name}`, not the paper' in tables
    assert 'Relative difference' not in tables
