"""Predictions reuse what is known, fall back on a greedy plan; profiles in one pass."""

from __future__ import annotations

import math
import random

import pytest
from cohab_core.scenario import ResourceSpec
from cohab_core.search import SearchResult, astar
from cohab_core.task import parse_goal
from cohab_core.transition import run_plan
from cohab_recognition.prediction import (
    Continuations,
    GoalPrediction,
    WeightedPlan,
    continuations,
    followed,
    predict,
)
from cohab_recognition.profiles import _expect, _FluentSteps, resource_profiles

from cohab_recognition import fd, prediction

G = parse_goal('(g)')


def no_search(*args, **kwargs):
    raise AssertionError('no search expected')


def test_followed_plans_give_their_rests(diamond):
    """The human did a1: the rest b1 of s-a1-m1-b1-g is optimal from m1; a2's plan is not."""
    both = astar(diamond, G, max_plans=8)
    before = Continuations(tuple((diamond.init, plan) for plan in both.plans))
    a1 = diamond.operator('a1', [])
    after = a1.apply(diamond.init)
    rest = followed(before, after)
    assert [[op.schema for op in plan] for _, plan in rest.plans] == [['b1']]
    assert followed(before, diamond.init) is None  # no plan's first action leads there


def test_predict_follows_without_searching(diamond, monkeypatch):
    previous: dict = {}
    predict(diamond, [G], [1.0], [], state=diamond.init, previous=previous, max_plans=8)
    monkeypatch.setattr(prediction, 'continuations', no_search)
    after = diamond.operator('a1', []).apply(diamond.init)
    (pred,) = predict(diamond, [G], [1.0], [], state=after, previous=previous, follow=True)
    assert [p.labels for p in pred.plans] == [('(b1)',)]
    with pytest.raises(AssertionError, match='no search'):
        predict(diamond, [G], [1.0], [], state=after, previous=previous, follow=False)


def test_known_optimal_searches_serve_the_initial_state(diamond, monkeypatch):
    known = {G: astar(diamond, G)}
    monkeypatch.setattr(prediction, 'continuations', no_search)
    (pred,) = predict(diamond, [G], [1.0], [], state=diamond.init, known=known)
    assert pred.plans[0].labels == tuple(op.label for op in known[G].plans[0])


@pytest.mark.skipif(not fd.available(), reason='no Fast Downward binary')
def test_greedy_fallback_when_the_optimal_search_runs_out(diamond, monkeypatch):
    monkeypatch.setattr(prediction, 'plan_search',
                        lambda *a, **k: SearchResult(math.inf, (), 0, complete=False))
    found = continuations(diamond, G, [], max_plans=8, state=diamond.init, planner='fd')
    assert found.complete and not found.optimal and len(found.plans) == 1
    start, plan = found.plans[0]
    assert diamond.satisfies(G, run_plan(plan, start).final)
    none = continuations(diamond, G, [], max_plans=8, state=diamond.init, planner='internal')
    assert not none.complete and not none.plans  # the in-process planner has no fallback


def test_fluent_profiles_in_one_pass_equal_the_plain_sum(diamond):
    """``_FluentSteps`` against ``_expect`` on random weighted trajectories, every fact."""
    rng = random.Random(7)
    for _ in range(30):
        trajectories = []
        weights = [rng.random() for _ in range(rng.randint(1, 4))]
        for w in weights:
            states = [rng.getrandbits(len(diamond.facts)) for _ in range(rng.randint(1, 5))]
            trajectories.append((states, w / sum(weights)))
        length = 7
        steps = _FluentSteps(trajectories, length)
        for i in range(len(diamond.facts)):
            assert steps.values(i) == _expect(trajectories, 1 << i, length, False)


def test_profiles_of_a_prediction(diamond):
    """Both optimal plans, weight 1/2 each: s -a1-> m1 -b1-> g and s -a2-> m2 -b2-> g.

    Fluents read s_{t−1} and s_t: (s) only at t = 0, (g) from t = 3; usage of the
    resource whose in-use atom is (m1): in one plan at steps 1 and 2.
    """
    spec = ResourceSpec(('r',), ('(s)', '(g)'), ('(m1)',))
    plans = astar(diamond, G, max_plans=8).plans
    pred = GoalPrediction(G, 1.0, tuple(WeightedPlan(p, diamond.init, 0.5) for p in plans))
    out = resource_profiles(diamond, spec, 'h', [pred], 0)
    fluents = {str(p.fluent): p.values for p in out.profiles if p.fluent is not None}
    assert fluents == {'(s)': (1.0, 0.0, 0.0, 0.0), '(g)': (0.0, 0.0, 0.0, 1.0)}
    usage = next(p.values for p in out.profiles if p.fluent is None)
    assert usage == (0.0, 0.5, 0.5, 0.0)
