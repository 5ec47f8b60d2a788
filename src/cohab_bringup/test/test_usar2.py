"""The two-human scenario usar2 through the core modules (no ROS): beliefs, profiles, planner.

Section 2.3, notes on usefulness: with several humans the planner's G^λ(t) is the mean of
the humans' profiles weighted by their normalised priorities
(``cohab_core.profile.priority_mean``, which ``PlanningProblem`` applies).
"""

from __future__ import annotations

from dataclasses import replace

import pytest
from cohab_belief.belief import load_beliefs
from cohab_core.human import Hypothesis
from cohab_core.pddl import load_task
from cohab_core.profile import ProfileKind, ProfileSet, make_set
from cohab_core.scenario import load_scenario, resolve
from cohab_planner.problem import PlanningProblem, preset
from cohab_planner.solve import solve
from cohab_recognition.pipeline import RecognitionSettings, scenario_pipelines
from cohab_recognition.profiles import merge

SCENARIOS = resolve('usar').parent.parent
USAR2 = SCENARIOS / 'usar2'
PRIORITY = {'commander': 1.0, 'medic': 0.5}


@pytest.fixture(scope='module')
def scenario():
    return load_scenario(USAR2)


def predicted(scenario, believed_goal_only: bool) -> ProfileSet:
    """Both humans' profiles from "now": their believed goal's plans, or over all of Ψ."""
    beliefs = load_beliefs(scenario)
    pipelines = scenario_pipelines(scenario, RecognitionSettings.of_scenario(scenario), beliefs)
    outputs = []
    for agent, pipeline in pipelines.items():
        belief = beliefs[agent]
        goals = [Hypothesis(belief.task.goal, 1.0)] if believed_goal_only else belief.hypotheses
        outputs.append(pipeline.run(goals, []).profiles)
    return merge(outputs)


def usage(profiles: ProfileSet, agent: str, resource: str) -> tuple[float, ...]:
    """One human's usage profile of a resource."""
    return next(p.values for p in profiles.profiles if p.kind is ProfileKind.USAGE
                and p.source_agent == agent and p.resource == resource)


def problem_for(scenario, profiles: ProfileSet) -> PlanningProblem:
    """The robot's compromise problem at the preset horizon, without its chance constraint."""
    task = load_task(scenario.robot.domain, scenario.robot.problem)
    weights, horizon = preset('compromise', usage_limit=0.0)
    return PlanningProblem(task, horizon, profiles, scenario.resources,
                           scenario.robot.agent, weights, 'compromise')


def held_steps(problem: PlanningProblem, plan: list[int | None], resource: str) -> list[int]:
    """Steps t = 1..T at which the robot holds the resource, by (10) (g_{λ,t} = 1)."""
    held, steps = bool(problem.task.init >> problem.usage_atom[resource] & 1), []
    for t, k in enumerate(plan, start=1):
        if k in problem.lock[resource]:
            held = True
        elif k in problem.free[resource]:
            held = False
        if held:
            steps.append(t)
    return steps


def with_priorities(profiles: ProfileSet, priority: dict[str, float]) -> ProfileSet:
    """The same profiles with other priorities per source agent."""
    return make_set(profiles.origin_step, [replace(p, priority=priority[p.source_agent])
                                           for p in profiles.profiles])


def test_usar2_is_usar_with_a_medic(scenario) -> None:
    usar = load_scenario(SCENARIOS / 'usar')
    assert [(h.agent, h.priority, h.zero_conflict) for h in scenario.humans] == [
        ('commander', 1.0, False), ('medic', 0.5, False)]
    assert scenario.human('commander').domain == usar.human('commander').domain
    assert scenario.human('commander').problem == usar.human('commander').problem
    assert scenario.robot.problem == usar.robot.problem
    assert scenario.resources == usar.resources
    beliefs = load_beliefs(scenario)
    assert set(beliefs) == set(PRIORITY)
    for agent, belief in beliefs.items():
        assert len(belief.hypotheses) == 13  # triage anywhere, ending without a medkit
        assert all(f'(conducted_triage {agent} ' in h.name for h in belief.hypotheses)
    assert '(at medic room7)' in {str(f) for f in beliefs['medic'].believed_facts()}


