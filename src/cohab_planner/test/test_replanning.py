"""The re-planning core: one settings rule, the stable choice, agreements, used resources."""

from __future__ import annotations

import dataclasses

import pytest
from cohab_core.errors import PlanningError
from cohab_core.execution import Outcome, RobotStatus
from cohab_core.plan import NegotiationRequest, StepInterval
from cohab_core.profile import ProfileKind, ProfileSet, ResourceProfile, make_set
from cohab_core.task import Fact
from cohab_planner.problem import PRESETS
from cohab_planner.replanning import (
    NegotiationLedger,
    PlanSettings,
    Replanner,
    objective_tolerance,
    resolve_settings,
    tiebreak,
)

from .conftest import COMPROMISE, NEGOTIATION, commander_profiles


def replanner(usar, behaviour: str = 'compromise', **kwargs) -> Replanner:
    scenario, task = usar
    return Replanner(task, scenario.resources, 'robot',
                     resolve_settings(behaviour=behaviour, **kwargs), workers=1)


def listing(result) -> list[str]:
    return result.listing()


# -- settings ---------------------------------------------------------------------------------
def test_settings_caller_then_scenario_then_preset():
    assert resolve_settings().behaviour == 'compromise'
    assert resolve_settings().horizon == PRESETS['compromise'][1]
    assert resolve_settings(behaviour='opportunism').horizon == PRESETS['opportunism'][1]
    params = {'behaviour': 'opportunism', 'horizon': 15}
    assert resolve_settings(params) == PlanSettings('opportunism', 15,
                                                    PRESETS['opportunism'][0])
    assert resolve_settings(params, behaviour='negotiation').behaviour == 'negotiation'
    assert resolve_settings(params, behaviour='negotiation').horizon == 15
    assert resolve_settings(params, horizon=9).horizon == 9
    assert resolve_settings(params, k1=2.0).weights.k1 == 2.0
    assert resolve_settings(params, k1=None).weights.k1 == PRESETS['opportunism'][0].k1


@pytest.mark.parametrize('params, caller, message', [
    ({'behaviour': 'cowardice'}, {}, 'parameters.behaviour'),
    ({'horizon': 0}, {}, 'parameters.horizon'),
    ({'horizon': True}, {}, 'parameters.horizon'),
    ({}, {'behaviour': 'cowardice'}, "behaviour 'cowardice'"),
    ({}, {'horizon': 0}, 'horizon T = 0 must be'),
    ({}, {'horizon': 10_000}, 'horizon T = 10000 is above'),
    ({}, {'k9': 1.0}, 'unknown weight'),
])
def test_settings_errors_name_whose_value(params, caller, message):
    with pytest.raises(PlanningError, match=message) as err:
        resolve_settings(params, where='scenario.yaml', **caller)
    assert ('scenario.yaml' in str(err.value)) == message.startswith('parameters.')


def test_cli_and_node_share_the_rule(usar):
    """The same settings from the same inputs: there is one function."""
    scenario, _ = usar
    assert resolve_settings(scenario.parameters, behaviour='opportunism').horizon == 20


# -- solving and the stable choice ---------------------------------------------------------------
def test_replan_gives_the_papers_compromise_listing(usar):
    core = replanner(usar)
    replan = core.replan(commander_profiles())
    assert listing(replan.result) == COMPROMISE and not replan.kept
    assert core.in_effect.result is replan.result


def test_an_equally_good_plan_in_effect_is_kept(usar):
    core = replanner(usar)
    first = core.replan(commander_profiles()).result
    again = core.replan(commander_profiles())
    assert again.kept and again.result.steps == first.steps


def test_the_plan_in_effect_shifted_is_kept_at_the_next_step(usar):
    core = replanner(usar)
    first = core.replan(commander_profiles()).result
    op = first.steps[0]
    facts = core.task.facts_of(op.apply(core.task.init))
    assert core.observe(RobotStatus('robot', 1, tuple(facts), op.schema, op.args,
                                    Outcome.SUCCEEDED)) == ''
    later = core.replan(commander_profiles())
    assert later.origin == 1 and later.result.steps[:11] == first.steps[1:]


def test_a_worse_plan_in_effect_is_replaced(usar):
    core = replanner(usar, usage_limit=0.0)
    core.replan(commander_profiles())  # via mk2: the commander uses mk1 7..12
    free = make_set(0, [ResourceProfile('mk1', ProfileKind.FLUENT, [1.0] * 14,
                                        Fact('at', ('mk1', 'room2')), 'commander'),
                        ResourceProfile('mk2', ProfileKind.FLUENT, [1.0] * 14,
                                        Fact('at', ('mk2', 'room3')), 'commander')])
    replan = core.replan(free)  # nobody uses mk1 now: 8 actions beat 12
    assert not replan.kept and replan.result.cost == 8


def test_tiebreak_and_tolerance():
    assert tiebreak([None, 'a', None, 'b']) == 2 + 4
    assert tiebreak([]) == 0


def test_tolerance_is_floating_point_only():
    assert objective_tolerance(11.9) < 1e-7 and objective_tolerance(0.0) == 1e-9


