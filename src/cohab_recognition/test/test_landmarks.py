"""Landmark-based recognition (Pereira, Oren & Meneguzzi 2017): hand-checked labels and scores.

The task: from (s), ``oa`` makes (a) and ``ob`` makes (b); (g1) needs (a), (g2) can be had
from (a) or from (b), (x) needs (g2), (z) is never reached. So L(g1) = {g1, a, s},
L(g2) = {g2, s}, L(x) = {x, g2, s}.
"""

from __future__ import annotations

import math

import pytest
from cohab_core.errors import RecognitionError
from cohab_core.human import Hypothesis, Observation
from cohab_core.task import Fact, parse_goal
from cohab_recognition.landmarks import LandmarkScores, fact_landmarks
from cohab_recognition.recognizer import Recognizer

G1, G2 = parse_goal('(g1)'), parse_goal('(g2)')


@pytest.fixture
def task(make):
    return make(['(s)', '(a)', '(b)', '(g1)', '(g2)', '(x)', '(z)', '(y)'], [
        ('oa', 1, ['(s)'], [], ['(a)'], []),
        ('ob', 1, ['(s)'], [], ['(b)'], []),
        ('og1', 1, ['(a)'], [], ['(g1)'], []),
        ('og2a', 1, ['(a)'], [], ['(g2)'], []),
        ('og2b', 1, ['(b)'], [], ['(g2)'], []),
        ('ox', 1, ['(g2)'], [], ['(x)'], []),
        ('oz', 1, ['(y)'], [], ['(z)'], []),
    ], ['(s)'])


def names(task, label):
    return sorted(str(task.facts[i]) for i in range(len(task.facts)) if label >> i & 1)


def test_labels_are_the_relaxed_landmarks(task):
    labels = fact_landmarks(task)
    by = {str(f): labels[i] for i, f in enumerate(task.facts)}
    assert names(task, by['(g1)']) == ['(a)', '(g1)', '(s)']
    assert names(task, by['(g2)']) == ['(g2)', '(s)']  # through (a) or through (b)
    assert names(task, by['(x)']) == ['(g2)', '(s)', '(x)']
    assert by['(z)'] is None and by['(y)'] is None  # never reached


def test_scores_by_hand(task):
    """θ = <oa>: A = {s, a}; h_gc(g1) = 2/3, h_gc(g2) = 1/2.

    s is shared (weight 1/2), so h_uniq(g1) = (1/2 + 1) / (1/2 + 1 + 1) = 0.6 and
    h_uniq(g2) = (1/2) / (3/2) = 1/3.
    """
    oa = task.operator('oa', [])
    g1, g2 = LandmarkScores(task).scores([G1, G2], [oa])
    assert (g1.completion, g1.uniqueness) == pytest.approx((2 / 3, 0.6))
    assert (g2.completion, g2.uniqueness) == pytest.approx((1 / 2, 1 / 3))


def test_posterior_from_the_scores(task):
    """P(G|θ) ∝ exp(β |θ| s(G)), s = (h_uniq + h_gc) / 2; θ empty leaves the prior."""
    hyps = [Hypothesis(G1, 0.5), Hypothesis(G2, 0.5)]
    rec = Recognizer(task, hyps, method='landmarks')
    assert [g.posterior for g in rec.posterior()] == pytest.approx([0.5, 0.5])
    rec.reset([Observation('', 'oa', ())])
    s1, s2 = (0.6 + 2 / 3) / 2, (1 / 3 + 1 / 2) / 2
    g1, g2 = rec.posterior()
    assert g1.posterior == pytest.approx(1 / (1 + math.exp(s2 - s1)))
    assert (g1.completion, g1.uniqueness) == pytest.approx((2 / 3, 0.6))
    assert math.isnan(g1.cost_plus) and g1.complete
    rec.reset([Observation('', 'oa', ()), Observation('', 'ob', ())])
    _, both = rec.posterior()
    assert both.completion == 0.5  # (b) is no landmark of g2: the evidence is unchanged


def test_unreachable_goals_get_nothing(task):
    hyps = [Hypothesis(G1, 0.5), Hypothesis(parse_goal('(z)'), 0.5)]
    rec = Recognizer(task, hyps, method='landmarks')
    rec.reset([Observation('', 'oa', ())])
    assert [g.posterior for g in rec.posterior()] == [1.0, 0.0]
    alone = Recognizer(task, [Hypothesis(parse_goal('(z)'), 0.5),
                              Hypothesis(parse_goal('(y), (z)'), 0.5)], method='landmarks')
    alone.reset([Observation('', 'oa', ())])
    with pytest.raises(RecognitionError, match='no goal of Ψ explains'):
        alone.posterior()


def test_waiting_speaks_against_goals_not_reached(task):
    """Idle steps in a state where g1 holds: one unit of evidence each against g2."""
    hyps = [Hypothesis(G1, 0.5), Hypothesis(G2, 0.5)]
    rec = Recognizer(task, hyps, method='landmarks')
    rec.reset([Observation('', 'oa', ())])
    state = task.state_of([Fact('s'), Fact('a'), Fact('g1')])
    still = [g.posterior for g in rec.posterior()]
    waited = [g.posterior for g in rec.posterior(idle=2, state=state)]
    assert waited[0] > still[0]
    ratio = (waited[0] / waited[1]) / (still[0] / still[1])
    assert ratio == pytest.approx(math.exp(2))


def test_variants_count_only_what_they_share(make):
    """An observation of a name with two variants achieves the facts both imply."""
    task = make(['(s)', '(a)', '(b)', '(g)'], [
        ('go', 1, ['(s)'], [], ['(a)', '(g)'], []),
        ('go', 1, ['(s)'], [], ['(b)', '(g)'], []),
        ('ga', 1, ['(a)'], [], ['(g)'], []),
    ], ['(s)'])
    scores = LandmarkScores(task)
    both = task.operators[:2]
    done = scores.achieved([both])
    assert names(task, done) == ['(g)', '(s)']
