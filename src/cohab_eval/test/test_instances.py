"""The instance generator: the set's shape, its reproducibility, its instances and robot side."""

from __future__ import annotations

import math
from collections import Counter
from pathlib import Path

import pytest
from cohab_core.errors import CohabError
from cohab_core.pddl import load_domain, load_problem
from cohab_core.scenario import load_scenario, resolve
from cohab_core.search import astar
from cohab_core.task import Fact
from cohab_core.transition import run_plan
from cohab_eval.instances import (
    MEDKIT_LOCATIONS,
    generate_set,
    instance_cell,
    load_world,
    robot_dir,
    with_medkits,
)
from cohab_recognition.benchmark import PLACEHOLDER, generate, load_instance, triage_goals

USAR_EVAL = resolve('usar_eval').parent
FILES = {'domain.pddl', 'template.pddl', 'hyps.dat', 'obs.dat', 'real_hyp.dat',
         'resources.yaml'}


def tree(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): p.read_text()
            for p in sorted(folder.rglob('*')) if p.is_file()}


def medkits_of(problem) -> dict[str, str]:
    return {f.args[0]: f.args[1] for f in problem.init
            if f.predicate == 'at' and problem.objects.get(f.args[0]) == 'medkit'}


def test_the_small_set_has_one_instance_per_cell(small_set) -> None:
    out, folders = small_set
    assert folders == sorted(out.glob('test_*'))
    cells = [instance_cell(f) for f in folders]
    assert [c[0] for c in cells] == list(range(1, 31))
    assert sorted((psi, obs) for _, psi, obs in cells) == \
        sorted((psi, obs) for psi in range(2, 12) for obs in (1, 3, 5))
    assert folders[0].name == 'test_001_2_1' and folders[-1].name == 'test_030_11_5'
    assert sorted(p.name for p in out.iterdir()) == ['robot'] + [f.name for f in folders]


def test_the_full_set_is_the_papers_360(full_set) -> None:
    out, folders = full_set
    assert len(folders) == 360
    assert [instance_cell(f)[0] for f in folders] == list(range(1, 361))
    cells = Counter(instance_cell(f)[1:] for f in folders)
    assert cells == {(psi, obs): 12 for psi in range(2, 12) for obs in (1, 3, 5)}
    for folder in folders:
        _, psi, obs = instance_cell(folder)
        assert {p.name for p in folder.iterdir()} == FILES
        hyps = (folder / 'hyps.dat').read_text().splitlines()
        assert len(hyps) == len(set(hyps)) == psi
        assert len((folder / 'obs.dat').read_text().splitlines()) == obs
        assert (folder / 'real_hyp.dat').read_text().strip() in hyps


def test_every_instance_loads_and_observes_an_optimal_plan_of_its_real_goal(small_set) -> None:
    candidates = {frozenset(g) for g in triage_goals('human')}
    for folder in small_set[1]:
        _, psi, obs = instance_cell(folder)
        inst = load_instance(folder)
        assert inst.agent == 'human' and inst.resources.objects == ('mk1', 'mk2')
        assert len(inst.hypotheses) == psi and len(inst.observations) == obs
        assert {frozenset(h.goal) for h in inst.hypotheses} <= candidates
        ops = [inst.task.operator(o.action, o.args) for o in inst.observations]
        run = run_plan(ops, inst.task.init)
        assert None not in ops and run.ok, folder
        optimal = astar(inst.task, inst.real_goal).cost
        rest = astar(inst.task, inst.real_goal, init=run.final).cost
        assert math.isfinite(optimal)
        assert sum(op.cost for op in ops) + rest == optimal, folder


def test_the_template_is_usar_eval_with_the_placeholder(small_set) -> None:
    template = (small_set[1][0] / 'template.pddl').read_text()
    human = (USAR_EVAL / 'human.pddl').read_text()
    assert template.count(PLACEHOLDER) == 1
    assert [line for line in template.splitlines() if PLACEHOLDER not in line] == \
        [line for line in human.splitlines() if '(:goal' not in line]
    assert (small_set[1][0] / 'domain.pddl').read_text() == \
        load_scenario('usar_eval').humans[0].domain.read_text()


def test_the_same_seed_writes_the_same_files(tmp_path: Path) -> None:
    grid = {'sizes': (2, 7, 11), 'observations': (1, 5), 'per_cell': 2}
    a = generate_set(tmp_path / 'a', seed=3, **grid)
    b = generate_set(tmp_path / 'b', seed=3, **grid)
    c = generate_set(tmp_path / 'c', seed=4, **grid)
    assert [f.name for f in a] == [f.name for f in b] == [f.name for f in c]
    assert tree(tmp_path / 'a') == tree(tmp_path / 'b')
    assert tree(tmp_path / 'a') != tree(tmp_path / 'c')


def test_an_instance_depends_only_on_the_seed_and_its_id(small_set, full_set) -> None:
    # Instance 1 is (|Ψ| = 2, 1 observation) in both grids.
    assert tree(small_set[1][0]) == tree(full_set[1][0])


