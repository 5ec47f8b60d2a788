"""RecognitionPipeline: output shape, incremental runs, restarts."""

from __future__ import annotations

import dataclasses
import math

import pytest
from cohab_belief.belief import load_beliefs
from cohab_core.errors import RecognitionError
from cohab_core.human import Hypothesis, Observation
from cohab_core.scenario import load_scenario
from cohab_core.search import astar
from cohab_recognition.benchmark import triage_goals
from cohab_recognition.pipeline import (
    RecognitionPipeline,
    RecognitionSettings,
    scenario_pipelines,
)


def observations(task, goal, k):
    """The first k actions of an optimal plan for goal, as observations."""
    return [Observation('commander', op.schema, op.args, i + 1)
            for i, op in enumerate(astar(task, goal).plans[0][:k])]


def summary(out):
    """Comparable content of an output."""
    return ([(g.name, round(g.posterior, 12), g.cost_plus, g.cost_minus) for g in out.posterior],
            [(p.name, [(pl.labels, round(pl.weight, 12)) for pl in p.plans])
             for p in out.predictions],
            out.profiles)


def test_output_fields(gr_task, res):
    """Posterior sums to 1, predictions per goal, profiles at the origin, metadata."""
    goals = triage_goals()
    hyps = [Hypothesis(g, 1 / len(goals)) for g in goals]
    pipe = RecognitionPipeline(gr_task, res, 'commander', RecognitionSettings(beta=2.0))
    out = pipe.run(hyps, observations(gr_task, goals[0], 3))
    assert math.fsum(g.posterior for g in out.posterior) == pytest.approx(1.0)
    assert len(out.predictions) == len(goals) and out.observation_count == 3
    assert out.profiles.origin_step == 3 and out.method == 'exact' and out.beta == 2.0
    assert out.seconds > 0
    assert math.fsum(pl.weight for p in out.predictions for pl in p.plans) == pytest.approx(1.0)
    assert out.ranked()[0].posterior == max(g.posterior for g in out.posterior)


def test_incremental_equals_fresh_and_restart_is_correct(gr_task, res):
    """One call per observation equals one fresh call; a non-extending list restarts.

    After feeding 1..5 observations one call at a time the output equals a fresh
    pipeline's on all 5; then a different list equals a fresh call on it.
    """
    goals = triage_goals()
    hyps = [Hypothesis(g, 1 / len(goals)) for g in goals]
    theta = observations(gr_task, goals[2], 5)
    pipe = RecognitionPipeline(gr_task, res, 'commander')
    for k in range(6):
        out = pipe.run(hyps, theta[:k])
    assert summary(out) == summary(RecognitionPipeline(gr_task, res, 'commander')
                                   .run(hyps, theta))
    other = observations(gr_task, goals[0], 2)
    again = pipe.run(hyps, other)
    assert summary(again) == summary(RecognitionPipeline(gr_task, res, 'commander')
                                     .run(hyps, other))
    assert summary(again) != summary(out)


def test_fast_method_runs_the_same_pipeline(gr_task, res):
    """method='fast' gives a distribution, predictions and profiles too."""
    goals = triage_goals()
    hyps = [Hypothesis(g, 1 / len(goals)) for g in goals]
    out = RecognitionPipeline(gr_task, res, 'commander', RecognitionSettings(method='fast')).run(
        hyps, observations(gr_task, goals[1], 4))
    assert out.method == 'fast' and out.profiles.profiles
    assert math.fsum(g.posterior for g in out.posterior) == pytest.approx(1.0)


def test_bad_settings_and_inputs(gr_task, res):
    """Unknown method or likelihood, bad β, plans or priority, empty Ψ, another's observation."""
    with pytest.raises(RecognitionError, match='unknown recognition method'):
        RecognitionSettings(method='slow')
    with pytest.raises(RecognitionError, match='unknown plan likelihood'):
        RecognitionSettings(likelihood='paper')
    with pytest.raises(RecognitionError, match='beta must be'):
        RecognitionSettings(beta=-1.0)
    with pytest.raises(RecognitionError, match='max_plans_per_goal must be >= 1'):
        RecognitionSettings(max_plans_per_goal=0)
    with pytest.raises(RecognitionError, match=r'priority must be in \[0, 1\]'):
        RecognitionPipeline(gr_task, res, 'commander', priority=1.5)
    pipe = RecognitionPipeline(gr_task, res, 'commander')
    with pytest.raises(RecognitionError, match='empty hypothesis goal set'):
        pipe.run([], [])
    with pytest.raises(RecognitionError, match="is of 'robot'"):
        pipe.run([Hypothesis(triage_goals()[0], 1.0)],
                 [Observation('robot', 'move', ('robot', 'room1', 'hall1'))])


def test_scenario_pipelines(usar_dir):
    """One pipeline per human, settings from the scenario's parameters and overrides."""
    scenario = load_scenario(usar_dir)
    settings = RecognitionSettings.of_scenario(scenario, beta=3.0)
    assert settings == RecognitionSettings(method='exact', beta=3.0)
    beliefs = load_beliefs(scenario)
    pipes = scenario_pipelines(scenario, settings, beliefs)
    pipe = pipes['commander']
    assert list(pipes) == ['commander'] and pipe.settings is settings
    assert pipe.task is beliefs['commander'].task
    out = pipe.run(beliefs['commander'].hypotheses,
                   [Observation.parse('commander', '(move commander room8 room5)')])
    assert out.observation_count == 1 and out.beta == 3.0


def test_scenario_settings_and_priorities_reach_the_profiles(usar_dir):
    """max_plans_per_goal and likelihood from ``parameters``; priority from the human's entry."""
    scenario = load_scenario(usar_dir)
    spec = dataclasses.replace(scenario.humans[0], priority=0.4, zero_conflict=True)
    scenario = dataclasses.replace(
        scenario, humans=(spec,),
        parameters={**scenario.parameters, 'max_plans_per_goal': 2, 'likelihood': 'goal'})
    settings = RecognitionSettings.of_scenario(scenario)
    assert (settings.max_plans_per_goal, settings.likelihood) == (2, 'goal')
    pipe = scenario_pipelines(scenario, settings)['commander']
    out = pipe.run(load_beliefs(scenario)['commander'].hypotheses, [])
    assert out.profiles.profiles
    assert all(p.source_agent == 'commander' and p.priority == 0.4 and p.zero_conflict
               for p in out.profiles.profiles)
    assert all(len(p.plans) <= 2 for p in out.predictions)
