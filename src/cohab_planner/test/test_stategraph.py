"""The state-graph CP-SAT encoding: paper listings, the graph cache, edge cases."""

from __future__ import annotations

from dataclasses import replace

import pytest
from cohab_core.profile import ProfileKind, ResourceProfile, make_set
from cohab_core.task import Fact
from cohab_planner.oracle import plan_violations, solve_oracle
from cohab_planner.problem import PlanningProblem, Weights
from cohab_planner.random_tasks import usar_problem
from cohab_planner.stategraph import ModelSize, solve_stategraph
from cohab_planner.timegraph import GraphCache, reachable_state_count

from .conftest import COMPROMISE, NEGOTIATION, OPPORTUNISM, indices


@pytest.mark.parametrize('prune', [True, False])
def test_compromise_listing(prune):
    result = solve_stategraph(usar_problem(12, behaviour='compromise'), prune=prune)
    assert result.status == 'OPTIMAL'
    assert result.encoding == 'stategraph'
    assert result.listing() == COMPROMISE
    assert result.objective == pytest.approx(11.9)
    assert result.requests == ()


def test_opportunism_listing():
    result = solve_stategraph(usar_problem(20, behaviour='opportunism'))
    assert result.status == 'OPTIMAL'
    assert result.listing() == OPPORTUNISM  # the tie-break puts the waiting first
    assert result.objective == pytest.approx(5.9)


@pytest.mark.parametrize('prune', [True, False])
def test_negotiation_listing_and_request(prune):
    result = solve_stategraph(usar_problem(12, behaviour='negotiation'), prune=prune)
    assert result.status == 'OPTIMAL'
    assert result.listing() == NEGOTIATION
    assert result.objective == pytest.approx(12.9)
    assert result.terms['deviation'] == pytest.approx(3.0)
    [request] = result.requests
    assert request.agent == 'commander'
    assert request.sentence == 'Can you please not use mk1 from step 7 to 9?'


@pytest.mark.parametrize('behaviour', ['compromise', 'negotiation'])
def test_equals_oracle_on_the_paper_instances(behaviour):
    problem = usar_problem(12, behaviour=behaviour)
    result = solve_stategraph(problem)
    assert result.objective == pytest.approx(solve_oracle(problem).objective, abs=1e-6)
    assert plan_violations(problem, indices(problem, result.steps)) == []


def test_cache_serves_changed_profiles():
    problem = usar_problem(20, behaviour='opportunism')
    cache = GraphCache()
    first = solve_stategraph(problem, cache=cache)
    cached = len(cache)
    assert cached >= 1
    # The commander now keeps mk1 until step 16: the robot waits longer.
    late = [replace(p, values=tuple(1.0 if 7 <= t <= 16 else 0.0 for t in range(21)))
            if p.kind is ProfileKind.USAGE and p.resource == 'mk1' else
            replace(p, values=tuple(1.0 if t >= 17 else 0.0 for t in range(21)))
            if p.fluent == Fact('at', ('mk1', 'room1')) else p.__class__(
                p.resource, p.kind, p.values + (p.values[-1],) * (21 - len(p.values)),
                p.fluent, p.source_agent)
            for p in problem.profiles.profiles]
    updated = replace(problem, profiles=make_set(0, late))
    second = solve_stategraph(updated, hint=indices(updated, first.steps), cache=cache)
    assert len(cache) == cached  # same task: transitions reused
    assert second.status == 'OPTIMAL'
    assert second.objective == pytest.approx(11.9)  # mk1 too late: back to mk2
    assert plan_violations(updated, indices(updated, second.steps)) == []


def test_hint_from_the_previous_solve():
    problem = usar_problem(16, behaviour='compromise')
    first = solve_stategraph(problem)
    again = solve_stategraph(problem, hint=indices(problem, first.steps), workers=1)
    assert again.listing() == first.listing()


def test_short_horizon_is_infeasible_with_a_reason():
    result = solve_stategraph(usar_problem(5))
    assert result.status == 'INFEASIBLE'
    assert 'T = 5' in result.reason
    assert result.steps == ()


