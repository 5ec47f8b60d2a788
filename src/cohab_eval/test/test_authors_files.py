"""Instances in the authors' own format, and the robot side read in their domain.

No resources.yaml, a problem named after the map, the human an ``agent`` object, a domain of
another name.
The files are made here from the bundled usar world, renamed and retyped the way the authors'
archives are (domain ``ACTIONX`` with a ``box`` type, problem ``hallway9``); nothing of theirs.
"""

from __future__ import annotations

import csv
import re
from pathlib import Path

import cohab_eval.cli as cli
import pytest
from cohab_core.errors import EvaluationError, RecognitionError
from cohab_core.pddl import load_domain
from cohab_core.scenario import load_scenario
from cohab_core.task import Literal
from cohab_eval.instances import load_world, template_of, write_robot
from cohab_eval.robot_model import domain_differences, robot_note
from cohab_recognition.benchmark import load_instance, triage_goals, write_instance

ROOM3, ROOM6 = (g for g in triage_goals('human') if g[0].fact.args[1] in ('room3', 'room6'))


def usar_domain_text() -> str:
    return Path(load_scenario('usar_eval').humans[0].domain).read_text()


def renamed(text: str, name: str = 'ACTIONX') -> str:
    """The usar domain under another name, its conjuncts reordered and variables renamed."""
    text = text.replace('(define (domain usar)', f'(define (domain {name})')
    text = text.replace('(and (at ?a ?l) (at ?m ?l) (not (has_medkit ?a)))',
                        '(and (not (has_medkit ?a)) (at ?m ?l) (at ?a ?l))')
    return re.sub(r'\?from\b', '?src', text)


def retyped(text: str) -> str:
    """Another rendering of the world, as the authors': a ``box`` type, one more predicate."""
    text = renamed(text).replace('agent medkit - locatable)',
                                 'agent box - locatable\n    medkit - box)')
    return text.replace('(has_medkit ?a - agent)',
                        '(has_medkit ?a - agent)\n    (loc_has_medkit ?l - location)')


def authors_template(domain_name: str = 'ACTIONX', extra_agent: bool = False) -> str:
    human = load_scenario('usar_eval').humans[0].problem
    text = Path(human).read_text().replace('(define (problem human)',
                                           '(define (problem hallway9)')
    text = text.replace('(:domain usar)', f'(:domain {domain_name})')
    if extra_agent:
        text = text.replace('human - agent', 'human medic - agent').replace(
            '(at human room7)', '(at human room7)\n    (at medic room7)')
    return template_of(text, str(human))


def write_authors_instance(folder: Path, domain_text: str, observations: list[str],
                           goals: tuple = (ROOM3, ROOM6), template: str | None = None) -> Path:
    return write_instance(folder, domain_text, template or authors_template(), goals,
                          observations, goals[-1])


@pytest.fixture()
def authors_set(tmp_path: Path) -> Path:
    """Two instances in two cells, as the authors publish them (no robot/ folder)."""
    root = tmp_path / 'instances'
    text = retyped(usar_domain_text())
    write_authors_instance(root / 'test_001_2_1', text, ['(move human room7 room6)'])
    write_authors_instance(root / 'test_002_2_3', text, [
        '(move human room7 room6)', '(move human room6 hall1)', '(move human hall1 hall2)'])
    return root


def test_the_human_is_the_agent_the_observations_and_hypotheses_name(authors_set: Path):
    instance = load_instance(authors_set / 'test_001_2_1')
    assert instance.problem.name == 'hallway9'
    assert instance.agent == 'human'
    assert {o.agent for o in instance.observations} == {'human'}


def test_several_named_agents_need_the_human_by_name(tmp_path: Path):
    goals = (ROOM3, tuple(type(lit)(type(lit.fact)(lit.fact.predicate,
                                                     ('medic', *lit.fact.args[1:])),
                                    lit.positive) for lit in ROOM6))
    folder = write_authors_instance(
        tmp_path / 'test_001_2_2', renamed(usar_domain_text()),
        ['(move human room7 room6)', '(move medic room7 hall5)'], goals,
        authors_template(extra_agent=True))
    with pytest.raises(RecognitionError, match=r'several agents \(human, medic\).*--human'):
        load_instance(folder)
    assert load_instance(folder, 'medic').agent == 'medic'
    with pytest.raises(RecognitionError, match="human 'nobody' is not an object"):
        load_instance(folder, 'nobody')


