"""Mutated model files into the model layer's loaders (property-based, hypothesis).

The bundled USAR domain, the commander's problem and scenario.yaml are mutated byte- and
token-wise (deletions, duplications, swaps, random tokens, non-UTF-8 bytes, NUL and line
separators, long tokens, deep nesting) and read the way the CLIs read them:
``load_domain`` and ``load_problem`` (checks, file:line errors), ``ground_problem`` (Fast
Downward's translator), ``load_scenario`` and ``load_agent_task`` (the names of a scenario
cross-checked against its problems). Each case either loads or raises one
``BeliefModelError`` whose text is one line, leads with the file it names (one of the
instance's), and, for an error found reading PDDL, with its line. Warnings (quirks the
reader accepts) are fine. Derandomised, no example database.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from cohab_core.errors import BeliefModelError, CohabError
from cohab_core.names import check_agent_problem
from cohab_core.pddl import Problem, ground_problem, load_domain, load_problem
from cohab_core.scenario import load_scenario
from cohab_testing.fixtures import USAR
from cohab_testing.mutation import BYTES, mutate
from hypothesis import HealthCheck, event, example, given, settings
from hypothesis import strategies as st

FILES = ('domain.pddl', 'commander.pddl', 'robot.pddl', 'scenario.yaml')
FUZZ = settings(deadline=None,  # the number of examples: the profile (conftest.py)
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.function_scoped_fixture])

PDDL_TOKENS = [
    b'(', b')', b'()', b'and', b'not', b'or', b'imply', b'forall', b'exists', b'when', b'either',
    b'?x', b'?a', b'?', b'-', b'- object', b'object', b'agent', b'location', b'medkit',
    b':action', b':parameters', b':precondition', b':effect', b':requirements', b':types',
    b':predicates', b':constants', b':functions', b':adl', b':conditional-effects',
    b':typing', b':strips', b':domain', b':objects', b':init', b':goal', b':metric',
    b'minimize', b'=', b'increase', b'(total-cost)', b'(= (total-cost) 0)', b'0', b'-1',
    b'1e999', b'define', b'domain', b'problem', b'usar', b'at', b'has', b'has_medkit',
    b'commander', b'robot', b'mk1', b'room1', b'move', b';', b'number']
YAML_TOKENS = [
    b':', b': ', b'- ', b'[', b']', b'{', b'}', b',', b'&a ', b'*a', b'<<: *a', b'? ',
    b'!!python/object/apply:os.system ["true"]', b'!!binary', b'!!str', b'"', b"'", b'|',
    b'>', b'#', b'true', b'false', b'null', b'~', b'.nan', b'.inf', b'1e999', b'-5', b'0x10',
    b'"false"', b'domain.pddl', b'commander.pddl', b'robot.pddl', b'scenario.yaml', b'..',
    b'/', b'humans', b'agent', b'robot', b'commander', b'medic', b'problem', b'domain',
    b'priority', b'zero_conflict', b'hypotheses', b'filter', b'extra', b'priors', b'file',
    b'resources', b'objects', b'influences', b'in_use', b'mk1', b'mk9', b'{resource}',
    b'parameters', b'horizon', b'method', b'behaviour', b'layout', b'---', b'...',
    b'%YAML 1.1', b'(at {resource} ?l)', b'(not (has_medkit commander))', b'  ', b'    ']
POSITION = st.integers(0, 2**16)


def _op(tokens: list[bytes], longest: int) -> st.SearchStrategy[tuple]:
    """One edit: positions are taken modulo the length of the text when applied."""
    insert = st.sampled_from([*tokens, *BYTES])
    return st.one_of(
        st.tuples(st.just('delete'), POSITION, st.integers(1, 64)),
        st.tuples(st.just('duplicate'), POSITION, st.integers(1, 64)),
        st.tuples(st.just('swap'), POSITION, POSITION, st.integers(1, 32)),
        st.tuples(st.just('insert'), POSITION, insert),
        st.tuples(st.just('replace'), POSITION, st.integers(1, 16), insert),
        st.tuples(st.just('word-delete'), POSITION, st.integers(1, 4)),
        st.tuples(st.just('word-duplicate'), POSITION, st.integers(1, 4)),
        st.tuples(st.just('word-swap'), POSITION, POSITION),
        st.tuples(st.just('word-replace'), POSITION, st.sampled_from(tokens)),
        st.tuples(st.just('long'), POSITION, st.sampled_from([b'x', b'(', b')', b'(and ']),
                  st.sampled_from([100, longest // 10, longest])),
        st.tuples(st.just('nest'), POSITION, st.sampled_from([b'(and ', b'(not ', b'(or ']),
                  st.sampled_from([2, 50, 2000])))


def mutations(tokens: list[bytes], longest: int) -> st.SearchStrategy[list[tuple]]:
    """One to four edits; a 'long' one repeats a token up to ``longest`` times."""
    return st.lists(_op(tokens, longest), min_size=1, max_size=4)


@pytest.fixture(scope='module')
def instance(tmp_path_factory) -> Path:
    """A copy of the USAR scenario folder; each case rewrites one file and restores it."""
    folder = tmp_path_factory.mktemp('usar')
    for name in FILES:
        shutil.copy(USAR / name, folder / name)
    return folder


ORIGINAL = {name: (USAR / name).read_bytes() for name in FILES}
_GROUNDED: dict[tuple, BeliefModelError | None] = {}


_READ: dict[tuple[Path, Path], Problem | BeliefModelError] = {}


def read_unchanged(domain: Path, problem: Path) -> Problem:
    """``load_problem(problem, load_domain(domain))`` for files no case rewrites, read once."""
    key = (domain, problem)
    if key not in _READ:
        try:
            _READ[key] = load_problem(problem, load_domain(domain))
        except BeliefModelError as err:
            _READ[key] = err
    if isinstance(_READ[key], BeliefModelError):
        raise _READ[key]
    return _READ[key]


def ground(problem: Problem) -> None:
    """``ground_problem``, once per distinct input: what it reads of the domain and problem.

    Most mutations that keep a file loadable change a comment or a blank only; grounding
    the same trees again would give the same task or error.
    """
    domain = problem.domain
    key = (domain.path, repr(domain.sexpr), tuple(sorted(domain.requirements)),
           tuple(problem.objects.items()), problem.init, problem.goal, problem.metric)
    if key not in _GROUNDED:
        try:
            ground_problem(problem)
            _GROUNDED[key] = None
        except BeliefModelError as err:
            _GROUNDED[key] = err
    if _GROUNDED[key] is not None:
        raise _GROUNDED[key]


KNOWN: dict[str, tuple[str, str]] = {}
"""Failures found by these tests, not fixed yet: the text that marks them, and the bug. Each
has an xfail(strict=True) regression test below; the fuzzing goes on past them."""


def known_bug(text: str) -> str:
    """The KNOWN bug a multi-line error text shows, '' if none."""
    return next((name for name, (mark, _) in KNOWN.items()
                 if mark and mark in text and '\n' in text), '')


def names_a_file(err: CohabError, folder: Path, line: bool) -> str:
    """The error is one line leading with a file of the instance (and its line if ``line``)."""
    text = str(err)
    if known_bug(text):
        event(f'known bug: {known_bug(text)}')
        text = text.splitlines()[0]
        line = False
    assert text and '\n' not in text and len(text.splitlines()) == 1, repr(text[:300])
    assert err.path is not None, f'no file named: {text[:300]!r}'
    assert Path(err.path).resolve().parent == folder.resolve(), text[:300]
    assert Path(err.path).name in FILES, text[:300]
    assert text.startswith(f'{err.path}:'), text[:300]
    if line:
        assert err.line is not None and text.startswith(f'{err.path}:{err.line}: '), text[:300]
    return text


def read_pddl(folder: Path, changed: str) -> str:
    """Read the domain and the commander's problem and ground them, as load_agent_task does.

    Returns the stage reached: 'loaded' or where it stopped.
    """
    stage = 'domain'
    try:
        domain = load_domain(folder / 'domain.pddl')
        stage = 'problem'
        problem = load_problem(folder / 'commander.pddl', domain)
        stage = 'ground'
        ground(problem)
    except BeliefModelError as err:
        names_a_file(err, folder, line=stage != 'ground')
        event(f'{changed}: refused at {stage}')
        return stage
    event(f'{changed}: loaded')
    return 'loaded'


def rewrite(folder: Path, name: str, data: bytes):
    """Context: ``name`` holds ``data`` inside, its original text after."""
    class _Rewrite:
        def __enter__(self) -> Path:
            (folder / name).write_bytes(data)
            return folder

        def __exit__(self, *exc: object) -> None:
            (folder / name).write_bytes(ORIGINAL[name])
    return _Rewrite()


@FUZZ
@given(ops=mutations(PDDL_TOKENS, 20_000))
@example(ops=[('long', 700, b'(and ', 5000)])
@example(ops=[('long', 700, b'(', 100_000)])
@example(ops=[('nest', 860, b'(and ', 2000)])
@example(ops=[('insert', 120, b'\xff')])
def test_mutated_domain(instance, ops):
    with rewrite(instance, 'domain.pddl', mutate(ORIGINAL['domain.pddl'], ops)) as folder:
        read_pddl(folder, 'domain')


@FUZZ
@given(ops=mutations(PDDL_TOKENS, 20_000))
@example(ops=[('long', 600, b'(and ', 5000)])
@example(ops=[('nest', 838, b'(and ', 2000)])
@example(ops=[('long', 600, b'(', 100_000)])
@example(ops=[('insert', 300, b'\x00')])
def test_mutated_problem(instance, ops):
    with rewrite(instance, 'commander.pddl', mutate(ORIGINAL['commander.pddl'], ops)) as folder:
        read_pddl(folder, 'problem')


@FUZZ
@given(ops=mutations(YAML_TOKENS, 5000))
@example(ops=[('insert', 0, b'!!python/object/apply:os.system ["true"]')])
@example(ops=[('replace', 100, 1, b'\xff')])
@example(ops=[('long', 1713, b'(and ', 100_000)])
def test_mutated_scenario(instance, ops):
    with rewrite(instance, 'scenario.yaml', mutate(ORIGINAL['scenario.yaml'], ops)) as folder:
        stage = 'scenario'
        try:
            scenario = load_scenario(folder / 'scenario.yaml')
            for spec in (*scenario.humans, *([scenario.robot] if scenario.robot else [])):
                stage = 'pddl'
                problem = read_unchanged(spec.domain, spec.problem)
                stage = 'names'
                check_agent_problem(scenario, spec, problem)
                stage = 'ground'
                ground(problem)
        except BeliefModelError as err:
            text = names_a_file(err, folder, line=stage == 'pddl')
            if stage in ('scenario', 'names'):
                assert err.path == str(folder / 'scenario.yaml'), text[:300]
            event(f'scenario: refused at {stage}')
            return
        event('scenario: loaded')


# -- what the fuzzing found: one regression test each -----------------------------------------
@pytest.mark.parametrize(('old', 'new'), [
    (b'(:functions (total-cost) - number)', b'(:functions (total-cost) - umber)'),
    (b'(not (at ?m ?l)) (increase (total-cost) 1)', b'(not (at ?m ?l)) (increase ?a ?m)'),
])
def test_grounding_errors_are_one_line(instance, old, new):
    """What FD refuses in several lines (SystemExit, ParseError) is refused in one, with a line.

    The checks before FD (functions' types, the cost effect) find these.
    """
    assert old in ORIGINAL['domain.pddl']
    with rewrite(instance, 'domain.pddl', ORIGINAL['domain.pddl'].replace(old, new)) as folder:
        with pytest.raises(BeliefModelError) as info:
            ground_problem(load_problem(folder / 'commander.pddl',
                                        load_domain(folder / 'domain.pddl')))
    names_a_file(info.value, instance, line=True)


def test_yaml_reader_errors_are_one_line_with_the_line(instance):
    data = ORIGINAL['scenario.yaml'].replace(b'humans:', b'humans:\x0b')
    with rewrite(instance, 'scenario.yaml', data) as folder:
        with pytest.raises(BeliefModelError) as info:
            load_scenario(folder / 'scenario.yaml')
    assert '\n' not in str(info.value) and info.value.line is not None


def test_a_file_name_too_long_is_refused(instance):
    data = ORIGINAL['scenario.yaml'].replace(b'problem: commander.pddl',
                                             b'problem: ' + b'x' * 300 + b'.pddl')
    with rewrite(instance, 'scenario.yaml', data) as folder:
        with pytest.raises(BeliefModelError, match=r'humans\[0\]\.problem'):
            load_scenario(folder / 'scenario.yaml')


@pytest.mark.parametrize(('name', 'old'), [
    ('domain.pddl', b'(and (at ?a ?from) (connected ?from ?to))'),
    ('commander.pddl', b'(and (conducted_triage commander room1) (not (has_medkit commander)))'),
])
def test_deep_nesting_is_refused(instance, name, old):
    data = ORIGINAL[name].replace(old, b'(and ' * 2000 + old + b')' * 2000, 1)
    assert data != ORIGINAL[name]
    with rewrite(instance, name, data) as folder:
        with pytest.raises(BeliefModelError) as info:
            load_problem(folder / 'commander.pddl', load_domain(folder / 'domain.pddl'))
    assert info.value.path == str(folder / name) and info.value.line is not None