# -- the robot's state: lost and used fluents ----------------------------------------------------
def test_a_picked_up_resource_is_used_for_good(usar):
    core = replanner(usar)
    task = core.task
    state = {f for f in task.facts_of(task.init) if f != Fact('at', ('mk1', 'room2'))}
    state |= {Fact('has', ('robot', 'mk1')), Fact('has_medkit', ('robot',))}
    state = {f for f in state if f.predicate != 'at' or f.args[0] != 'robot'}
    state.add(Fact('at', ('robot', 'room2')))
    core.observe(RobotStatus('robot', 4, tuple(sorted(state, key=str))))
    assert Fact('at', ('mk1', 'room2')) in core.used
    problem = core.problem(commander_profiles())
    mk1 = [i for i, lam in problem.xi.items() if lam == 'mk1']
    assert mk1 and all(max(problem.fluent[i]) == 0.0 for i in mk1)


def test_a_failed_pick_up_makes_its_fluent_lost(usar):
    core = replanner(usar)
    task = core.task
    moved = {f for f in task.facts_of(task.init) if f.predicate != 'at' or f.args[0] != 'robot'}
    moved.add(Fact('at', ('robot', 'room2')))
    moved.discard(Fact('at', ('mk1', 'room2')))
    reason = core.observe(RobotStatus('robot', 4, tuple(sorted(moved, key=str)),
                                      'pick_up_medkit', ('robot', 'mk1', 'room2'),
                                      Outcome.FAILED, 'unmet (at mk1 room2)'))
    assert reason  # no plan in effect: re-plan
    assert core.lost == {Fact('at', ('mk1', 'room2'))}


# -- negotiation ------------------------------------------------------------------------------
def request(first: int, last: int, resource: str = 'mk1') -> NegotiationRequest:
    return NegotiationRequest(resource, (StepInterval(first, last),), 'commander')


def test_ledger_asks_once_and_grants_the_accepted_steps():
    ledger = NegotiationLedger()
    asked, agreed = ledger.to_ask([request(7, 9)])
    assert asked == [request(7, 9)] and not agreed and ledger.awaiting == 1
    asked, agreed = ledger.to_ask([request(7, 9)])
    assert asked == [request(7, 9)] and ledger.awaiting == 1  # unanswered: asked again
    assert ledger.answer(request(7, 9), True)
    assert ledger.awaiting == 0 and ledger.granted == {('commander', 'mk1'): {7, 8, 9}}
    assert ledger.to_ask([request(7, 9)]) == ([], True)
    ledger.to_ask([request(3, 4, 'mk2')])
    assert ledger.answer(request(3, 4, 'mk2'), False)
    assert ledger.to_ask([request(5, 6, 'mk2')]) == ([], False)  # mk2 was refused


def test_ledger_counts_an_answer_once_and_only_to_a_request_it_asked():
    ledger = NegotiationLedger()
    assert not ledger.answer(request(7, 9), False)  # never asked (an old episode's history)
    assert ledger.refused == set() and ledger.answered == set()
    ledger.to_ask([request(7, 9)])
    assert ledger.answer(request(7, 9), True)
    assert not ledger.answer(request(7, 9), False)  # a repeat: the first answer holds
    assert ledger.refused == set() and ledger.granted == {('commander', 'mk1'): {7, 8, 9}}


def test_negotiation_acts_only_on_an_accepted_request(usar):
    core = replanner(usar, behaviour='negotiation')
    replan = core.replan(commander_profiles())
    assert [r.sentence for r in replan.asked] == ['Can you please not use mk1 from step 7 to 9?']
    assert replan.awaiting == 1 and listing(replan.result) == COMPROMISE
    assert replan.fallback == 'a request is unanswered'
    core.answer(replan.asked[0], True)
    settled = core.replan(commander_profiles())
    assert settled.awaiting == 0 and not settled.asked and not settled.fallback
    assert listing(settled.result) == NEGOTIATION
    assert core.granted == {('commander', 'mk1'): frozenset({7, 8, 9})}


def test_a_refusal_falls_back_to_compromise_with_its_chance_constraint(usar):
    core = replanner(usar, behaviour='negotiation')
    replan = core.replan(commander_profiles())
    core.answer(replan.asked[0], False)
    after = core.replan(commander_profiles())
    assert listing(after.result) == COMPROMISE and not after.asked
    assert after.problem.behaviour == 'compromise'  # the refused negotiation is not solved
    assert after.problem.weights.usage_limit == PRESETS['compromise'][0].usage_limit
    assert core.refused == {'mk1'}


def test_plan_requests_do_not_change_the_plan_in_effect(usar):
    core = replanner(usar)
    first = core.replan(commander_profiles()).result
    other = dataclasses.replace(core.settings, horizon=20)
    result = core.solve(core.problem(commander_profiles(), other))
    assert result.horizon == 20 and core.in_effect.result is first


def test_open_loop_problem_starts_at_the_profiles_origin(usar):
    core = replanner(usar)
    profiles = ProfileSet(3, commander_profiles().profiles)
    assert core.problem(profiles).profiles.origin_step == 3 and core.step is None