def test_domains_that_differ_only_in_names_and_layout_are_one_model(tmp_path: Path):
    usar = tmp_path / 'usar.pddl'
    usar.write_text(usar_domain_text())
    same = tmp_path / 'same.pddl'
    same.write_text(renamed(usar_domain_text()))
    other = tmp_path / 'other.pddl'
    other.write_text(retyped(usar_domain_text()))
    changed = tmp_path / 'changed.pddl'
    changed.write_text(renamed(usar_domain_text()).replace(
        '(and (not (has_medkit ?a)) (at ?m ?l) (at ?a ?l))', '(and (at ?m ?l) (at ?a ?l))'))
    ours = load_domain(usar)
    assert domain_differences(ours, load_domain(same)) == []
    assert domain_differences(ours, load_domain(changed)) == ['action pick_up_medkit differs']
    found = domain_differences(ours, load_domain(other))
    assert 'types box only in actionx' in found
    assert 'predicates loc_has_medkit only in actionx' in found
    assert "type medkit: locatable in usar, box in actionx" in found


def test_a_robot_side_of_the_same_model_is_said_so_and_another_is_refused(tmp_path: Path):
    robot = write_robot(tmp_path / 'robot', load_world(2))
    side = load_scenario(robot)
    problem, own = Path(side.robot.problem), Path(side.robot.domain)
    for name, text in (('same', renamed(usar_domain_text())),
                       ('other', retyped(usar_domain_text()))):
        (tmp_path / f'{name}.pddl').write_text(text)
    note = robot_note(problem, own, False, load_domain(tmp_path / 'same.pddl'))
    assert 'same model under another name' in note and 'domain usar' in note
    assert robot_note(problem, own, False, load_domain(own)) is None
    with pytest.raises(EvaluationError, match='not the same model.*types box only in '
                                              'actionx.*give --robot'):
        robot_note(problem, own, False, load_domain(tmp_path / 'other.pddl'))
    paper = robot_note(problem, own, True, load_domain(tmp_path / 'other.pddl'))
    assert "the paper's robot" in paper and 'types box only in actionx' in paper


def test_eval_run_reads_the_authors_files_as_published(authors_set: Path, tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]):
    out = tmp_path / 'res'
    assert cli.main(['run', str(authors_set), '--out', str(out), '--protocol', 'paper',
                     '--quick', '--jobs', '1']) == 0
    captured = capsys.readouterr()
    assert "robot side: the paper's robot (robot.pddl, domain usar) is read in the " \
           "instances' domain actionx" in captured.err
    assert 'eval: 2 instances (0 skipped)' in captured.out
    with (out / 'results.csv').open(newline='') as f:
        rows = list(csv.DictReader(f))
    assert {r['instance'] for r in rows} == {'test_001_2_1', 'test_002_2_3'}
    assert all(r['status'] in ('OPTIMAL', 'optimal-plan') for r in rows)
    t10 = [r for r in rows if r['config'] == 'r0.5_T10']
    assert [float(r['C']) for r in t10] == [9.0, 9.0]  # the robot's plan: 9 actions, T - 1 = 9


def test_without_agents_the_human_is_the_problems_name(tmp_path: Path):
    # The public goal-recognition suite's domains have no agent objects: a label, as before.
    folder = tmp_path / 'tiny'
    write_instance(folder, '(define (domain tiny) (:requirements :strips)\n'
                           '  (:predicates (p) (q))\n'
                           '  (:action go :parameters () :precondition (p) :effect (q)))\n',
                   '(define (problem tiny1) (:domain tiny) (:init (p))\n'
                   '  (:goal (and <HYPOTHESIS>)))\n', [(Literal.parse('(q)'),)], ['(go)'], None)
    assert load_instance(folder).agent == 'tiny1'
