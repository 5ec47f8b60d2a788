"""Mutated benchmark files into the instance loaders and the pipeline (property-based).

An instance of the bundled usar_gr set (|Ψ| = 6, five observations) has its obs.dat,
hyps.dat, real_hyp.dat or resources.yaml mutated byte- and token-wise (deletions,
duplications, swaps, random tokens, non-UTF-8 bytes, NUL and line separators, long
tokens) and read by the loader ``load_instance`` uses for that file; what loads goes
through ``RecognitionPipeline.run`` as ``recognize`` runs it. A loader either loads or
raises one ``CohabError`` whose text is one line leading with ``file:line:`` of the mutated
file (resources.yaml: the file; its line when the YAML is malformed); the pipeline gives a
posterior over Ψ or refuses in one line (observations no goal explains).
Derandomised, no example database.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest
from cohab_belief.hypotheses import load_hypotheses, priors
from cohab_core.errors import CohabError
from cohab_core.human import Hypothesis
from cohab_core.scenario import resolve
from cohab_recognition.benchmark import (
    load_instance,
    load_observations,
    load_real_goal,
    load_resources,
)
from cohab_recognition.pipeline import RecognitionPipeline, RecognitionSettings
from cohab_testing.mutation import BYTES, mutate
from hypothesis import HealthCheck, event, example, given, settings
from hypothesis import strategies as st

SOURCE = resolve('usar').parent.parent / 'usar_gr' / 'p05_psi6_obs5'
FILES = ('domain.pddl', 'template.pddl', 'hyps.dat', 'obs.dat', 'real_hyp.dat',
         'resources.yaml')
FUZZ = settings(deadline=None,  # the number of examples: the profile (conftest.py)
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

TOKENS = [b'(', b')', b'()', b',', b', ', b'not', b'(not', b'and', b'?l', b'-', b';', b'=',
          b'commander', b'robot', b'move', b'move_reverse', b'pick_up_medkit', b'drop_off',
          b'conduct_triage', b'conducted_triage', b'has_medkit', b'has', b'at', b'mk1',
          b'mk9', b'room1', b'hall5', b'room99', b'<HYPOTHESIS>', b'&', b' & ', b':', b'- ',
          b'[', b']', b'{', b'}', b'&a ', b'*a', b'!!binary', b'"', b"'", b'true', b'null',
          b'agent', b'objects', b'influences', b'in_use', b'{resource}', b'(at {resource} ?l)',
          b'(has ?agent {resource})']
_WORDS = re.compile(rb'\(|\)|,|[^\s(),]+|\s+')
"""Words of obs.dat / hyps.dat: parentheses, commas, atoms, blanks."""
POSITION = st.integers(0, 2**12)
INSERT = st.sampled_from([*TOKENS, *BYTES])
OPS = st.lists(st.one_of(
    st.tuples(st.just('delete'), POSITION, st.integers(1, 32)),
    st.tuples(st.just('duplicate'), POSITION, st.integers(1, 64)),
    st.tuples(st.just('swap'), POSITION, POSITION, st.integers(1, 16)),
    st.tuples(st.just('insert'), POSITION, INSERT),
    st.tuples(st.just('replace'), POSITION, st.integers(1, 8), INSERT),
    st.tuples(st.just('word-delete'), POSITION, st.integers(1, 3)),
    st.tuples(st.just('word-duplicate'), POSITION, st.integers(1, 3)),
    st.tuples(st.just('word-swap'), POSITION, POSITION),
    st.tuples(st.just('word-replace'), POSITION, st.sampled_from(TOKENS)),
    st.tuples(st.just('long'), POSITION, st.sampled_from([b'x', b'(', b')', b',', b'(not ']),
              st.sampled_from([100, 1000, 10_000]))), min_size=1, max_size=4)
"""One to four edits; positions are taken modulo the length of the text when applied."""


ORIGINAL = {name: (SOURCE / name).read_bytes() for name in FILES}
INSTANCE = load_instance(SOURCE)
PIPELINE = RecognitionPipeline(INSTANCE.task, INSTANCE.resources, INSTANCE.agent,
                               RecognitionSettings())
_RUNS: dict[tuple, CohabError | None] = {}


def recognise(hypotheses: tuple[Hypothesis, ...], observations: tuple) -> None:
    """``PIPELINE.run``, once per distinct (Ψ, θ): the same input gives the same output.

    A posterior over Ψ summing to 1, or one line of refusal (no goal explains θ, ...).
    """
    key = (hypotheses, observations)
    if key not in _RUNS:
        try:
            out = PIPELINE.run(hypotheses, observations)
            _RUNS[key] = None
            posterior = [g.posterior for g in out.posterior]
            assert len(posterior) == len(hypotheses)
            assert all(0.0 <= p <= 1.0 for p in posterior), posterior
            assert abs(sum(posterior) - 1.0) < 1e-9 or not any(posterior), posterior
        except CohabError as err:
            _RUNS[key] = err
    if _RUNS[key] is not None:
        text = str(_RUNS[key])
        assert '\n' not in text and len(text.splitlines()) == 1, repr(text[:300])
        event(f'pipeline refused: {text[:40]}')


@pytest.fixture(scope='module')
def folder(tmp_path_factory) -> Path:
    """A copy of the instance; each case rewrites one file and restores it."""
    path = tmp_path_factory.mktemp('instance')
    for name in FILES:
        shutil.copy(SOURCE / name, path / name)
    return path


def check_error(err: CohabError, path: Path, line: bool = True) -> None:
    """One line, leading with the file (and a line number if ``line``)."""
    text = str(err)
    assert text and '\n' not in text and len(text.splitlines()) == 1, repr(text[:300])
    assert err.path == str(path), text[:300]
    if line:
        assert err.line is not None and text.startswith(f'{path}:{err.line}: '), text[:300]
    else:
        assert text.startswith(f'{path}:'), text[:300]


def mutated(folder: Path, name: str, ops: list[tuple]) -> Path:
    path = folder / name
    path.write_bytes(mutate(ORIGINAL[name], ops, _WORDS, spaced=False))
    return path


@FUZZ
@given(ops=OPS)
@example(ops=[('long', 30, b'x', 100_000)])
@example(ops=[('insert', 0, b'\xff')])
@example(ops=[('insert', 10, b'\x00')])
def test_mutated_obs_dat(folder, ops):
    path = mutated(folder, 'obs.dat', ops)
    try:
        observations = load_observations(path, INSTANCE.problem, INSTANCE.agent)
    except CohabError as err:
        check_error(err, path)
        event('obs.dat: refused')
        return
    event('obs.dat: loaded')
    recognise(INSTANCE.hypotheses, observations)


@FUZZ
@given(ops=OPS)
@example(ops=[('long', 30, b'(not ', 10_000)])
@example(ops=[('insert', 0, b'\xff')])
def test_mutated_hyps_dat(folder, ops):
    path = mutated(folder, 'hyps.dat', ops)
    try:
        goals = load_hypotheses(path, INSTANCE.problem)
    except CohabError as err:
        check_error(err, path, line=err.reason != 'no hypotheses (empty Ψ)')
        event('hyps.dat: refused')
        return
    event('hyps.dat: loaded')
    hyps = tuple(Hypothesis(g, p) for g, p in zip(goals, priors(goals), strict=True))
    recognise(hyps, INSTANCE.observations)


@FUZZ
@given(ops=OPS)
def test_mutated_real_hyp_dat(folder, ops):
    path = mutated(folder, 'real_hyp.dat', ops)
    try:
        load_real_goal(path, INSTANCE.problem)
    except CohabError as err:
        check_error(err, path, line=err.reason != 'empty real goal')
        event('real_hyp.dat: refused')
        return
    event('real_hyp.dat: loaded')


@FUZZ
@given(ops=OPS)
def test_mutated_resources_yaml(folder, ops):
    path = mutated(folder, 'resources.yaml', ops)
    try:
        load_resources(path, INSTANCE.problem.name)
    except CohabError as err:
        check_error(err, path, line='invalid YAML' in str(err))
        event('resources.yaml: refused')
        return
    event('resources.yaml: loaded')


def test_resources_yaml_reader_error_is_one_line(folder):
    path = folder / 'resources.yaml'
    path.write_bytes(ORIGINAL['resources.yaml'].replace(b'agent:', b'agent:\x0b'))
    try:
        with pytest.raises(CohabError) as info:
            load_resources(path, INSTANCE.problem.name)
    finally:
        path.write_bytes(ORIGINAL['resources.yaml'])
    check_error(info.value, path)
