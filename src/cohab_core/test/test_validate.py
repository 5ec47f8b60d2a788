"""The VAL-style plan validator."""

from __future__ import annotations

import pytest
from cohab_core.errors import BeliefModelError
from cohab_core.pddl import load_task
from cohab_core.validate import validate_plan
from cohab_testing.fixtures import USAR

# The commander's optimal plan for his believed goal (section 3.1: mk1 held during 7-12).
COMMANDER_PLAN = [
    '(move commander room8 room5)', '(move commander room5 hall5)',
    '(move_reverse commander hall5 hall4)', '(move_reverse commander hall4 hall3)',
    '(move_reverse commander hall3 hall2)', '(move_reverse commander hall2 room2)',
    '(pick_up_medkit commander mk1 room2)', '(move commander room2 hall2)',
    '(move_reverse commander hall2 hall1)', '(move_reverse commander hall1 room1)',
    '(conduct_triage commander room1)', '(drop_off commander mk1 room1)',
]


@pytest.fixture(scope='module')
def task():
    return load_task(USAR / 'domain.pddl', USAR / 'commander.pddl')


def test_valid_plan(task):
    result = validate_plan(task, COMMANDER_PLAN)
    assert result.valid, result.message
    assert '(at mk1 room1)' in {str(f) for f in task.facts_of(result.final_state)}


def test_noops_are_allowed(task):
    assert validate_plan(task, ['noop', *COMMANDER_PLAN, 'NOOP'])


def test_first_failing_step_and_unmet_precondition(task):
    broken = COMMANDER_PLAN[:5] + COMMANDER_PLAN[6:]  # skips the move into room2
    result = validate_plan(task, broken)
    assert not result.valid
    assert result.failed_step == 6
    assert [str(u) for u in result.unmet] == ['(at commander room2)']
    assert result.message.startswith('step 6 (pick_up_medkit commander mk1 room2): unmet')


def test_negative_precondition_reported(task):
    plan = COMMANDER_PLAN[:7] + ['(pick_up_medkit commander mk1 room2)']
    result = validate_plan(task, plan)
    assert result.failed_step == 8
    assert '(not (has_medkit commander))' in [str(u) for u in result.unmet]


def test_goal_not_reached(task):
    result = validate_plan(task, COMMANDER_PLAN[:-1])
    assert not result.valid and result.failed_step is None
    assert result.message == 'goal not reached: (not (has_medkit commander))'


def test_unknown_action_is_an_error(task):
    with pytest.raises(BeliefModelError, match=r'unknown or unreachable action \(fly'):
        validate_plan(task, ['(fly commander room8 room1)'])
