"""The factored CP-SAT encoding of section 2.4: constraints, reduction, hints, oracle."""

from __future__ import annotations

import random
from dataclasses import replace

import pytest
from cohab_core.profile import ProfileKind, ResourceProfile, make_set
from cohab_core.task import Fact
from cohab_planner.factored import build, exactly_one_groups, solve_factored
from cohab_planner.oracle import plan_violations, solve_oracle
from cohab_planner.problem import SCALE
from cohab_planner.profiles_io import read_profiles
from cohab_planner.random_tasks import random_problem
from ortools.sat.python import cp_model

from cohab_planner import factored

from .conftest import DATA, indices, paper


@pytest.mark.parametrize('reduce_model', [True, False])
@pytest.mark.parametrize('behaviour', ['compromise', 'opportunism', 'negotiation'])
def test_reduction_keeps_the_optimum(usar, behaviour, reduce_model):
    problem = paper(usar, behaviour)
    result = solve_factored(problem, reduce_model=reduce_model)
    reference = solve_factored(problem, reduce_model=not reduce_model)
    assert result.status == reference.status == 'OPTIMAL'
    assert result.listing() == reference.listing()
    assert plan_violations(problem, indices(problem, result.steps)) == []


@pytest.mark.parametrize('horizon', [12, 16, 20])
def test_reduction_shrinks_the_model(usar, horizon):
    problem = paper(usar, 'opportunism', horizon)
    small, big = build(problem).size(), build(problem, reduce_model=False).size()
    assert small['x'] < 0.6 * big['x']
    assert small['y'] < 0.3 * big['y']
    assert small['variables'] < big['variables']


def test_g_follows_10_and_the_frame_axiom(usar):
    # Every solution's g equals the simulated lock state: holding mk1 cannot lapse without
    # a drop (frame axiom), so negotiation pays for steps 7, 8 and 9.
    problem = paper(usar, 'negotiation')
    fm = build(problem)
    solver = cp_model.CpSolver()
    assert solver.status_name(solver.solve(fm.model)) == 'OPTIMAL'
    plan = factored.decode(fm, solver)
    held = problem.held(plan)  # (10) on the plan
    for lam in ('mk1', 'mk2'):
        assert [solver.value(fm.g_value(lam, t)) if (lam, t) in fm.g else 0
                for t in range(1, problem.horizon + 1)] == [int(lam in g) for g in held[1:]]
    asked = [t for (lam, t), n in fm.n.items() if solver.value(n)]
    assert sorted(asked) == [7, 8, 9]


def test_objective_is_the_scaled_sum_of_terms(usar):
    problem = paper(usar, 'negotiation')
    fm = build(problem)
    solver = cp_model.CpSolver()
    solver.solve(fm.model)
    plan = factored.decode(fm, solver)
    primary = sum(c * solver.value(v) for v, c in fm.primary)
    assert primary == round(SCALE * problem.objective(plan)['objective'])
    early = sum(t for t, k in enumerate(plan, start=1) if k is not None)
    assert solver.objective_value == primary * factored.tiebreak_weight(12) + early


def test_11_forbids_a_pick_up_below_epsilon(usar):
    # (at mk1 room1) is 0.005 from step 13 on: below ε = 0.01 the robot may not count on it.
    profiles = read_profiles(DATA)
    low = make_set(0, [replace(p, values=tuple(0.005 * v for v in p.values))
                       if p.fluent == Fact('at', ('mk1', 'room1')) else p
                       for p in profiles.profiles])
    result = solve_factored(paper(usar, 'opportunism', profiles=low))
    assert 'PICK_UP_MEDKIT_ROBOT_MK1_ROOM1' not in ' '.join(result.listing())
    assert result.cost == 12  # back to mk2 from room3


