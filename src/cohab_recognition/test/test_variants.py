"""An action name defined several times: an observation of it is explained by any variant.

The instance is a small errands domain in the style of the public bui-campus and kitchen
domains: coffee can be had in the cafe or in the library (two definitions of
``activity-coffee``). Observed: the walk to the library and a coffee, which only the library
variant explains there. Costs by hand: studying after a coffee costs 3 with θ (walk, coffee
in the library, study) and 4 without (cafe first); banking after a coffee costs 4 either way.
"""

from __future__ import annotations

import math

import pytest
from cohab_core.human import Hypothesis, Observation
from cohab_core.search import ObservationMode
from cohab_core.task import Fact, Literal
from cohab_recognition.benchmark import load_instance, write_instance
from cohab_recognition.compile import embeds, observation_operators
from cohab_recognition.costs import ExactCosts
from cohab_recognition.fast import FastCosts
from cohab_recognition.pipeline import RecognitionPipeline, RecognitionSettings
from cohab_recognition.recognizer import Recognizer

from cohab_recognition import fd

DOMAIN = """(define (domain errands)
  (:requirements :strips :typing)
  (:types place)
  (:constants home bank cafe library - place)
  (:predicates (at ?p - place) (coffee) (studied) (banking))
  (:action move
    :parameters (?from ?to - place)
    :precondition (at ?from)
    :effect (and (at ?to) (not (at ?from))))
  (:action activity-coffee
    :parameters ()
    :precondition (at cafe)
    :effect (coffee))
  (:action activity-study
    :parameters ()
    :precondition (and (at library) (coffee))
    :effect (studied))
  (:action activity-banking
    :parameters ()
    :precondition (at bank)
    :effect (banking))
  (:action activity-coffee
    :parameters ()
    :precondition (at library)
    :effect (coffee)))
"""

TEMPLATE = """(define (problem day)
  (:domain errands)
  (:init (at home))
  (:goal (and <HYPOTHESIS>)))
"""

STUDY = (Literal(Fact('coffee')), Literal(Fact('studied')))
BANK = (Literal(Fact('coffee')), Literal(Fact('banking')))
THETA = ('(move home library)', '(activity-coffee)')
PLANNERS = ['internal', pytest.param('fd', marks=pytest.mark.skipif(
    not fd.available(), reason='no Fast Downward binary'))]


@pytest.fixture
def errands(tmp_path):
    """The instance, loaded (its domain warns once about activity-coffee)."""
    folder = write_instance(tmp_path / 'errands', DOMAIN, TEMPLATE, [STUDY, BANK], THETA, STUDY)
    return load_instance(folder)


def test_the_observation_names_both_variants(errands):
    warnings = errands.domain.warnings
    assert len(warnings) == 1 and warnings[0].line == 22
    assert "'activity-coffee' defined 2 times" in warnings[0].message
    observed = observation_operators(errands.task, errands.observations)
    assert [len(ops) for ops in observed] == [1, 2]


@pytest.mark.parametrize('planner', PLANNERS)
def test_compiled_problems_take_any_variant(errands, planner):
    """C(G+θ), C(G−θ) by hand, on both backends; the plans embed θ through the variant."""
    oracle = ExactCosts(errands.task, planner=planner)
    observed = observation_operators(errands.task, errands.observations)
    study, bank = oracle.costs_many([STUDY, BANK], observed)
    assert (study.plus, study.minus) == (3, 4)
    assert (bank.plus, bank.minus) == (4, 4)
    plan = oracle.optimal(STUDY).plans[0]
    assert embeds(plan, observed)
    assert plan[1].variant == 1  # the library's coffee


def test_posterior_prefers_the_goal_theta_serves(errands):
    rec = Recognizer(errands.task, errands.hypotheses)
    rec.reset(errands.observations)
    study, bank = rec.posterior()
    assert study.posterior == pytest.approx(1 / (1 + math.exp(-1)) / (
        1 / (1 + math.exp(-1)) + 0.5))
    assert bank.posterior < study.posterior


def test_fast_method_follows_the_applicable_variant(errands):
    """s_θ is in the library with a coffee: studying is one action away."""
    observed = observation_operators(errands.task, errands.observations)
    study = FastCosts(errands.task).costs(STUDY, observed)
    assert study.plus == 2 + 1  # θ's two actions, then the study


def test_prediction_starts_where_the_variant_left_him(errands):
    settings = RecognitionSettings(planner='internal')
    out = RecognitionPipeline(errands.task, errands.resources, errands.agent, settings).run(
        errands.hypotheses, errands.observations)
    plans = {p.name: [pl.labels for pl in p.plans] for p in out.predictions}
    assert plans['(coffee) & (studied)'] == [('(activity-study)',)]
    assert plans['(coffee) & (banking)'] == [('(move library bank)', '(activity-banking)')]


def test_avoiding_theta_means_avoiding_every_variant(errands):
    """G−θ: no plan may take the coffee in the library after walking there."""
    observed = observation_operators(errands.task, errands.observations)
    found = ExactCosts(errands.task, planner='internal')._search(
        STUDY, observed, ObservationMode.AVOID)
    assert found.cost == 4 and not embeds(found.plans[0], observed)
    hyps = [Hypothesis(STUDY, 1.0)]
    rec = Recognizer(errands.task, hyps, method='fast')
    rec.reset([Observation('day', 'activity-coffee', ())])
    assert rec.posterior()[0].posterior == 1.0


def test_worker_processes_keep_the_variants_apart(errands):
    """Plans and θ travel to the workers as operator numbers, not as (ambiguous) labels."""
    oracle = ExactCosts(errands.task, planner='internal', jobs=2)
    try:
        observed = observation_operators(errands.task, errands.observations)
        study, bank = oracle.costs_many([STUDY, BANK], observed)
        assert (study.plus, study.minus, bank.plus, bank.minus) == (3, 4, 4, 4)
        assert oracle.optimal(STUDY).plans[0][1].variant == 1
    finally:
        oracle.close()
