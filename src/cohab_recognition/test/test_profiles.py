"""Resource profiles of section 2.3: alignment, sums, several humans, validation."""

from __future__ import annotations

import pytest
from cohab_core.errors import ProfileError, RecognitionError
from cohab_core.human import Hypothesis, Observation
from cohab_core.profile import ProfileKind, ProfileSet, ResourceProfile
from cohab_core.search import astar
from cohab_core.task import Fact, parse_goal
from cohab_core.transition import run_plan
from cohab_recognition.pipeline import RecognitionPipeline
from cohab_recognition.prediction import GoalPrediction, WeightedPlan
from cohab_recognition.profiles import combine, merge, resource_profiles


def test_usar_usage_7_to_12_and_fluent_from_13(usar_belief, res):
    """Section 3: the commander's plan holds mk1 at steps 7..12; (at mk1 room1) from 13."""
    pipe = RecognitionPipeline(usar_belief.task, res, 'commander')
    out = pipe.run([Hypothesis(usar_belief.task.goal, 1.0)], [])
    usage = out.profiles.usage('mk1')[0]
    assert [t for t in range(20) if usage.at(t) == 1.0] == list(range(7, 13))
    assert all(usage.at(t) == 0.0 for t in [*range(0, 7), *range(13, 20)])
    room1 = out.profiles.fluent(Fact.parse('(at mk1 room1)'))[0]
    assert [t for t in range(20) if room1.at(t) == 1.0] == list(range(13, 20))
    room2 = out.profiles.fluent(Fact.parse('(at mk1 room2)'))[0]
    assert [room2.at(t) for t in range(9)] == [1.0] * 7 + [0.0] * 2
    assert out.profiles.usage('mk2')[0].values == (0.0,) * out.profiles.length


def test_alignment_after_observations(usar_belief, res):
    """After k observed actions of that plan, origin = k and usage is 1 at 7-k..12-k."""
    plan = astar(usar_belief.task, usar_belief.task.goal).plans[0]
    pipe = RecognitionPipeline(usar_belief.task, res, 'commander')
    hyps = [Hypothesis(usar_belief.task.goal, 1.0)]
    for k in (1, 3, 5):
        obs = [Observation('commander', op.schema, op.args, i + 1)
               for i, op in enumerate(plan[:k])]
        out = pipe.run(hyps, obs)
        usage = out.profiles.usage('mk1')[0]
        assert out.profiles.origin_step == k
        assert [t for t in range(20) if usage.at(t) == 1.0] == list(range(7 - k, 13 - k))


def test_profile_sums_over_a_mixture(gr_task, res):
    """Two goals 0.75 / 0.25: room2 (takes mk1) and room3 (takes mk2), one plan each.

    Every step: P(mk1 somewhere, in s_0) = 1; at the end each medkit is at one place with
    total probability 1; usage(mk1) peaks at exactly 0.75 and usage(mk2) at 0.25.
    """
    room2 = parse_goal('(conducted_triage commander room2),(not (has_medkit commander))')
    room3 = parse_goal('(conducted_triage commander room3),(not (has_medkit commander))')
    plans = [astar(gr_task, g).plans[0] for g in (room2, room3)]
    preds = [GoalPrediction(g, w, (WeightedPlan(p, gr_task.init, w),))
             for g, w, p in zip((room2, room3), (0.75, 0.25), plans, strict=True)]
    out = resource_profiles(gr_task, res, 'commander', preds, 0)
    assert max(out.usage('mk1')[0].values) == pytest.approx(0.75)
    assert max(out.usage('mk2')[0].values) == pytest.approx(0.25)
    for mk in ('mk1', 'mk2'):
        fluents = [p for p in out.profiles if p.resource == mk and p.kind is ProfileKind.FLUENT]
        assert len(fluents) == 12  # every ground (at mk ?l) of the task, zero or not
        for t in (0, out.length - 1):
            assert sum(p.values[t] for p in fluents) == pytest.approx(1.0)
    assert out.length == max(len(p) for p in plans) + 2


def test_weights_must_sum_to_one(gr_task, res):
    """Likelihoods that are not a distribution are refused."""
    goal = parse_goal('(conducted_triage commander room2),(not (has_medkit commander))')
    plan = astar(gr_task, goal).plans[0]
    preds = [GoalPrediction(goal, 0.5, (WeightedPlan(plan, gr_task.init, 0.5),))]
    with pytest.raises(RecognitionError, match='sum to 0.5'):
        resource_profiles(gr_task, res, 'commander', preds, 0)


