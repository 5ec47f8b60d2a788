"""The exact method's shortcuts keep its answers (tolerance, joint G−θ, deadlines, caps).

The corridor: locations 0..12 in a line, a move of cost 1 between neighbours either way,
the human at 1. θ = the move 10 -> 11 at the far end. Going to 0 costs 1 without θ and
21 with it (Δ = −20); going to 12 costs 11 and the optimal plan passes 10 -> 11 (Δ >= 0).
"""

from __future__ import annotations

import math
import time

import pytest
from cohab_core.human import Hypothesis, Observation
from cohab_core.search import ObservationMode, SearchResult, astar
from cohab_core.task import parse_goal
from cohab_core.transition import run_plan
from cohab_recognition.compile import observation_operators
from cohab_recognition.costs import ExactCosts, Probing, initial_gap
from cohab_recognition.joint import avoid_costs
from cohab_recognition.recognizer import Recognizer, log_likelihood

from cohab_recognition import fd

needs_fd = pytest.mark.skipif(not fd.available(), reason='no Fast Downward binary')
CELLS = 13
NEAR, FAR = parse_goal('(at0)'), parse_goal('(at12)')


@pytest.fixture
def corridor(make):
    moves = []
    for i in range(CELLS - 1):
        moves.append((f'm{i}_{i + 1}', 1, [f'(at{i})'], [], [f'(at{i + 1})'], [f'(at{i})']))
        moves.append((f'm{i + 1}_{i}', 1, [f'(at{i + 1})'], [], [f'(at{i})'], [f'(at{i + 1})']))
    return make([f'(at{i})' for i in range(CELLS)], moves, ['(at1)'])


def theta(task):
    return observation_operators(task, [Observation('', 'm10_11', ())])


def test_initial_gap():
    """P(θ|G) <= tolerance / 2 past it: σ(−β gap) <= e^(−β gap) <= tolerance / 2."""
    assert initial_gap(1e-3, 1.0) == 8 and math.exp(-8) <= 5e-4
    assert initial_gap(1e-3, 2.0) == 4
    assert initial_gap(0.0, 1.0) == math.inf and initial_gap(1e-3, 0.0) == math.inf


def test_capped_goal_is_below_the_tolerance_and_the_top_is_exact(corridor):
    exact = ExactCosts(corridor, planner='internal').costs_many([NEAR, FAR], theta(corridor))
    capped = ExactCosts(corridor, planner='internal', tolerance=1e-3).costs_many(
        [NEAR, FAR], theta(corridor))
    assert (exact[0].plus, exact[0].minus) == (21, 1)
    assert exact[1] == capped[1] and capped[1].complete  # the top goal: exact
    near = capped[0]
    assert near.capped and not near.plus_known and 9 <= near.plus < 21
    best = log_likelihood(capped[1], 1.0)
    assert log_likelihood(near, 1.0) <= best + math.log(1e-3)
    assert log_likelihood(exact[0], 1.0) <= log_likelihood(near, 1.0)  # an upper bound
    rec = Recognizer(corridor, [Hypothesis(NEAR, 0.5), Hypothesis(FAR, 0.5)], tolerance=1e-3)
    rec.reset([Observation('', 'm10_11', ())])
    near_post, far_post = rec.posterior()
    assert near_post.capped and not near_post.unknown and near_post.posterior < 1e-3


def test_capped_goals_are_searched_again_when_no_goal_is_likely(corridor, make):
    """θ serves neither goal: the best likelihood is small.

    The likeliest capped goal is searched to the end, and the cap of the others grows
    until each is below the tolerance of the best exact one (or exact itself).
    """
    goals = [NEAR, parse_goal('(at2)')]
    pairs = ExactCosts(corridor, planner='internal', tolerance=1e-3).costs_many(
        goals, theta(corridor))
    exact = ExactCosts(corridor, planner='internal').costs_many(goals, theta(corridor))
    best = max(log_likelihood(p, 1.0) for p in pairs if p.complete)
    for got, want in zip(pairs, exact, strict=True):
        assert got == want or (got.capped and log_likelihood(got, 1.0)
                               <= best + math.log(1e-3))


