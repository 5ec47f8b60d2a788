"""The exact DP oracle on hand-made and paper instances."""

from __future__ import annotations

from dataclasses import replace

import pytest
from cohab_core.profile import ProfileKind, ResourceProfile, make_set
from cohab_core.task import Fact
from cohab_planner.oracle import plan_violations, solve_oracle
from cohab_planner.problem import PlanningProblem, Weights
from cohab_planner.random_tasks import usar_problem


def _index(problem: PlanningProblem, names: list[str]) -> list[int | None]:
    by_name = {op.listing_name: k for k, op in enumerate(problem.operators)}
    return [None if n == 'NOOP' else by_name[n] for n in names]


def test_compromise_optimum_is_the_mk2_plan():
    problem = usar_problem(12, behaviour='compromise')
    result = solve_oracle(problem)
    assert result.feasible
    assert result.objective == pytest.approx(11.9)  # 12 actions, demand reward 0.1
    assert result.terms['conflict'] == 0
    assert plan_violations(problem, list(result.plan)) == []


def test_negotiation_optimum_asks_for_three_steps():
    problem = usar_problem(12, behaviour='negotiation')
    result = solve_oracle(problem)
    assert result.objective == pytest.approx(12.9)  # 10 actions + 3 asked steps - 0.1
    assert result.terms['deviation'] == pytest.approx(3.0)
    assert plan_violations(problem, list(result.plan)) == []


def test_short_horizon_is_infeasible():
    assert not solve_oracle(usar_problem(5)).feasible


def test_zero_conflict_profile_is_a_hard_constraint():
    base = usar_problem(12, behaviour='negotiation')
    strict = [replace(p, zero_conflict=True) if p.kind is ProfileKind.USAGE else p
              for p in base.profiles.profiles]
    problem = replace(base, profiles=make_set(0, strict))
    # No asking allowed, and (5a) wants mk2 back in room3: no 12-step plan ...
    assert not solve_oracle(problem).feasible
    # ... but a 15-step round trip with mk2.
    longer = PlanningProblem(problem.task, 15, problem.profiles, problem.resources,
                             problem.robot, problem.weights)
    result = solve_oracle(longer)
    assert result.objective == pytest.approx(14.9)
    assert result.terms['deviation'] == 0
    assert plan_violations(longer, list(result.plan)) == []


def test_each_resource_is_locked_once():
    # With k1 = 0 every pick-up only earns its demand reward: without (9) the robot would
    # pick up mk2 again and again.
    base = usar_problem(8, behaviour='compromise')
    problem = replace(base, weights=Weights(k1=0.0, k2=10.0, k3=1.0))
    problem = PlanningProblem(problem.task, 16, problem.profiles, problem.resources,
                              problem.robot, problem.weights)
    result = solve_oracle(problem)
    assert result.feasible
    assert plan_violations(problem, list(result.plan)) == []
    picks = [k for k in result.plan if k is not None
             and problem.operators[k].schema == 'pick_up_medkit']
    assert len(picks) == len(set(picks)) <= 2


def test_violations_name_the_broken_constraint():
    problem = usar_problem(12, behaviour='compromise')
    # Picking up mk1 in room1 at step 1: the world says mk1 is in room2 until step 12.
    plan = _index(problem, ['PICK_UP_MEDKIT_ROBOT_MK1_ROOM1'] + ['NOOP'] * 11)
    found = plan_violations(problem, plan)
    assert any('(11)' in v for v in found)
    assert any('goal not reached' in v for v in found)


def test_profiles_of_other_fluents_do_not_help():
    problem = usar_problem(12, behaviour='compromise')
    extra = ResourceProfile('mk2', ProfileKind.FLUENT, (1.0,) * 14,
                            Fact('at', ('mk2', 'hall3')), 'commander')
    richer = replace(problem, profiles=make_set(0, [*problem.profiles.profiles, extra]))
    result = solve_oracle(richer)
    # mk2 "appears" in hall3, where the robot can pick it up: triage, pick, drop.
    assert result.objective < 11.9
    assert plan_violations(richer, list(result.plan)) == []
