"""PDDL quirks: accepted with a file:line warning each, refused in strict mode (cohab_core.quirks).

The instances under data/quirks/ are small hand-written domains in the style of the public
goal-recognition benchmarks (block-words, bui-campus, kitchen, logistics), one quirk each.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from cohab_core.errors import BeliefModelError
from cohab_core.pddl import ground_problem, load_domain, load_problem
from cohab_core.quirks import PddlWarning, default_strict, reading
from cohab_core.scenario import load_scenario
from cohab_core.task import Fact

DATA = Path(__file__).parent / 'data' / 'quirks'

EXPECTED = {
    # instance: [(file, line, fragment of the warning)], in the order reported
    'blocks': [
        ('domain', 9, "'-block': type written against its dash; read as '- block'"),
        ('problem', 4, "'-block': type written against its dash; read as '- block'"),
    ],
    'campus': [
        ('domain', 29, "action 'activity-breakfast' defined again, identical to its "
                       'definition at line 19; the copy is ignored'),
    ],
    'kitchen': [
        ('domain', 8, 'constant cup declared twice (first at line 7); kept once'),
        ('domain', 9, "constant toaster declared as 'useable' here and as 'object' at line 7; "
                      "read as 'useable', a kind of 'object'"),
        ('problem', 5, 'object plate declared twice (first at line 4); kept once'),
        ('problem', 6, "object toaster is also a constant of the domain; read as the constant, "
                       "of type 'useable'"),
    ],
    'logistics': [
        ('domain', 5, '(:types ...) needs :typing, not declared in :requirements; '
                      'assumed :typing'),
        ('domain', 22, "precondition of 'drive': (= ...) needs :equality, not declared in "
                       ':requirements; assumed :equality'),
        ('domain', 23, "precondition of 'drive': (not ...) needs :negative-preconditions, not "
                       'declared in :requirements; assumed :negative-preconditions'),
    ],
}


def _load(name: str, strict: bool | None = None):
    folder = DATA / name
    domain = load_domain(folder / 'domain.pddl', strict)
    return domain, load_problem(folder / 'problem.pddl', domain)


@pytest.mark.parametrize('name', sorted(EXPECTED))
def test_quirk_is_accepted_with_one_warning_each(name):
    domain, problem = _load(name)
    got = [str(w) for w in domain.warnings + problem.warnings]
    want = EXPECTED[name]
    assert len(got) == len(want)
    for text, (kind, line, fragment) in zip(got, want, strict=True):
        assert text == f'{DATA / name / kind}.pddl:{line}: warning: {fragment}'
    assert ground_problem(problem).operators  # FD grounds the normalised task


@pytest.mark.parametrize('name', sorted(EXPECTED))
def test_quirk_is_an_error_in_strict_mode(name):
    kind, line, fragment = EXPECTED[name][0]
    with pytest.raises(BeliefModelError) as info:
        _load(name, strict=True)
    what = fragment.split('; ')[0]
    assert str(info.value) == f'{DATA / name / kind}.pddl:{line}: {what} (strict mode)'


def test_problem_inherits_strictness_from_its_domain():
    """A clean domain read strictly makes its problem strict too; explicit False wins."""
    domain = load_domain(DATA / 'kitchen' / 'domain.pddl')
    clean = load_domain(DATA / 'blocks' / 'domain.pddl')
    assert not domain.strict and not clean.strict
    strict_domain = load_domain(DATA / 'campus' / 'domain.pddl', strict=False)
    assert strict_domain.warnings
    kitchen = DATA / 'kitchen'
    with reading(strict=True):
        with pytest.raises(BeliefModelError, match=r'problem\.pddl:5: .*\(strict mode\)'):
            load_problem(kitchen / 'problem.pddl', domain)
        assert load_problem(kitchen / 'problem.pddl', domain, strict=False).warnings


def test_normalised_tasks_ground_as_written_without_the_quirks():
    """What FD grounds: one-argument holding, one breakfast, a useable toaster, no self-drive."""
    blocks = ground_problem(_load('blocks')[1])
    assert Fact('holding', ('a',)) in blocks.index
    assert blocks.operator('stack', ['a', 'b']) is not None
    campus = ground_problem(_load('campus')[1])
    assert [op.label for op in campus.operators].count('(activity-breakfast)') == 1
    domain, problem = _load('kitchen')
    assert domain.constants['toaster'] == 'useable' and 'toaster' not in problem.objects
    kitchen = ground_problem(problem)
    assert kitchen.operator('use', ['toaster']) is not None
    assert kitchen.operator('take', ['plate']) is not None
    domain, problem = _load('logistics')
    assert {':typing', ':equality', ':negative-preconditions'} <= domain.requirements
    logistics = ground_problem(problem)
    assert logistics.operator('drive', ['t1', 'depot', 'shop']) is not None
    assert logistics.operator('drive', ['t1', 'shop', 'shop']) is None  # (not (= ?from ?to))


def _copy(tmp_path: Path, name: str, kind: str, *changes: tuple[str, str]) -> Path:
    """A copy of an instance with text replaced in its domain or problem file."""
    folder = shutil.copytree(DATA / name, tmp_path / name)
    path = folder / f'{kind}.pddl'
    text = path.read_text()
    for old, new in changes:
        assert old in text
        text = text.replace(old, new, 1)
    path.write_text(text)
    return folder


@pytest.mark.parametrize(('name', 'kind', 'changes', 'line', 'fragment'), [
    ('campus', 'domain', [('(:action activity-breakfast\n    :parameters ()\n    '
                           ':precondition (and (at tav))   ;',
                           '(:action activity-breakfast\n    :parameters (?p - place)\n    '
                           ':precondition (and (at ?p))   ;')], 29,
     "action 'activity-breakfast' defined again with 1 parameter(s), but 0 at line 19: "
     'variants of one action take the same number of parameters'),
    ('kitchen', 'domain', [('(:types useable)', '(:types useable dish)'),
                           ('cup - object\n', 'cup kettle - dish\n')], 9,
     "constant kettle declared twice with different types ('dish' at line 8, 'useable' here)"),
    ('logistics', 'problem', [('p1 - package)', 'p1 - package t1 - location)')], 3,
     "object t1 declared twice with different types ('truck' at line 3, 'location' here)"),
    ('blocks', 'domain', [('(holding ?x -block)', '(holding ?x -)')], 9,
     "'-' without a type name in predicate holding"),
])
def test_ambiguous_cases_stay_errors(tmp_path, name, kind, changes, line, fragment):
    """What is ambiguous stays an error naming file:line while the quirks are accepted."""
    folder = _copy(tmp_path, name, kind, *changes)
    with pytest.raises(BeliefModelError) as info:
        load_problem(folder / 'problem.pddl', load_domain(folder / 'domain.pddl'))
    assert str(info.value).startswith(f'{folder / kind}.pddl:{line}: {fragment}')


VARIANTS = [('(and (at tav))   ;', '(and (at library))   ;'),
            ('(:action activity-study', '(:action activity-breakfast\n    :parameters ()\n'
             '    :precondition (and (at bank) (banking))\n    :effect (breakfast))\n\n'
             '  (:action activity-study')]


def test_repeated_action_name_is_read_as_variants(tmp_path):
    """Different bodies of one name: one warning for the name, each body its own operator."""
    folder = _copy(tmp_path, 'campus', 'domain', *VARIANTS)
    domain = load_domain(folder / 'domain.pddl')
    assert [str(w) for w in domain.warnings] == [
        f"{folder / 'domain.pddl'}:24: warning: action 'activity-breakfast' defined 3 times "
        'with different bodies (lines 19, 24, 34); read as 3 variants of one observable '
        'action: an observed (activity-breakfast ...) is any of them']
    assert len(domain.variants['activity-breakfast']) == 3
    task = ground_problem(load_problem(folder / 'problem.pddl', domain))
    variants = task.variants('activity-breakfast', [])
    assert [op.variant for op in variants] == [0, 1, 2]
    assert {op.label for op in variants} == {'(activity-breakfast)'}
    at = {p: task.index[Fact('at', (p,))] for p in ('bank', 'library', 'tav')}
    assert [sorted(op.pre) for op in variants] == [
        [at['tav']], [at['bank'], task.index[Fact('banking')]], [at['library']]]
    in_library = 1 << at['library']
    assert task.operator('activity-breakfast', [], in_library) is variants[2]
    assert task.operator('activity-breakfast', []) is variants[0]


def test_repeated_action_name_is_an_error_in_strict_mode(tmp_path):
    folder = _copy(tmp_path, 'campus', 'domain', *VARIANTS)
    with pytest.raises(BeliefModelError) as info:
        load_domain(folder / 'domain.pddl', strict=True)
    assert str(info.value) == (f"{folder / 'domain.pddl'}:24: action 'activity-breakfast' "
                               'defined 3 times with different bodies (lines 19, 24, 34) '
                               '(strict mode)')


def test_identical_copy_beside_variants_still_collapses(tmp_path):
    """A copy identical to one variant is dropped with its own warning."""
    folder = _copy(tmp_path, 'campus', 'domain', VARIANTS[1])
    domain = load_domain(folder / 'domain.pddl')
    assert [w.line for w in domain.warnings] == [24, 34]
    assert 'identical to its definition at line 19' in domain.warnings[1].message
    assert len(domain.variants['activity-breakfast']) == 2


def test_object_that_is_a_constant(tmp_path):
    """Declared again with its type or a broader one: accepted; with another type: an error."""
    folder = _copy(tmp_path, 'campus', 'problem', ('(:init', '(:objects bank - object)\n  (:init'))
    domain = load_domain(folder / 'domain.pddl')
    problem = folder / 'problem.pddl'
    assert [w.line for w in load_problem(problem, domain).warnings] == [3]
    problem.write_text(problem.read_text().replace('bank - object', 'bank - place'))
    assert [w.line for w in load_problem(problem, domain).warnings] == [3]
    problem.write_text(problem.read_text().replace('bank - place', 'bank - bldg'))
    domain_file = folder / 'domain.pddl'
    domain_file.write_text(domain_file.read_text().replace('(:types place)',
                                                           '(:types place bldg)'))
    with pytest.raises(BeliefModelError) as info:
        load_problem(problem, load_domain(domain_file))
    assert str(info.value) == (f"{problem}:3: object bank of type 'bldg' is also a constant "
                               "of the domain, of type 'place'")


def test_undeclared_requirements_of_other_constructs(write):
    """Action costs, disjunctive and existential preconditions are assumed too, once each."""
    dom = write('domain.pddl', """(define (domain d)
  (:requirements :strips :typing)
  (:types room)
  (:predicates (at ?r - room) (door ?a ?b - room))
  (:functions (total-cost) - number)
  (:action go
    :parameters (?a ?b - room)
    :precondition (and (at ?a) (or (door ?a ?b) (door ?b ?a))
                       (exists (?c -room) (door ?c ?a)))
    :effect (and (at ?b) (not (at ?a)) (increase (total-cost) 2)))
  (:action back
    :parameters (?a ?b - room)
    :precondition (or (door ?a ?b) (at ?a))
    :effect (and (at ?b) (increase (total-cost) 2))))