def test_a_past_deadline_leaves_goals_unknown_and_uncached(corridor):
    oracle = ExactCosts(corridor, planner='internal')
    late = oracle.costs_many([NEAR, FAR], theta(corridor), deadline=time.monotonic() - 1)
    assert all(not p.complete and not p.capped for p in late)
    again = oracle.costs_many([NEAR, FAR], theta(corridor))
    assert all(p.complete for p in again)


@needs_fd
def test_fd_stops_at_its_cost_cap(corridor):
    found = fd.fd_search(corridor, NEAR, theta(corridor), ObservationMode.EMBED, cap=12)
    assert found.capped and not found.complete and 12 <= found.bound <= 21
    full = fd.fd_search(corridor, NEAR, theta(corridor), ObservationMode.EMBED)
    assert full.complete and full.cost == 21


@needs_fd
def test_fd_any_of_several_goals(corridor):
    """A disjunctive goal: the least cost, reached by the goal the plan ends in."""
    found = fd.fd_search_any(corridor, [FAR, parse_goal('(at5)')], (), ObservationMode.ANY)
    assert found.cost == 4
    run = run_plan(found.plans[0], corridor.init)
    assert run.ok and corridor.satisfies(parse_goal('(at5)'), run.final)


def test_joint_avoid_settles_goals_in_turn(make):
    """avoid_costs: one search per plan found, one proof for the unsolvable rest."""
    task = make(['(s)', '(a)', '(b)'], [('oa', 2, ['(s)'], [], ['(a)'], []),
                                        ('ob', 3, ['(s)'], [], ['(b)'], [])], ['(s)'])
    calls = []
    answers = iter([SearchResult(2, ((task.operators[0],),), 1), SearchResult(math.inf, (), 5)])

    def search_any(goals):
        calls.append(list(goals))
        return next(answers)

    a, b, c = parse_goal('(a)'), parse_goal('(b)'), parse_goal('(a), (b)')
    out = avoid_costs(task, [(a, 2), (b, 3), (c, 5)], search_any)
    assert out == {a: (2, True), b: (math.inf, True), c: (math.inf, True)}
    assert calls == [[a, b, c], [b, c]]
    cut = avoid_costs(task, [(a, 2), (b, 3)],
                      lambda goals: SearchResult(math.inf, (), 9, complete=False, bound=2.5))
    assert cut == {a: (2.5, False), b: (3, False)}


@needs_fd
def test_joint_avoid_gives_the_per_goal_costs_with_fewer_searches(make):
    """θ = <oa> is necessary for (g1) and (g2): one joint proof instead of two."""
    task = make(['(s)', '(a)', '(g1)', '(g2)', '(h)'], [
        ('oa', 1, ['(s)'], [], ['(a)'], []),
        ('og1', 1, ['(a)'], [], ['(g1)'], []),
        ('og2', 1, ['(a)'], [], ['(g2)'], []),
        ('oh', 1, ['(s)'], [], ['(h)'], []),
    ], ['(s)'])
    goals = [parse_goal('(g1)'), parse_goal('(g2)'), parse_goal('(h)')]
    observed = observation_operators(task, [Observation('', 'oa', ())])
    mine = ExactCosts(task, planner='internal')
    theirs = ExactCosts(task, planner='fd')
    assert mine.costs_many(goals, observed) == theirs.costs_many(goals, observed)
    assert theirs.costs_many(goals, observed)[0].minus == math.inf
    assert (mine.searches, theirs.searches) == (6, 5)  # 3 C*, 1 G+θ, 2 G−θ or 1 joint


def test_probing_drops_lmcut_after_it_failed_more_often():
    probing = Probing()
    assert probing.lmcut
    probing.failed = 1
    assert probing.lmcut  # one try is not enough to tell
    probing.failed = 2
    assert not probing.lmcut
    probing.settled = 2
    assert probing.lmcut


def test_in_process_cap(corridor):
    found = astar(corridor, NEAR, theta(corridor), ObservationMode.EMBED, cap=9)
    assert found.capped and found.bound >= 9 and not found.complete
