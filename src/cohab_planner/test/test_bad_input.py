"""Bad input: clear errors at the boundary, or an INFEASIBLE result with a reason."""

from __future__ import annotations

from dataclasses import replace

import pytest
from cohab_core.errors import PlanningError, ProfileError
from cohab_core.profile import ProfileKind, ProfileSet, ResourceProfile, make_set
from cohab_planner.factored import solve_factored
from cohab_planner.problem import MAX_HORIZON, PlanningProblem, Weights, preset
from cohab_planner.profiles_io import loads, read_profiles
from cohab_planner.solve import solve

from .conftest import DATA, paper


def test_profiles_of_different_lengths():
    a = ResourceProfile('mk1', ProfileKind.USAGE, (0.0,) * 14)
    b = ResourceProfile('mk2', ProfileKind.USAGE, (0.0,) * 13)
    with pytest.raises(ProfileError, match='different lengths'):
        ProfileSet(0, (a, b))


def test_nan_profile_value():
    with pytest.raises(ProfileError, match='nan'):
        ResourceProfile('mk1', ProfileKind.USAGE, (0.0, float('nan')))
    with pytest.raises(PlanningError, match=r'profiles\[0\].*nan'):
        loads('profiles: [{resource: mk1, kind: usage, values: [0, .nan]}]', 'p.yaml')


def test_profile_for_an_undeclared_resource(usar):
    extra = ResourceProfile('mk9', ProfileKind.USAGE, (0.0,) * 14, None, 'commander')
    profiles = make_set(0, [*read_profiles(DATA).profiles, extra])
    with pytest.raises(PlanningError, match="'mk9', which is not a declared resource"):
        paper(usar, profiles=profiles)


@pytest.mark.parametrize('horizon', [0, -3, 2.5])
def test_horizon_below_one(usar, horizon):
    scenario, task = usar
    with pytest.raises(PlanningError, match='horizon'):
        PlanningProblem(task, horizon, read_profiles(DATA), scenario.resources, 'robot')


def test_horizon_above_the_limit_is_refused_before_any_model(usar):
    # refused before a model is built: 4294967295 is what a uint32 plan_request can carry
    scenario, task = usar
    for horizon in (MAX_HORIZON + 1, 1_000_000, 4_294_967_295):
        with pytest.raises(PlanningError, match='above the limit'):
            PlanningProblem(task, horizon, read_profiles(DATA), scenario.resources, 'robot')


def test_bad_weights():
    with pytest.raises(PlanningError, match='k2'):
        Weights(k2=float('nan'))
    # beyond the bound, coefficients overflow the state graph's int64 costs
    for name, value in (('k2', 1e13), ('k1', float('inf')), ('k3', -1.0), ('k4', True)):
        with pytest.raises(PlanningError, match=rf'weight {name} = .* must be a number in'):
            Weights(**{name: value})
    with pytest.raises(PlanningError, match='unknown behaviour'):
        preset('cowardice')


@pytest.mark.parametrize('encoding', ['factored', 'auto'])
@pytest.mark.parametrize('horizon', [1, 5, 7])
def test_unreachable_goal_is_infeasible(usar, horizon, encoding):
    # The nearest plan (mk1 from room2, triage in hall3, drop) needs 8 steps.
    result = solve(paper(usar, horizon=horizon), encoding=encoding)
    assert result.status == 'INFEASIBLE'
    assert not result.solved and result.steps == ()
    assert f'T = {horizon}' in result.reason


def test_unreachable_with_the_full_model(usar):
    result = solve_factored(paper(usar, horizon=7), reduce_model=False)
    assert result.status == 'INFEASIBLE'
    assert 'goal unreachable within T = 7' in result.reason


def test_negotiation_infeasible_when_nothing_can_be_restored(usar):
    # Without mk1 in room2 (G^f = 0) and T = 12 only mk2 is left, which (5a) must return
    # to room3: 14 steps.
    profiles = make_set(0, [p if p.fluent is None or 'room2' not in str(p.fluent)
                            else replace(p, values=(0.0,) * 14)
                            for p in read_profiles(DATA).profiles])
    result = solve(paper(usar, 'negotiation', profiles=profiles), encoding='factored')
    assert result.status == 'INFEASIBLE'
    assert '(5a)' in result.reason


def test_solver_options_are_checked(usar):
    problem = paper(usar)
    with pytest.raises(PlanningError, match='encoding'):
        solve(problem, encoding='magic')
    with pytest.raises(PlanningError, match='time limit'):
        solve(problem, time_limit=0)
    with pytest.raises(PlanningError, match='workers'):
        solve(problem, workers=0)
    for limit in (float('inf'), float('nan'), 1e9):
        with pytest.raises(PlanningError, match='time limit'):
            solve(problem, time_limit=limit)
    with pytest.raises(PlanningError, match='workers'):
        solve(problem, workers=100_000)


@pytest.mark.parametrize('text, message', [
    ('[1, 2', 'invalid YAML'),
    ('profiles: 3', 'list "profiles"'),
    ('profiles: [{resource: mk1, kind: weird, values: [0]}]', 'kind must be'),
    ('profiles: [{resource: mk1, kind: usage, values: [0, "a"]}]', 'list of numbers'),
    ('profiles: [{resource: mk1, kind: usage, values: [2]}]', 'not in'),
    ('profiles: [{resource: mk1, kind: fluent, fluent: "at mk1", values: [1]}]', 'ground atom'),
    ('profiles: [{resource: mk1, kind: usage, colour: red, values: [1]}]', 'unknown keys'),
    ('origin_step: x\nprofiles: []', 'origin_step'),
    # a string is not a boolean: "false" must not be read as true
    ('profiles: [{resource: mk1, kind: usage, zero_conflict: "false", values: [1]}]',
     'zero_conflict must be true or false'),
    ('profiles: [{resource: mk1, kind: usage, priority: high, values: [1]}]', 'priority must be'),
])
def test_profiles_yaml_errors(text, message):
    with pytest.raises(PlanningError, match=message):
        loads(text, 'p.yaml')


def test_auto_falls_back_to_the_factored_model_when_the_state_graph_outgrows_its_bound(usar):
    # negotiation at T = 40: the state graph passes the estimate, then its tracked lock and
    # demand bits exceed MAX_STATES; 'auto' then solves the factored model instead
    scenario, task = usar
    weights, _ = preset('negotiation')
    problem = PlanningProblem(task, 40, read_profiles(DATA), scenario.resources, 'robot',
                              weights, 'negotiation')
    # the limit only bounds a run that went wrong: this is about which model, not how fast
    result = solve(problem, encoding='auto', time_limit=300.0)
    assert result.solved and result.encoding == 'factored', (result.status, result.reason)
