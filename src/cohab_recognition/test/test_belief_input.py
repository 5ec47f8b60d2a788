"""RecognitionPipeline on a BeliefState: predictions from its state, profiles from its step."""

from __future__ import annotations

import re

import pytest
from cohab_belief.belief import load_beliefs
from cohab_core.errors import RecognitionError
from cohab_core.human import BeliefSnapshot, Observation
from cohab_core.profile import ProfileKind
from cohab_core.scenario import load_scenario
from cohab_core.task import Fact
from cohab_recognition.pipeline import (
    RecognitionPipeline,
    RecognitionSettings,
    scenario_pipelines,
)
from cohab_ros.convert.observations import belief_from_msg, belief_to_msg

# The commander is observed at clock steps 1, 2 and 5: he waited, unobserved, at 3 and 4.
THETA = (('(move commander room8 room5)', 1), ('(move commander room5 hall5)', 2),
         ('(move_reverse commander hall5 hall4)', 5))
MK1_ROOM2, MK1_ROOM4 = Fact.parse('(at mk1 room2)'), Fact.parse('(at mk1 room4)')


@pytest.fixture(scope='module')
def usar():
    """(pipeline, BeliefSnapshot after THETA as a BeliefState carries it) of the commander."""
    scenario = load_scenario('usar')
    belief = load_beliefs(scenario)['commander']
    for text, step in THETA:
        obs = Observation.parse('commander', text)
        assert belief.observe(Observation(obs.agent, obs.action, obs.args, step)).accepted
    snapshot = belief_from_msg(belief_to_msg(belief.snapshot()))
    settings = RecognitionSettings.of_scenario(scenario)
    return scenario_pipelines(scenario, settings)['commander'], snapshot


def run(pipeline: RecognitionPipeline, snapshot: BeliefSnapshot):
    """What the recognition node runs for a belief."""
    return pipeline.run(snapshot.hypotheses, snapshot.observations, snapshot.state,
                        snapshot.step)


def fluent(out, fact: Fact) -> tuple[float, ...]:
    """Values of the fluent profile of ``fact``."""
    (profile,) = [p for p in out.profiles.profiles
                  if p.kind is ProfileKind.FLUENT and p.fluent == fact]
    return tuple(profile.values)


def test_origin_step_is_the_beliefs_clock_step(usar) -> None:
    """Observations at steps 1, 2, 5: the profiles start at step 5, not at 3."""
    pipeline, snapshot = usar
    assert snapshot.step == 5 and [o.step for o in snapshot.observations] == [1, 2, 5]
    out = run(pipeline, snapshot)
    assert out.profiles.origin_step == 5 and out.observation_count == 3
    derived = pipeline.run(snapshot.hypotheses, snapshot.observations)  # no belief state
    assert derived.profiles.origin_step == 3
    assert derived.profiles.profiles == out.profiles.profiles  # same state, same profiles


def test_a_corrected_state_changes_the_predictions(usar) -> None:
    """mk1 moved to room4 (a correction θ does not explain): plans and profiles follow it."""
    pipeline, snapshot = usar
    before = run(pipeline, snapshot)
    state = tuple(MK1_ROOM4 if f == MK1_ROOM2 else f for f in snapshot.state)
    assert state != snapshot.state
    corrected = BeliefSnapshot(snapshot.agent, state, snapshot.hypotheses,
                               snapshot.observations, snapshot.step)
    after = run(pipeline, belief_from_msg(belief_to_msg(corrected)))
    assert [g.posterior for g in after.posterior] == [g.posterior for g in before.posterior]
    start = pipeline.task.state_of(state)
    assert all(plan.start == start for g in after.predictions for plan in g.plans)
    assert fluent(before, MK1_ROOM2)[0] == 1.0 and fluent(before, MK1_ROOM4)[0] == 0.0
    assert fluent(after, MK1_ROOM2)[0] == 0.0 and fluent(after, MK1_ROOM4)[0] == 1.0
    assert after.profiles.origin_step == 5
    assert [g.name for g in after.predictions] == [g.name for g in before.predictions]
    assert [[p.labels for p in g.plans] for g in after.predictions] != \
        [[p.labels for p in g.plans] for g in before.predictions]


@pytest.mark.parametrize('fact', ['(at mk1 atlantis)', '(connected room1 room8)'])
def test_believed_facts_outside_the_task_are_refused(usar, fact: str) -> None:
    """A fact that is not a fluent, or a static that does not hold, is named."""
    pipeline, snapshot = usar
    with pytest.raises(RecognitionError, match=f'believed state: {re.escape(fact)}'):
        pipeline.run(snapshot.hypotheses, snapshot.observations,
                     (*snapshot.state, Fact.parse(fact)), snapshot.step)


def test_statics_that_hold_are_accepted(usar) -> None:
    pipeline, snapshot = usar
    out = pipeline.run(snapshot.hypotheses, snapshot.observations,
                       (*snapshot.state, Fact.parse('(connected room8 room5)')), snapshot.step)
    assert out.profiles == run(pipeline, snapshot).profiles