def test_zero_conflict_profile_is_a_hard_constraint(usar):
    profiles = read_profiles(DATA)
    hard = make_set(0, [replace(p, zero_conflict=True) for p in profiles.profiles])
    problem = paper(usar, 'compromise', profiles=hard, k2=0.01, usage_limit=0.0)
    result = solve_factored(problem)  # conflicts nearly free, but forbidden
    assert result.status == 'OPTIMAL'
    plan = indices(problem, result.steps)
    assert not any('mk1' in problem.held(plan)[t] for t in range(7, 13))
    soft = solve_factored(paper(usar, 'compromise', k2=0.01, usage_limit=0.0))
    assert soft.cost == 8  # without the hard constraint mk1 from room2 is cheaper


@pytest.mark.parametrize('limit, cost', [(0.0, 8), (0.6, 8), (0.5, 12), (0.2, 12)])
def test_usage_limit_is_a_chance_constraint_on_conflicts(usar, limit, cost):
    # The commander holds mk1 7..12 with probability 0.5: cheap conflicts (k2 = 0.01) make
    # mk1 from room2 the best plan unless holding it where G >= δ is forbidden.
    half = make_set(0, [replace(p, values=tuple(0.5 * v for v in p.values))
                        if p.kind is ProfileKind.USAGE else p
                        for p in read_profiles(DATA).profiles])
    problem = paper(usar, 'compromise', profiles=half, k2=0.01, usage_limit=limit)
    assert problem.forbidden['mk1'] == (frozenset(range(7, 13)) if 0 < limit <= 0.5
                                        else frozenset())
    for encoding in (solve_factored,):
        assert encoding(problem).cost == cost


def test_priority_weights_the_profiles(usar):
    # A second, low-priority human who does not use mk1 halves G^mk1: still a conflict.
    profiles = read_profiles(DATA)
    other = ResourceProfile('mk1', ProfileKind.USAGE, (0.0,) * 14, None, 'nurse', 1.0)
    problem = paper(usar, 'compromise', profiles=make_set(0, [*profiles.profiles, other]))
    assert problem.usage['mk1'][7] == pytest.approx(0.5)
    assert solve_factored(problem).cost == 12


def test_hint_from_the_previous_plan(usar):
    problem = paper(usar, 'opportunism')
    first = solve_factored(problem)
    again = solve_factored(problem, hint=indices(problem, first.steps))
    assert again.listing() == first.listing()
    assert again.status == 'OPTIMAL'


def test_exactly_one_group_is_the_robots_location(usar):
    problem = paper(usar, 'compromise')
    groups = exactly_one_groups(problem)
    assert [{str(problem.task.facts[i]) for i in g} for g in groups] == [
        {f'(at robot {loc})' for loc in ('room1', 'room2', 'room3', 'room4', 'room5', 'room6',
                                         'room7', 'room8', 'hall1', 'hall2', 'hall3',
                                         'hall4', 'hall5')}]


@pytest.mark.parametrize('seed', range(40))
def test_equals_the_oracle_on_random_problems(seed):
    problem = random_problem(random.Random(1000 + seed))
    oracle = solve_oracle(problem)
    for reduce_model in (True, False):
        result = solve_factored(problem, reduce_model=reduce_model, workers=1)
        if not oracle.feasible:
            assert result.status == 'INFEASIBLE' and result.reason
            continue
        assert result.status == 'OPTIMAL'
        assert result.objective == pytest.approx(oracle.objective, abs=1e-9)
        assert plan_violations(problem, indices(problem, result.steps)) == []


def test_hint_shifted_to_a_later_origin(usar):
    from cohab_core.plan import PlanResult
    from cohab_planner.solve import shift_hint, solve

    earlier = solve(paper(usar, 'compromise'), encoding='factored')
    assert earlier.origin == 0
    profiles = read_profiles(DATA)
    later = paper(usar, 'compromise', profiles=make_set(3, profiles.profiles))
    shifted = shift_hint(later, earlier)
    assert [None if k is None else later.operators[k].listing_name for k in shifted] == [
        line.split()[1] for line in earlier.listing()[3:]] + [None] * 3
    assert shift_hint(later, PlanResult('INFEASIBLE')) is None
    result = solve(later, encoding='factored', hint=earlier)
    assert result.origin == 3 and result.status == 'OPTIMAL'
