"""Goal posterior of section 2.2.2: hand-checked values, infinities, incrementality."""

from __future__ import annotations

import math

import pytest
from cohab_core.errors import RecognitionError
from cohab_core.human import Hypothesis, Observation
from cohab_core.search import astar
from cohab_core.task import parse_goal
from cohab_recognition.benchmark import triage_goals
from cohab_recognition.costs import CostPair
from cohab_recognition.recognizer import Recognizer, goal_posterior, likelihood


def test_posterior_by_hand():
    """Two goals, β = 1, C(G1+θ)=10, C(G1−θ)=12 and C(G2+θ)=12, C(G2−θ)=10.

    P(θ|G1) = 1/(1+e^-2) = 0.880797, P(θ|G2) = 1/(1+e^2) = 0.119203.
    Uniform priors: posterior = (0.880797, 0.119203) (the likelihoods sum to 1).
    Priors (0.25, 0.75): joint = (0.220199, 0.089402), sum 0.309601,
    posterior = (0.711234, 0.288766).
    """
    goals = [parse_goal('(a)'), parse_goal('(b)')]
    costs = [CostPair(10, 12), CostPair(12, 10)]
    post = goal_posterior(goals, costs, [0.5, 0.5], 1.0)
    assert [g.posterior for g in post] == pytest.approx([0.880797, 0.119203], abs=1e-6)
    post = goal_posterior(goals, costs, [0.25, 0.75], 1.0)
    assert [g.posterior for g in post] == pytest.approx([0.711234, 0.288766], abs=1e-6)


def test_beta_sharpens():
    """β = 2 with Δ = ±2: 1/(1+e^-4) = 0.982014 against 0.017986."""
    goals = [parse_goal('(a)'), parse_goal('(b)')]
    post = goal_posterior(goals, [CostPair(10, 12), CostPair(12, 10)], [0.5, 0.5], 2.0)
    assert post[0].posterior == pytest.approx(0.982014, abs=1e-6)


def test_infinite_costs_without_nan():
    """C(G+θ)=inf -> 0; C(G−θ)=inf -> 1; both inf -> 0; huge finite gaps stay finite."""
    assert likelihood(CostPair(math.inf, 5), 1.0) == 0.0
    assert likelihood(CostPair(5, math.inf), 1.0) == 1.0
    assert likelihood(CostPair(math.inf, math.inf), 1.0) == 0.0
    assert likelihood(CostPair(0, 1e6), 1.0) == 1.0
    assert likelihood(CostPair(1e6, 0), 1.0) == 0.0
    goals = [parse_goal('(a)'), parse_goal('(b)'), parse_goal('(c)')]
    post = goal_posterior(goals, [CostPair(math.inf, 4), CostPair(3, math.inf),
                                  CostPair(math.inf, math.inf)], [0.2, 0.3, 0.5], 1.0)
    assert [g.posterior for g in post] == [0.0, 1.0, 0.0]
    assert not any(math.isnan(g.posterior) for g in post)


def test_posterior_when_every_likelihood_underflows():
    """Δ = −1000 and −1002 (β = 1): both P(θ|G) underflow to 0.0, the posterior does not.

    P(G1|θ) = 1 / (1 + e^-2) = 0.880797 (the log-likelihoods differ by 2), as it would be
    at any offset; β = 10 after many unneeded observations is the same situation.
    """
    goals = [parse_goal('(a)'), parse_goal('(b)')]
    costs = [CostPair(1010, 10), CostPair(1012, 10)]
    assert likelihood(costs[0], 1.0) == 0.0 and likelihood(costs[1], 1.0) == 0.0
    post = goal_posterior(goals, costs, [0.5, 0.5], 1.0)
    assert [g.posterior for g in post] == pytest.approx([0.880797, 0.119203], abs=1e-6)
    post = goal_posterior(goals, costs, [0.25, 0.75], 10.0)  # Δ gap 2 at β = 10: e^-20
    assert post[0].posterior == pytest.approx(0.25 / (0.25 + 0.75 * math.exp(-20)), rel=1e-9)
    with pytest.raises(RecognitionError, match='no goal'):
        goal_posterior(goals, costs, [0.0, 0.0], 1.0)


def test_no_goal_explains_the_observations():
    """Every likelihood 0: a RecognitionError that says so and lists the costs."""
    goals = [parse_goal('(a)'), parse_goal('(b)')]
    with pytest.raises(RecognitionError, match=r'no goal of Ψ explains the observations'):
        goal_posterior(goals, [CostPair(math.inf, 1), CostPair(math.inf, 2)], [0.5, 0.5], 1.0)