def test_goal_against_a_static_fact_is_infeasible():
    problem = usar_problem(12)
    task = problem.task.with_goal((*problem.task.goal, next(
        lit for lit in _static_negation(problem))))
    result = solve_stategraph(replace(problem, task=task))
    assert result.status == 'INFEASIBLE'
    assert 'static' in result.reason


def _static_negation(problem: PlanningProblem):
    from cohab_core.task import Literal
    for fact in sorted(problem.task.static):
        yield Literal(fact, False)


def test_holding_a_resource_a_zero_conflict_human_uses_now():
    problem = usar_problem(12)
    task = problem.task
    held = task.with_init((task.init & ~(1 << task.index[Fact('at', ('robot', 'room1'))]))
                          | (1 << task.index[Fact('at', ('robot', 'room2'))])
                          | (1 << task.index[Fact('has', ('robot', 'mk1'))])
                          | (1 << task.index[Fact('has_medkit', ('robot',))]))
    profiles = [replace(p, values=(1.0,) + p.values[1:], zero_conflict=True)
                if p.kind is ProfileKind.USAGE and p.resource == 'mk1' else p
                for p in problem.profiles.profiles]
    result = solve_stategraph(replace(problem, task=held, profiles=make_set(0, profiles)))
    assert result.status == 'INFEASIBLE'
    assert 'zero-conflict' in result.reason


def test_lazy_lock_tracking_is_exact():
    # k1 = 0: every pick-up earns a reward, so the relaxation without (9) in the state
    # would pick mk2 up over and over; the solver must track mk2's lock and agree with DP.
    base = usar_problem(12)
    problem = PlanningProblem(base.task, 16, base.profiles, base.resources, base.robot,
                              Weights(k1=0.0, k2=10.0, k3=1.0))
    sizes: list[ModelSize] = []
    result = solve_stategraph(problem, sizes=sizes)  # a cache of its own: nothing tracked yet
    assert sizes[-1].rounds > 1
    assert result.objective == pytest.approx(solve_oracle(problem).objective, abs=1e-6)
    assert plan_violations(problem, indices(problem, result.steps)) == []


def test_reachable_state_count():
    problem = usar_problem(16, medkits=4)
    count = reachable_state_count(problem, 10_000)
    assert count is not None and count > 20
    assert reachable_state_count(problem, 5) is None


def test_eight_medkits():
    result = solve_stategraph(usar_problem(16, medkits=8))
    assert result.status == 'OPTIMAL'
    # mk5 in room6, beside hall1: two moves, pick up, three moves, triage, drop.
    assert result.objective == pytest.approx(7.9)
    assert result.listing()[2] == '03 PICK_UP_MEDKIT_ROBOT_MK5_ROOM6'
    # With T = 20 waiting for mk1 in room1 is still best.
    assert solve_stategraph(usar_problem(20, medkits=8)).objective == pytest.approx(5.9)


def test_extra_fluent_profile_without_usage():
    problem = usar_problem(12)
    extra = ResourceProfile('mk2', ProfileKind.FLUENT, (1.0,) * 14,
                            Fact('at', ('mk2', 'hall3')), 'commander')
    richer = replace(problem, profiles=make_set(0, [*problem.profiles.profiles, extra]))
    result = solve_stategraph(richer)
    assert result.objective == pytest.approx(solve_oracle(richer).objective, abs=1e-6)


def test_a_remembered_tracking_that_makes_the_graph_too_large_is_dropped():
    # USAR compromise, T = 16: 294 edges with nothing tracked, 602 with both locks tracked
    problem = usar_problem(16, 2, 'compromise')
    plain = solve_stategraph(problem, cache=GraphCache())
    cache = GraphCache()
    cache.remember(problem, (frozenset(problem.lock), frozenset()))
    result = solve_stategraph(problem, cache=cache, max_edges=400)
    assert result.status == 'OPTIMAL' and result.objective == pytest.approx(plain.objective)
    assert cache.tracked(problem) == (frozenset(), frozenset())
    # tracked from nothing, the same bound still ends a graph that outgrows it
    fresh = GraphCache()
    fresh.remember(problem, (frozenset(problem.lock), frozenset()))
    assert solve_stategraph(problem, cache=fresh, max_edges=100).status == 'UNKNOWN'
