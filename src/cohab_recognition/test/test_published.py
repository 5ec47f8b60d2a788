"""What recognition publishes of its predictions: heaviest first, capped, weight 0 left out."""

import pytest
from cohab_core.plan import Step
from cohab_core.task import Fact, Literal, Operator
from cohab_recognition.prediction import GoalPrediction, WeightedPlan, published


def op(label: str) -> Operator:
    schema, *args = label.split()
    return Operator.make(schema, args, 1, (), (), (), ())


MOVES = tuple(op(f'move commander hall{i} hall{i + 1}') for i in range(1, 5))
TRIAGE = (Literal(Fact('conducted_triage', ('commander', 'room1')), True),)
MEDKIT = (Literal(Fact('has_medkit', ('commander',)), False),
          Literal(Fact('at', ('commander', 'hall4')), True))


def predictions() -> tuple[GoalPrediction, ...]:
    return (GoalPrediction(TRIAGE, 0.6, (WeightedPlan(MOVES[:2], 0, 0.3),
                                         WeightedPlan(MOVES[1:3], 0, 0.3))),
            GoalPrediction(MEDKIT, 0.4, (WeightedPlan(MOVES, 0, 0.4),
                                         WeightedPlan(MOVES[:1], 0, 0.0))))


def test_heaviest_first_weight_zero_left_out() -> None:
    plans = published('commander', 5, predictions(), max_plans=10, max_steps=10)
    assert [(p.goal, p.posterior, p.weight, p.length, p.origin_step) for p in plans] == [
        (MEDKIT, 0.4, 0.4, 4, 5), (TRIAGE, 0.6, 0.3, 2, 5), (TRIAGE, 0.6, 0.3, 2, 5)]
    assert plans[1].steps == (Step(1, 'move', ('commander', 'hall1', 'hall2')),
                              Step(2, 'move', ('commander', 'hall2', 'hall3')))
    assert plans[2].steps[0] == Step(1, 'move', ('commander', 'hall2', 'hall3'))
    assert {p.agent for p in plans} == {'commander'}


def test_at_most_max_plans_of_max_steps_each() -> None:
    plans = published('commander', 0, predictions(), max_plans=2, max_steps=3)
    assert [p.weight for p in plans] == [0.4, 0.3]
    assert [(len(p.steps), p.length) for p in plans] == [(3, 4), (2, 2)]
    assert [s.index for s in plans[0].steps] == [1, 2, 3]
    assert published('commander', 0, (), max_plans=2, max_steps=3) == ()
    with pytest.raises(ValueError):
        published('commander', 0, (), max_plans=-1, max_steps=3)