def test_both_humans_predicted_plans_use_medkits(scenario) -> None:
    believed = predicted(scenario, believed_goal_only=True)
    # The commander holds mk1 during steps 7-12 (as in usar), the medic mk2 during 5-8.
    assert [t for t, v in enumerate(usage(believed, 'commander', 'mk1')) if v] == list(
        range(7, 13))
    assert not any(usage(believed, 'commander', 'mk2'))
    assert [t for t, v in enumerate(usage(believed, 'medic', 'mk2')) if v] == list(range(5, 9))
    assert not any(usage(believed, 'medic', 'mk1'))
    # Over all of Ψ (what the recognition node predicts before any observation) too.
    everything = predicted(scenario, believed_goal_only=False)
    for agent in PRIORITY:
        assert max(max(usage(everything, agent, mk)) for mk in ('mk1', 'mk2')) > 0.0
    assert {(p.source_agent, p.priority) for p in everything.profiles} == set(PRIORITY.items())


def test_planner_weighs_the_humans_by_normalised_priority(scenario) -> None:
    profiles = predicted(scenario, believed_goal_only=True)
    problem = problem_for(scenario, profiles)
    total = sum(PRIORITY.values())
    for mk in ('mk1', 'mk2'):
        expected = [sum(PRIORITY[a] * usage(profiles, a, mk)[t] for a in PRIORITY) / total
                    for t in range(problem.horizon + 1)]
        assert problem.usage[mk] == pytest.approx(expected)
    assert problem.usage['mk1'][7] == pytest.approx(2 / 3)  # the commander alone: w = 1 / 1.5
    assert problem.usage['mk2'][5] == pytest.approx(1 / 3)  # the medic alone: w = 0.5 / 1.5
    # Only the ratio of the priorities matters.
    halved = problem_for(scenario, with_priorities(profiles, {'commander': 0.5, 'medic': 0.25}))
    for mk, values in problem.usage.items():
        assert halved.usage[mk] == pytest.approx(values)


def test_the_objective_charges_conflicts_by_priority(scenario) -> None:
    # mk2 leaves room3 with the medic at step 5, too early for the robot: it takes mk1 from
    # room2 at step 4 and holds it while the commander (priority 1.0 of 1.5) wants it.
    profiles = predicted(scenario, believed_goal_only=True)
    problem = problem_for(scenario, profiles)
    result = solve(problem)
    assert result.status == 'OPTIMAL', result.reason
    assert 'PICK_UP_MEDKIT_ROBOT_MK1_ROOM2' in ' '.join(result.listing())
    plan = [None if op is None else problem.operators.index(op) for op in result.steps]
    commander = usage(profiles, 'commander', 'mk1')
    overlap = sum(commander[t] for t in held_steps(problem, plan, 'mk1'))
    assert overlap > 0 and not held_steps(problem, plan, 'mk2')
    terms = problem.objective(plan)
    assert terms['conflict'] == pytest.approx(overlap * 2 / 3)
    assert result.terms['conflict'] == pytest.approx(terms['conflict'])
    # Swapping the priorities halves the commander's weight in the same plan's conflict.
    swapped = problem_for(scenario, with_priorities(profiles, {'commander': 0.5,
                                                               'medic': 1.0}))
    assert swapped.objective(plan)['conflict'] == pytest.approx(overlap / 3)
    # A medic of priority 0 leaves the commander's profile at full weight.
    alone = problem_for(scenario, with_priorities(profiles, {'commander': 1.0, 'medic': 0.0}))
    assert alone.objective(plan)['conflict'] == pytest.approx(overlap)