def test_bad_parameters():
    """Empty Ψ, a negative or NaN β, an unknown method: clear errors."""
    with pytest.raises(RecognitionError, match='empty hypothesis goal set'):
        goal_posterior([], [], [], 1.0)
    with pytest.raises(RecognitionError, match='beta must be'):
        goal_posterior([parse_goal('(a)')], [CostPair(1, 2)], [1.0], float('nan'))
    with pytest.raises(RecognitionError, match="unknown recognition method 'magic'"):
        Recognizer(object(), [Hypothesis(parse_goal('(a)'), 1.0)], method='magic')


def test_diamond_by_hand(diamond):
    """Ψ = {g, f}; θ = <a1>. C*(g)=2, C*(f)=3.

    g: C(g+θ) = 2 (a1 b1), C(g−θ) = 2 (a2 b2): Δ = 0, P(θ|g) = 0.5.
    f: C(f+θ) = 3 (a1 b1 e), C(f−θ) = 3 (a2 b2 e): Δ = 0, P(θ|f) = 0.5.
    θ = <a1, b1, e>: e deletes g and nothing re-adds it, so C(g+θ) = inf, P(θ|g) = 0;
    f: C(f+θ) = 3 (a1 b1 e), C(f−θ) = 3 (a2 b2 e), P(θ|f) = 0.5: f gets posterior 1.
    """
    hyps = [Hypothesis(parse_goal('(g)'), 0.5), Hypothesis(parse_goal('(f)'), 0.5)]
    rec = Recognizer(diamond, hyps)
    rec.extend(Observation('h', 'a1', ()))
    post = rec.posterior()
    assert [(g.cost_plus, g.cost_minus) for g in post] == [(2, 2), (3, 3)]
    assert [g.posterior for g in post] == pytest.approx([0.5, 0.5])
    rec.extend(Observation('h', 'b1', ()))
    rec.extend(Observation('h', 'e', ()))
    post = rec.posterior()
    assert post[0].cost_plus == math.inf and post[0].posterior == 0.0
    assert post[1].posterior == 1.0
    assert (post[1].cost_plus, post[1].cost_minus, post[1].likelihood) == (3, 3, 0.5)


def test_monotone_along_the_real_plan(gr_task):
    """Observing the plan to the real goal never lowers its posterior.

    For six real goals of the evaluation world, fed their optimal plan one action at a
    time: the posterior never drops, ends above where it started, and ends (tied) top.
    """
    goals = triage_goals()
    hyps = [Hypothesis(g, 1 / len(goals)) for g in goals]
    for i, real in enumerate(goals[:6]):
        rec = Recognizer(gr_task, hyps)
        seen = []
        for op in astar(gr_task, real).plans[0]:
            rec.extend(Observation('commander', op.schema, op.args))
            post = rec.posterior()
            seen.append(post[i].posterior)
        assert all(b >= a - 1e-12 for a, b in zip(seen, seen[1:], strict=False)), (real, seen)
        assert seen[-1] > seen[0]
        assert post[i].posterior == pytest.approx(max(g.posterior for g in post))


def test_incremental_equals_from_scratch_and_searches_less(gr_task):
    """One-at-a-time updates give the costs of a fresh recognizer, with fewer searches."""
    goals = triage_goals()
    hyps = [Hypothesis(g, 1 / len(goals)) for g in goals]
    plan = astar(gr_task, goals[2]).plans[0][:5]
    theta = [Observation('commander', op.schema, op.args) for op in plan]
    inc = Recognizer(gr_task, hyps)
    for obs in theta:
        inc.extend(obs)
        inc.posterior()
    fresh = Recognizer(gr_task, hyps)
    fresh.reset(theta)
    assert [(g.cost_plus, g.cost_minus) for g in inc.posterior()] == \
        [(g.cost_plus, g.cost_minus) for g in fresh.posterior()]
    searches = inc.oracle.searches
    inc.reset(theta)  # same θ again: everything cached
    inc.posterior()
    assert inc.oracle.searches == searches


def test_fast_method_is_a_distribution_and_ranks_the_observed_direction(gr_task):
    """fast: posterior sums to 1; walking toward room3 puts room3 above room1."""
    goals = triage_goals()
    hyps = [Hypothesis(g, 1 / len(goals)) for g in goals]
    rec = Recognizer(gr_task, hyps, method='fast')
    for op in astar(gr_task, goals[2]).plans[0][:4]:
        rec.extend(Observation('commander', op.schema, op.args))
    post = rec.posterior()
    assert math.fsum(g.posterior for g in post) == pytest.approx(1.0)
    assert post[2].posterior > post[0].posterior