""")
    prob = write('problem.pddl', """(define (problem p) (:domain d)
  (:objects a b - room) (:init (at a) (door b a) (= (total-cost) 0)) (:goal (at b))
  (:metric minimize (total-cost)))""")
    domain = load_domain(dom)
    assert [(w.line, w.message.split(' needs ')[-1].split(',')[0]) for w in domain.warnings] == [
        (8, ':disjunctive-preconditions'), (9, "'-room': type written against its dash; read "
                                               "as '- room'"), (9, ':existential-preconditions'),
        (10, ':action-costs')]
    task = ground_problem(load_problem(prob, domain))
    assert {op.cost for op in task.operators} == {2}  # the assumed :action-costs counts
    with pytest.raises(BeliefModelError, match=r"domain\.pddl:9: '-room': type written against "
                                               r'its dash \(strict mode\)'):
        load_domain(dom, strict=True)
    text = dom.read_text().replace('-room', '- room')
    dom.write_text(text)
    with pytest.raises(BeliefModelError, match=r'domain\.pddl:8: .*needs '
                                               r':disjunctive-preconditions.*\(strict mode\)'):
        load_domain(dom, strict=True)
    dom.write_text(text.replace(':typing)', ':typing :disjunctive-preconditions)'))
    with pytest.raises(BeliefModelError, match=r'domain\.pddl:9: .*needs '
                                               r':existential-preconditions.*\(strict mode\)'):
        load_domain(dom, strict=True)


def test_no_requirements_section_gets_one_for_fd(write):
    dom = write('domain.pddl', """(define (domain d)
  (:types room)
  (:predicates (at ?r - room))
  (:action go :parameters (?a ?b - room)
    :precondition (and (at ?a) (not (= ?a ?b))) :effect (and (at ?b) (not (at ?a)))))""")
    prob = write('problem.pddl', """(define (problem p) (:domain d)
  (:objects a b - room) (:init (at a)) (:goal (at b)))""")
    domain = load_domain(dom)
    assert [w.line for w in domain.warnings] == [2, 5]
    assert domain.sexpr[2] == [':requirements', ':equality', ':typing']
    task = ground_problem(load_problem(prob, domain))
    assert [op.label for op in task.operators] == ['(go a b)', '(go b a)']  # not (go a a)


def test_reading_block_sets_strictness_and_reports_each_warning_once():
    seen: list[PddlWarning] = []
    outer: list[PddlWarning] = []
    assert not default_strict()
    with reading(report=outer.append):
        with reading(report=seen.append):
            assert not default_strict()
            _load('kitchen')
            _load('kitchen')  # the same warnings again: reported once
        with reading(strict=True):
            assert default_strict()
            with pytest.raises(BeliefModelError, match='strict mode'):
                _load('blocks')
            with reading():
                assert default_strict()  # an inner block cannot relax an outer strict one
            assert not load_domain(DATA / 'blocks' / 'domain.pddl', strict=False).strict
    assert not default_strict()
    assert [str(w) for w in seen] == [str(w) for w in _load('kitchen')[0].warnings
                                      + _load('kitchen')[1].warnings]
    assert outer[:len(seen)] == seen and len(outer) == len(seen) + 1  # + blocks' domain


SCENARIO = """name: quirky
domain: domain.pddl
humans:
  - agent: student
    problem: problem.pddl