def test_four_medkits_add_mk3_and_mk4_in_room4_and_room5(tmp_path: Path) -> None:
    folders = generate_set(tmp_path / 's', medkits=4, sizes=(3,), observations=(3,),
                           per_cell=2)
    want = {'mk1': 'room2', 'mk2': 'room3', 'mk3': 'room4', 'mk4': 'room5'}
    inst = load_instance(folders[0])
    assert medkits_of(inst.problem) == want
    assert inst.resources.objects == ('mk1', 'mk2', 'mk3', 'mk4')
    scenario = load_scenario(tmp_path / 's' / 'robot')
    domain = load_domain(scenario.robot.domain)
    assert medkits_of(load_problem(scenario.robot.problem, domain)) == want
    assert medkits_of(load_problem(scenario.humans[0].problem, domain)) == want
    assert scenario.resources.objects == ('mk1', 'mk2', 'mk3', 'mk4')
    assert scenario.name == 'usar_eval_m4'


@pytest.mark.parametrize('medkits', range(1, 9))
def test_every_medkit_count_makes_a_checked_world(medkits: int) -> None:
    world = load_world(medkits)
    names = [f'mk{i}' for i in range(1, medkits + 1)]
    assert all(Fact('at', (mk, loc)) in world.task.facts
               for mk, loc in zip(names, MEDKIT_LOCATIONS, strict=False))
    assert f'objects: [{", ".join(names)}]' in world.resources_text


@pytest.mark.parametrize('medkits', [0, 9, -1])
def test_a_bad_medkit_count_is_refused(tmp_path: Path, medkits: int) -> None:
    with pytest.raises(CohabError, match='medkits: expected an integer in 1..8'):
        generate_set(tmp_path / 'x', medkits=medkits)
    assert not (tmp_path / 'x').exists()


def test_the_rewrite_refuses_an_unknown_problem_shape() -> None:
    with pytest.raises(CohabError, match='medkit'):
        with_medkits('(define (problem p) (:domain usar))', 3, 'p.pddl')


def test_the_robot_folder_is_usar_eval_for_two_medkits(small_set) -> None:
    out = small_set[0]
    assert robot_dir(out) == out / 'robot'
    for name in ('robot.pddl', 'human.pddl'):
        assert (out / 'robot' / name).read_text() == (USAR_EVAL / name).read_text()
    ours, bundled = load_scenario(out / 'robot'), load_scenario('usar_eval')
    assert ours.robot.domain == out / 'robot' / 'domain.pddl'
    assert ours.robot.domain.read_text() == bundled.robot.domain.read_text()
    assert (ours.name, ours.resources, ours.parameters) == \
        (bundled.name, bundled.resources, bundled.parameters)
    assert [(h.agent, h.priority, h.zero_conflict, h.hypotheses) for h in ours.humans] == \
        [(h.agent, h.priority, h.zero_conflict, h.hypotheses) for h in bundled.humans]


def test_robot_dir_falls_back_to_the_bundled_world(tmp_path: Path) -> None:
    assert robot_dir(tmp_path) == USAR_EVAL


def test_the_robot_folder_plans(small_set, capsys: pytest.CaptureFixture[str]) -> None:
    from cohab_planner.cli import main as plan

    assert plan([str(small_set[0] / 'robot'), '--json']) == 0
    assert '"status": "OPTIMAL"' in capsys.readouterr().out


def test_a_previous_set_is_replaced(tmp_path: Path) -> None:
    out = tmp_path / 'set'
    generate_set(out, sizes=(2, 3), observations=(1,), per_cell=2)
    folders = generate_set(out, sizes=(2,), observations=(1,), per_cell=1)
    assert sorted(p.name for p in out.iterdir()) == ['robot', 'test_001_2_1']
    assert folders == [out / 'test_001_2_1']


@pytest.mark.parametrize('stranger', ['notes.txt', 'test_001_2_1/extra.txt', 'results/x'])
def test_a_foreign_folder_is_refused(tmp_path: Path, stranger: str) -> None:
    out = tmp_path / 'set'
    generate_set(out, sizes=(2,), observations=(1,), per_cell=1)
    (out / stranger).parent.mkdir(parents=True, exist_ok=True)
    (out / stranger).write_text('mine\n')
    with pytest.raises(CohabError, match='not empty and not an instance set'):
        generate_set(out, sizes=(2,), observations=(1,), per_cell=1)
    assert (out / stranger).read_text() == 'mine\n'
    assert (out / 'robot' / 'scenario.yaml').is_file()


def test_a_draw_shorter_than_the_cell_is_drawn_again(tmp_path: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    # With 8 medkits mk6 lies in room7, where the human starts: triage there takes 3 actions.
    from cohab_eval import instances

    lengths = []

    def spy(*args: object, **kwargs: object) -> object:
        made = generate(*args, **kwargs)
        lengths.append(len(made.observations))
        return made

    monkeypatch.setattr(instances, 'generate', spy)
    folders = generate_set(tmp_path / 's', medkits=8, sizes=(1,), observations=(5,),
                           per_cell=6)
    assert min(lengths) < 5 and len(lengths) > len(folders)
    assert all(len(load_instance(f).observations) == 5 for f in folders)
