"""The step clock as recognition sees it: idle humans (wall) and rounds (lockstep)."""

from cohab_core.human import BeliefSnapshot
from cohab_core.world_step import ActionOutcome, StepRecord
from cohab_recognition.clock import KEPT_STEPS, RecognitionClock


def belief(agent: str, step: int, heard: int | None = None) -> BeliefSnapshot:
    return BeliefSnapshot(agent, (), (), (), step, step if heard is None else heard)


def world_step(step: int, *outcomes: ActionOutcome) -> StepRecord:
    return StepRecord(step, outcomes, {})


def test_wall_clock_idles_after_one_silent_step() -> None:
    clock = RecognitionClock(['commander', 'medic'])
    assert not clock.tick(0)  # step 0 again: no news
    assert clock.tick(3) and not clock.tick(3)
    latest = {'commander': belief('commander', 2), 'medic': belief('medic', 1)}
    assert clock.idle(latest['commander']) == 0 and clock.idle(latest['medic']) == 1
    assert clock.idle_humans(latest) == {'medic': latest['medic']}


def test_lockstep_rounds_wait_for_the_world_step_and_the_beliefs_that_heard_it() -> None:
    clock = RecognitionClock(['commander', 'medic'], lockstep=True)
    assert clock.tick(0)  # lockstep: step 0 counts
    clock.world_step(world_step(0))
    latest = {'commander': belief('commander', 0)}
    assert clock.round(latest) is None  # the medic's belief is missing
    latest['medic'] = belief('medic', 0)
    assert clock.round(latest) == 0 and clock.round(latest) is None  # once per step
    assert clock.tick(1)
    assert clock.round(latest) is None  # no world step 1 yet
    clock.world_step(world_step(1, ActionOutcome('commander', 'move', ('commander', 'a', 'b')),
                                ActionOutcome('medic', 'noop'),
                                ActionOutcome('robot', 'move', ('robot', 'c', 'd'))))
    assert clock.round(latest) is None  # the commander acted: his belief must hear step 1
    latest['commander'] = belief('commander', 1)
    assert clock.round(latest) == 1
    assert clock.round_jobs(1, latest) == [(latest['commander'], 0), (latest['medic'], 1)]


def test_the_lockstep_clock_remembers_a_bounded_number_of_steps() -> None:
    clock = RecognitionClock(['commander'], lockstep=True)
    for t in range(KEPT_STEPS + 10):
        clock.world_step(world_step(t))
    assert clock.tick(5) and clock.round({'commander': belief('commander', 5)}) is None
    assert clock.tick(KEPT_STEPS + 9)
    assert clock.round({'commander': belief('commander', 0)}) == KEPT_STEPS + 9
