"""The test helpers do what the fuzz tests rely on."""

from __future__ import annotations

from cohab_testing.fixtures import USAR
from cohab_testing.mutation import mutate
from cohab_testing.paper_plans import PLANS

TEXT = b'(define (domain d) (:predicates (p)))'


def test_the_bundled_scenario_is_found_through_the_ament_index() -> None:
    assert (USAR / 'scenario.yaml').is_file() and (USAR / 'domain.pddl').is_file()


def test_byte_edits_take_positions_modulo_the_length() -> None:
    assert mutate(b'abc', [('delete', 4, 1)]) == b'bc'  # 4 % (3 + 1) = 0
    assert mutate(b'abc', [('insert', 1, b'X')], spaced=False) == b'aXbc'
    assert mutate(b'abc', [('insert', 1, b'X')]) == b'a X bc'
    assert mutate(b'abcd', [('swap', 0, 2, 1)]) == b'cbad'
    assert mutate(b'ab', [('long', 1, b'z', 3)]) == b'azzzb'


def test_word_edits_keep_the_other_words() -> None:
    words = mutate(TEXT, [('word-delete', 0, 1)])
    assert words == TEXT[1:]
    assert mutate(TEXT, [('word-replace', 1, b'defun')]).startswith(b'(defun ')


def test_nesting_wraps_one_list() -> None:
    nested = mutate(b'(a (b))', [('nest', 1, b'(', 2)])
    assert nested == b'(a (((b))))'
    assert nested.count(b'(') == nested.count(b')')


def test_the_plans_are_the_sections_three_plans() -> None:
    assert set(PLANS) == {'compromise', 'opportunism', 'negotiation'}
    assert len(PLANS['compromise']) == 12 and len(PLANS['negotiation']) == 10
    assert PLANS['opportunism'][:13] == ['noop'] * 13
