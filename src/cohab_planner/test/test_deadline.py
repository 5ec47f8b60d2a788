"""Time limits cover model building: a passed deadline stops the builders (counted work)."""

from __future__ import annotations

import math

import pytest
from cohab_core.building import BuildingSpec
from cohab_core.errors import OutOfTimeError
from cohab_planner.deadline import Deadline
from cohab_planner.factored import build
from cohab_planner.oracle import plan_violations
from cohab_planner.random_tasks import usar_problem
from cohab_planner.solve import Planner
from cohab_planner.stategraph import OUT_OF_TIME, solve_stategraph
from cohab_planner.timegraph import CHECK_EVERY, GraphCache

from cohab_planner import estimate

from .building_helpers import building_problem
from .conftest import indices

TINY = 1e-9
"""A time limit that has passed at the first deadline check."""


def test_deadline_records_work_and_stops():
    deadline = Deadline.after(None)
    deadline.check('states', 3)
    assert deadline.work == {'states': 3} and deadline.left() == math.inf
    deadline.at = -math.inf
    with pytest.raises(OutOfTimeError) as info:
        deadline.check('edge costs')
    assert info.value.stage == 'edge costs'


def test_a_tiny_limit_stops_the_state_graph_before_its_space_is_explored(tmp_path):
    _, problem = building_problem(tmp_path, BuildingSpec(24, 6, 1, 2), 30)
    full = Planner()
    full.solve(problem, encoding='stategraph', time_limit=60.0)
    explored = full.last_work['states']
    planner = Planner()
    result = planner.solve(problem, encoding='stategraph', time_limit=TINY)
    assert result.status == 'UNKNOWN' and result.reason.startswith(OUT_OF_TIME)
    assert planner.last_work.get('states', 0) <= CHECK_EVERY < explored


def test_a_tiny_limit_stops_the_factored_model_at_its_first_step():
    problem = usar_problem(30, 2, 'compromise')
    planner = Planner()
    result = planner.solve(problem, encoding='factored', time_limit=TINY)
    assert result.status == 'UNKNOWN' and 'building the model' in result.reason
    assert planner.last_work.get('factored steps', 0) == 0  # none of the 30 steps built
    with pytest.raises(OutOfTimeError):
        build(problem, deadline=Deadline.after(TINY))


def test_auto_stops_while_choosing():
    planner = Planner()
    result = planner.solve(usar_problem(20, 4, 'opportunism'), time_limit=TINY)
    assert result.status == 'UNKNOWN' and OUT_OF_TIME in result.reason


def test_out_of_time_keeps_a_hint_that_is_still_a_plan():
    problem = usar_problem(16, 2, 'compromise')
    planner = Planner()
    first = planner.solve(problem)
    assert first.status == 'OPTIMAL'
    again = Planner().solve(problem, encoding='factored', time_limit=TINY, hint=first)
    assert again.status == 'FEASIBLE' and again.steps == first.steps
    assert again.objective == pytest.approx(first.objective)
    assert plan_violations(problem, indices(problem, again.steps)) == []
    assert 'previous plan' in again.reason


def test_a_passed_deadline_in_the_stategraph_solver_is_unknown_not_an_exception():
    problem = usar_problem(12, 2, 'compromise')
    result = solve_stategraph(problem, deadline=Deadline(at=-math.inf), cache=GraphCache())
    assert result.status == 'UNKNOWN' and result.reason.startswith(OUT_OF_TIME)


def test_auto_chooses_by_the_predicted_times(monkeypatch):
    problem = usar_problem(16, 2, 'compromise')
    planner = Planner()
    result = planner.solve(problem)
    optimum = result.objective
    choice = planner.last_choice
    assert result.encoding == choice.encoding == 'stategraph'
    assert choice.edges is not None and choice.stategraph_s <= choice.factored_s
    # a factored model predicted nearly free: the break-even point is one edge
    monkeypatch.setattr(estimate, 'FACTORED_SCALE_S', 0.0)
    monkeypatch.setattr(estimate, 'FACTORED_FIXED_S', 0.0)
    planner = Planner()
    result = planner.solve(problem)
    assert planner.last_choice.encoding == result.encoding == 'factored'
    assert planner.last_choice.edges is None
    assert result.objective == pytest.approx(optimum)


def test_edge_budget_grows_with_the_predicted_factored_time():
    small, large = usar_problem(12, 2), usar_problem(12, 8)
    assert estimate.edge_budget(small) < estimate.edge_budget(large)
    assert estimate.edge_budget(small, explored=True) > estimate.edge_budget(small)


def test_a_tracked_state_graph_past_the_break_even_point_falls_back(monkeypatch):
    # USAR negotiation at T = 20: the untracked graph (a few hundred edges) is chosen, then
    # tracking locks and demands grows it to about 96,000 edges
    problem = usar_problem(20, 2, 'negotiation')
    graph = Planner().solve(problem, time_limit=30)
    assert graph.encoding == 'stategraph' and graph.status == 'OPTIMAL'
    # a factored model predicted 10x faster: the break-even point falls to about 12,000 edges
    monkeypatch.setattr(estimate, 'FACTORED_SCALE_S', estimate.FACTORED_SCALE_S / 10)
    assert 1_000 < estimate.edge_budget(problem) < 50_000
    planner = Planner()
    result = planner.solve(problem, time_limit=30)
    assert planner.last_choice.encoding == 'stategraph'
    assert result.encoding == 'factored' and result.status == 'OPTIMAL'
    assert result.objective == pytest.approx(graph.objective)
