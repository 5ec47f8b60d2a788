"""Integer scaling of the objective (CP-SAT needs integer coefficients).

Every real coefficient c becomes round(SCALE · c) per term, so a plan's scaled objective
is within N / 2 of SCALE times its real objective, N its number of non-zero terms
(N <= T (1 + max demands per action + 2 |Λ|), see ``cohab_planner.factored``). The scaled
optimum is therefore a real optimum whenever the real gap to the second-best plan exceeds
N / SCALE. These tests check it on the paper's examples against a 100 times finer scale,
and with profile values that are not multiples of 1 / SCALE.
"""

from __future__ import annotations

from dataclasses import replace

import pytest
from cohab_core.profile import make_set
from cohab_planner.factored import build, solve_factored
from cohab_planner.problem import SCALE
from cohab_planner.profiles_io import read_profiles
from ortools.sat.python import cp_model

from .conftest import DATA, paper

BEHAVIOURS = ['compromise', 'opportunism', 'negotiation']


def noisy_profiles():
    """Return the fixture with 1 -> 0.987654321, 0 -> 0.000123457 (off the grid)."""
    return make_set(0, [replace(p, values=tuple(0.987654321 if v else 0.000123457
                                                for v in p.values))
                        for p in read_profiles(DATA).profiles])


@pytest.mark.parametrize('noisy', [False, True])
@pytest.mark.parametrize('behaviour', BEHAVIOURS)
def test_finer_scale_gives_the_same_plan(usar, behaviour, noisy):
    problem = paper(usar, behaviour, profiles=noisy_profiles() if noisy else None)
    coarse = solve_factored(problem)
    fine = solve_factored(problem, scale=SCALE * 100)
    assert coarse.status == fine.status == 'OPTIMAL'
    assert coarse.listing() == fine.listing()
    assert coarse.objective == pytest.approx(fine.objective)


@pytest.mark.parametrize('behaviour', BEHAVIOURS)
def test_rounding_error_within_the_bound(usar, behaviour):
    problem = paper(usar, behaviour, profiles=noisy_profiles())
    fm = build(problem)
    solver = cp_model.CpSolver()
    solver.solve(fm.model)
    active = [(v, c) for v, c in fm.primary if solver.value(v)]
    plan = [None] * problem.horizon
    for (k, t), x in fm.x.items():
        if solver.value(x):
            plan[t - 1] = k
    scaled = sum(c for _, c in active)
    real = problem.objective(plan)['objective']
    assert abs(scaled - SCALE * real) <= len(active) / 2
