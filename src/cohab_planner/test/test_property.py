"""Property tests: every CP-SAT encoding agrees with the exact oracle.

Random small USAR maps, profiles, horizons and weights from ``random_tasks``; for each
case the encoding's status must match the oracle's feasibility, its optimum must equal
the oracle's (to 1e-6: the generated coefficients are exact multiples of 1/SCALE), its
plan must be valid under the robot's model (``plan_violations``: the foundation's
validator for non-ξ preconditions and the goal, then (11), (9), zero-conflict, (5a)) and
``problem.objective`` of the plan must be the reported objective. Hypothesis runs
derandomised without an example database, so the cases are the same on every run.
"""

from __future__ import annotations

import dataclasses
import random

import pytest
from cohab_core.plan import PlanResult
from cohab_planner.factored import solve_factored
from cohab_planner.oracle import plan_violations, solve_oracle
from cohab_planner.problem import PlanningProblem
from cohab_planner.random_tasks import random_problem, rounding_bound
from cohab_planner.stategraph import solve_stategraph
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from .conftest import indices


def _settings(examples: int) -> settings:
    """``examples`` under the ``ci`` profile (conftest.py), five times as many under ``fuzz``."""
    scale = max(1, settings.default.max_examples // 200)
    return settings(max_examples=examples * scale, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])



def _check(problem: PlanningProblem, result: PlanResult, tolerance: float = 1e-6) -> None:
    oracle = solve_oracle(problem)
    assert result.solved == oracle.feasible, (result.status, result.reason)
    if not oracle.feasible:
        assert result.status == 'INFEASIBLE' and result.reason
        return
    assert result.status == 'OPTIMAL'
    assert abs(result.objective - oracle.objective) <= tolerance, (result.objective,
                                                                   oracle.objective)
    plan = indices(problem, result.steps)
    assert plan_violations(problem, plan) == []
    assert abs(problem.objective(plan)['objective'] - result.objective) <= 1e-9


@_settings(200)
@given(st.randoms(use_true_random=False))
def test_stategraph_equals_oracle(rng: random.Random):
    problem = random_problem(rng)
    _check(problem, solve_stategraph(problem, workers=1))


@_settings(100)
@given(st.randoms(use_true_random=False))
def test_stategraph_without_pruning_equals_oracle(rng: random.Random):
    # The CP-SAT flow model over every reachable edge, side constraints (9) included.
    problem = random_problem(rng)
    _check(problem, solve_stategraph(problem, workers=1, prune=False))


@_settings(200)
@given(st.randoms(use_true_random=False))
def test_factored_equals_oracle(rng: random.Random):
    problem = random_problem(rng)
    _check(problem, solve_factored(problem, time_limit=30.0, workers=2))


@_settings(40)
@given(st.randoms(use_true_random=False))
def test_rounded_profiles_within_the_scaling_bound(rng: random.Random):
    # Profile values on a 0.01 grid: SCALE rounding may pick a plan whose real objective
    # is worse, but by no more than the rounding bound.
    problem = random_problem(rng, exact=False)
    _check(problem, solve_stategraph(problem, workers=1), rounding_bound(problem))


EXTRA_COSTS = {'demand_cost': (0.01, 1.0, 5.0, 20.0), 'placed_cost': (0.01, 0.5, 2.0)}
"""Weights outside the paper's text, and the values drawn (the authors' code: c_y = 0.01)."""


def _with_extra_cost(rng: random.Random, weight: str) -> PlanningProblem:
    """A random problem that also charges ``weight`` (c_h per demand, or c_y per placed step)."""
    problem = random_problem(rng)
    cost = rng.choice(EXTRA_COSTS[weight])
    return dataclasses.replace(problem, weights=dataclasses.replace(problem.weights,
                                                                    **{weight: cost}))


@pytest.mark.parametrize('weight', EXTRA_COSTS)
@_settings(100)
@given(rng=st.randoms(use_true_random=False))
def test_extra_cost_stategraph_equals_oracle(weight: str, rng: random.Random):
    problem = _with_extra_cost(rng, weight)
    _check(problem, solve_stategraph(problem, workers=1))


@pytest.mark.parametrize('weight', EXTRA_COSTS)
@_settings(100)
@given(rng=st.randoms(use_true_random=False))
def test_extra_cost_factored_equals_oracle(weight: str, rng: random.Random):
    problem = _with_extra_cost(rng, weight)
    _check(problem, solve_factored(problem, time_limit=30.0, workers=2))


@_settings(60)
@given(st.randoms(use_true_random=False))
def test_placed_steps_are_the_robot_states_placed_fluents(rng: random.Random):
    # The per-action form equals the authors' Σ_t Σ_{f ∈ ξ} y_{f,t} (y_{f,0} = 0 for f ∈ ξ)
    # on every optimal plan: (9) keeps a placed fluent placed to T.
    problem = _with_extra_cost(rng, 'placed_cost')
    result = solve_stategraph(problem, workers=1)
    if not result.solved:
        return
    plan = indices(problem, result.steps)
    y = problem.task.init & ~problem.xi_mask
    held = 0
    for k in plan:
        if k is not None:
            op = problem.operators[k]
            y = (y & ~op.del_mask) | op.add_mask
        held += bin(y & problem.xi_mask).count('1')
    assert problem.objective(plan)['placed'] == held