robot: {agent: robot, problem: problem.pddl}
"""


def _scenario(tmp_path: Path, extra: str = '') -> Path:
    folder = shutil.copytree(DATA / 'campus', tmp_path / 'campus')
    (folder / 'scenario.yaml').write_text(SCENARIO + extra)
    return folder / 'scenario.yaml'


def test_scenario_collects_the_warnings_of_its_pddl(tmp_path):
    path = _scenario(tmp_path)
    scenario = load_scenario(path)
    assert not scenario.strict
    assert [f'{w.path}:{w.line}' for w in scenario.warnings] == [f'{path.parent}/domain.pddl:29']


@pytest.mark.parametrize(('extra', 'strict_arg'), [('strict: true\n', None), ('', True),
                                                    ('strict: false\n', True)])
def test_scenario_strict_key_or_argument_refuses_quirks(tmp_path, extra, strict_arg):
    path = _scenario(tmp_path, extra)
    with pytest.raises(BeliefModelError) as info:
        load_scenario(path, strict=strict_arg)
    assert str(info.value).startswith(f'{path.parent}/domain.pddl:29: action '
                                      "'activity-breakfast' defined again")
    assert str(info.value).endswith('(strict mode)')


@pytest.mark.parametrize('value', ['"true"', '1', 'maybe', '[true]'])
def test_scenario_strict_key_must_be_a_boolean(tmp_path, value):
    path = _scenario(tmp_path, f'strict: {value}\n')
    with pytest.raises(BeliefModelError) as info:
        load_scenario(path)
    assert str(info.value).startswith(f'{path}: strict: expected true or false, got ')


def test_strict_scenario_without_quirks_loads(tmp_path):
    path = _scenario(tmp_path, 'strict: true\n')
    domain = path.parent / 'domain.pddl'
    text = domain.read_text()
    domain.write_text(text[:text.rindex('  (:action activity-breakfast')].rstrip() + ')\n')
    scenario = load_scenario(path)
    assert scenario.strict and scenario.warnings == ()


def test_broken_pddl_is_left_to_its_loader_outside_strict_mode(tmp_path):
    """A scenario whose domain has an error loads; the error comes when the domain is read."""
    path = _scenario(tmp_path)
    domain = path.parent / 'domain.pddl'
    domain.write_text(domain.read_text().replace('(banking))', '(bankin))', 1))
    assert load_scenario(path).warnings == ()
    with pytest.raises(BeliefModelError, match=r'domain\.pddl:\d+: .*unknown predicate bankin'):
        load_domain(domain)
    (path.parent / 'scenario.yaml').write_text(SCENARIO + 'strict: true\n')
    with pytest.raises(BeliefModelError, match=r'domain\.pddl:\d+: .*unknown predicate bankin'):
        load_scenario(path)