def profile_set(agent, priority, values, zero=False):
    """A one-profile set of mk1 usage."""
    return ProfileSet(0, (ResourceProfile('mk1', ProfileKind.USAGE, values, None, agent,
                                          priority, zero),))


def test_multi_human_weighting():
    """Priorities 1.0 and 0.5 give weights 2/3 and 1/3.

    (1, 0, 1) and (0, 1, 1) combine to (2/3, 1/3, 1); zero_conflict survives; merge keeps
    both sources, padded with the last value.
    """
    a = profile_set('commander', 1.0, (1.0, 0.0, 1.0), zero=True)
    b = profile_set('medic', 0.5, (0.0, 1.0, 1.0))
    both = combine([a, b])
    (prof,) = both.profiles
    assert prof.values == pytest.approx((2 / 3, 1 / 3, 1.0))
    assert prof.zero_conflict and prof.priority == 1.0
    c = profile_set('medic', 0.5, (0.0, 1.0))
    merged = merge([a, c])
    assert sorted(p.source_agent for p in merged.profiles) == ['commander', 'medic']
    assert merged.usage('mk1')[1].values == (0.0, 1.0, 1.0)


def test_validation_is_the_shared_type():
    """Profiles are cohab_core's validated type: a value outside [0, 1] is refused."""
    with pytest.raises(ProfileError):
        ResourceProfile('mk1', ProfileKind.USAGE, (0.5, 1.5))


def test_paper_convention_reads_the_state_after_t_actions(usar_belief, res):
    """Section 3's plan: pick-up of mk1 at step 7, drop-off at 13 (usage live 7..13).

    The authors' code indexes actions from 0: usage 1 from the pick-up's index to the index
    before the drop-off's (6..11: in use in s_{t+1}), (at mk1 L) 1 where the commander is
    while he carries mk1, and a fluent is its value in s_t (live: in s_{t-1} and s_t).
    """
    task = usar_belief.task
    plan = astar(task, task.goal).plans[0]
    pick = next(t for t, op in enumerate(plan, start=1) if op.schema == 'pick_up_medkit')
    drop = next(t for t, op in enumerate(plan, start=1) if op.schema == 'drop_off')
    states = run_plan(plan, task.init).states
    preds = [GoalPrediction(task.goal, 1.0, (WeightedPlan(plan, task.init, 1.0),))]
    live = resource_profiles(task, res, 'commander', preds, 0)
    paper = resource_profiles(task, res, 'commander', preds, 0, convention='paper')
    usage = paper.usage('mk1')[0]
    assert [t for t in range(20) if usage.at(t)] == list(range(pick - 1, drop - 1))
    assert [t for t in range(20) if live.usage('mk1')[0].at(t)] == list(range(pick, drop + 1))
    where = {t: next(f.args[1] for f in task.facts_of(states[min(t, len(plan))])
                     if f.predicate == 'at' and f.args[0] == 'commander') for t in range(20)}
    for t in range(20):
        holds = {p.fluent.args[1] for p in paper.profiles
                 if p.resource == 'mk1' and p.kind is ProfileKind.FLUENT and p.at(t) == 1.0}
        if pick <= t < drop:
            assert holds == {where[t]}, t  # carried: where he is
        elif t < pick:
            assert holds == {'room2'}, t
        else:
            assert holds == {where[drop]}, t  # dropped where he did it
    live_room2 = live.fluent(Fact.parse('(at mk1 room2)'))[0]
    assert [live_room2.at(t) for t in range(pick + 1)] == [1.0] * pick + [0.0]
    # the carried location is what differs: live (at mk1 L) is 0 while he carries it
    carried_at = Fact('at', ('mk1', where[pick + 1]))
    assert live.fluent(carried_at)[0].at(pick + 1) == 0.0
    assert paper.fluent(carried_at)[0].at(pick + 1) == 1.0


def test_unknown_convention_is_refused(gr_task, res):
    goal = parse_goal('(conducted_triage commander room2),(not (has_medkit commander))')
    plan = astar(gr_task, goal).plans[0]
    preds = [GoalPrediction(goal, 1.0, (WeightedPlan(plan, gr_task.init, 1.0),))]
    with pytest.raises(RecognitionError, match='convention'):
        resource_profiles(gr_task, res, 'commander', preds, 0, convention='other')
