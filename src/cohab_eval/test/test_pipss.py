"""The authors' posterior (``--posterior pipss``): its rules checked on the paper's world.

Every expected value is computed here from independent searches (``astar``), not written in.
"""

from __future__ import annotations

import math

import pytest
from cohab_core.errors import EvaluationError
from cohab_core.human import Hypothesis, Observation
from cohab_core.search import ObservationMode, astar
from cohab_core.task import Fact, GroundTask, Literal
from cohab_eval.instances import load_world
from cohab_eval.pipss import (
    BETA,
    MAX_TIES,
    pipss_posterior,
    pipss_predictions,
    resume_states,
    sigmoid,
)
from cohab_recognition.benchmark import triage_goals
from cohab_recognition.recognizer import Recognizer


@pytest.fixture(scope='module')
def task() -> GroundTask:
    return load_world(2).task


def goals(*places: str) -> list[Hypothesis]:
    by_place = {g[0].fact.args[1]: g for g in triage_goals('human')}
    return [Hypothesis(by_place[p], 1.0 / len(places)) for p in places]


def ops(task: GroundTask, *labels: str) -> list:
    out = []
    for label in labels:
        schema, *args = label.strip('()').split()
        op = task.operator(schema, tuple(args))
        assert op is not None, label
        out.append(op)
    return out


TO_ROOM6 = ('(move human room7 room6)',)
TO_ROOM4 = ('(move human room7 hall5)', '(move_reverse human hall5 hall4)',
            '(move_reverse human hall4 room4)')
TO_MK1 = ('(move human room7 room6)', '(move human room6 hall1)', '(move human hall1 hall2)',
          '(move_reverse human hall2 room2)', '(pick_up_medkit human mk1 room2)')


def test_the_likelihood_is_what_theta_costs_the_goal(task: GroundTask) -> None:
    theta = ops(task, *TO_ROOM6)
    psi = goals('room3', 'room6')
    out = pipss_posterior(task, psi, theta)
    likes = []
    for h, g in zip(psi, out, strict=True):
        alone = astar(task, h.goal).cost
        embedded = astar(task, h.goal, theta, ObservationMode.EMBED).cost
        assert (g.cost, g.cost_with) == (alone, embedded)  # one move: nothing to resume
        likes.append(sigmoid(BETA * min(0.0, alone - embedded)))
    assert [g.posterior for g in out] == pytest.approx([x / sum(likes) for x in likes])
    # room6's optimal plan starts with θ: Δ = 0, likelihood 1/2, where the exact
    # posterior rewards it for θ being necessary (C(G−θ) > C(G+θ)): higher than ours
    assert out[1].delta == 0.0 and math.isclose(sigmoid(out[1].delta), 0.5)
    exact = Recognizer(task, psi, beta=1.0, method='exact')
    exact.reset([Observation('human', op.schema, op.args, k)
                 for k, op in enumerate(theta, start=1)])
    assert exact.posterior()[1].posterior > out[1].posterior


def test_resume_states_go_back_to_each_observed_place(task: GroundTask) -> None:
    theta = ops(task, *TO_MK1)
    states = resume_states(task, theta)
    assert len(states) == 3  # room6, hall1, hall2; room2 is where θ ends, room7 its start

    def where(state: int) -> set[str]:
        return {f.args[1] for f in task.facts_of(state)
                if f.predicate == 'at' and f.args[0] == 'human'}

    assert [where(s) for s in states] == [{'room6'}, {'hall1'}, {'hall2'}]
    held = Fact('has', ('human', 'mk1'))
    assert all(held in task.facts_of(s) for s in states)  # the pick-up after them stays
    assert all(Fact('at', ('mk1', 'room2')) not in task.facts_of(s) for s in states)
    assert resume_states(task, ops(task, *TO_ROOM6)) == []


def test_a_detour_is_costed_from_the_best_observed_place(task: GroundTask) -> None:
    theta = ops(task, *TO_ROOM4)
    psi = goals('hall2', 'hall4')
    out = pipss_posterior(task, psi, theta)
    spent = sum(op.cost for op in theta)
    for h, g in zip(psi, out, strict=True):
        embedded = astar(task, h.goal, theta, ObservationMode.EMBED).cost
        resumed = min(astar(task, h.goal, init=s).cost for s in resume_states(task, theta))
        assert g.cost_with == min(embedded, spent + resumed)
    # hall2 turns back through hall4 (where θ was one step before): one step cheaper
    assert out[0].cost_with == astar(task, psi[0].goal, theta, ObservationMode.EMBED).cost - 1


def test_a_goal_whose_resumed_cost_is_below_its_own_cost_is_not_rewarded(task: GroundTask):
    theta = ops(task, *TO_MK1)
    psi = goals('room6', 'room7')
    out = pipss_posterior(task, psi, theta)
    assert all(g.cost_with < g.cost for g in out)  # resumed at room6 with mk1 in hand
    assert [g.delta for g in out] == [0.0, 0.0]
    assert [g.posterior for g in out] == pytest.approx([0.5, 0.5])


def test_the_plan_is_the_smallest_optimal_plan_embedding_theta(task: GroundTask) -> None:
    theta = ops(task, *TO_ROOM4)
    psi = goals('hall2', 'room3')
    out = pipss_posterior(task, psi, theta)
    for h, g in zip(psi, out, strict=True):
        found = astar(task, h.goal, theta, ObservationMode.EMBED, max_plans=MAX_TIES)
        assert len(g.plan) == found.cost
        assert [op.label for op in g.plan] == min([op.label for op in p] for p in found.plans)
    predictions = pipss_predictions(task, out)
    assert [p.plans[0].actions for p in predictions] == [g.plan for g in out]
    assert all(p.plans[0].start == task.init for p in predictions)
    assert math.fsum(p.plans[0].weight for p in predictions) == pytest.approx(1.0)


def test_an_unreachable_goal_gets_nothing_and_no_goal_is_an_error(task: GroundTask) -> None:
    nowhere = (Literal(Fact('conducted_triage', ('human', 'room3'))),
               Literal(Fact('has', ('human', 'mk1'))), Literal(Fact('has', ('human', 'mk2'))),
               Literal(Fact('has_medkit', ('human',)), False))
    psi = [*goals('room6'), Hypothesis(nowhere, 0.5)]
    out = pipss_posterior(task, psi, ops(task, *TO_ROOM6))
    assert out[1].posterior == 0.0 and out[0].posterior == 1.0
    assert pipss_predictions(task, out)[1].plans == ()
    with pytest.raises(EvaluationError, match='no goal of Ψ'):
        pipss_posterior(task, [Hypothesis(nowhere, 1.0)], ops(task, *TO_ROOM6))
