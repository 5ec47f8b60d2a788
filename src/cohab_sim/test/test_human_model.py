import pytest
from cohab_core.errors import SimulationError
from cohab_core.plan import NegotiationRequest, StepInterval
from cohab_core.search import astar
from cohab_core.world_step import Conflict, Fault
from cohab_sim.human_model import AcceptPolicy, HumanModel
from cohab_sim.world import World

ROOM4 = '(conducted_triage commander room4) & (not (has_medkit commander))'


@pytest.fixture
def world(usar_scenario) -> World:
    return World(usar_scenario)


def labels(records, agent='commander'):
    return [r.outcome(agent).label for r in records]


def test_he_follows_an_optimal_plan_for_his_believed_goal(world, run):
    human = HumanModel.for_world(world, 'commander')
    task = world.planning_task('commander')
    expected = [op.label for op in astar(task, task.goal).plans[0]]
    records = run(world, 14, humans={'commander': human})
    assert labels(records)[:12] == expected
    assert labels(records)[12:] == ['noop', 'noop']  # goal reached: he stops
    assert world.reached('commander') and human.reason.startswith('goal reached')
    assert human.replans == 1


def test_a_real_goal_other_than_the_believed_one(world, run):
    human = HumanModel.for_world(world, 'commander', goal=ROOM4)
    records = run(world, 20, humans={'commander': human})
    assert world.reached('commander')  # the world checks his real goal now
    assert world.holds('(conducted_triage commander room4)')
    assert not world.holds('(conducted_triage commander room1)')
    assert '(pick_up_medkit commander mk2 room3)' in labels(records)


def test_on_accept_he_waits_out_the_interval_and_then_goes_on(world, run, robot_plans):
    # the robot borrows mk1 (steps 4-10) and asks for steps 7 to 10: it drops mk1 back in
    # room2 at step 10, so the commander, waiting in room2, can pick it up at step 11
    human = HumanModel.for_world(world, 'commander', accept='yes')
    assert human.answer(NegotiationRequest('mk1', (StepInterval(7, 10),))).accepted
    records = run(world, 16, {'robot': robot_plans['negotiation']}, {'commander': human})
    got = labels(records)
    assert got[6:10] == ['noop'] * 4  # steps 7-10: waiting in room2
    assert got[10] == '(pick_up_medkit commander mk1 room2)'
    assert records[10].outcome('commander').succeeded
    assert world.conflicts == ()
    assert world.reached('commander') and world.reached('robot')
    assert human.replans == 1  # his plan still applied after the wait


def test_the_papers_request_leaves_mk1_with_the_robot_one_step_too_long(world, run, robot_plans):
    # "not use mk1 from step 7 to 9" (section 3.3): at step 10 the robot still has mk1 in
    # s_9, so his plan no longer applies after the wait and he re-plans via mk2
    human = HumanModel.for_world(world, 'commander', accept='yes')
    human.answer(NegotiationRequest('mk1', (StepInterval(7, 9),)))
    records = run(world, 24, {'robot': robot_plans['negotiation']}, {'commander': human})
    got = labels(records)
    assert got[6:9] == ['noop'] * 3
    assert '(pick_up_medkit commander mk2 room3)' in got
    assert world.conflicts == () and human.replans == 2
    assert world.reached('commander') and world.reached('robot')


def test_on_refusal_his_plan_is_unchanged_and_the_pick_up_conflicts(world, run, robot_plans):
    human = HumanModel.for_world(world, 'commander', accept='no')
    before = human.plan
    answer = human.answer(NegotiationRequest('mk1', (StepInterval(7, 9),)))
    assert not answer.accepted and 'mk1' in answer.reason
    assert human.plan == before and not human.accepted
    records = run(world, 24, {'robot': robot_plans['negotiation']}, {'commander': human})
    step7 = records[6].outcome('commander')
    assert step7.label == '(pick_up_medkit commander mk1 room2)' and not step7.succeeded
    assert world.conflicts == (Conflict(7, 'mk1', ('commander', 'robot')),)
    assert human.replans == 2  # after the failed pick-up, from the true state
    assert world.reached('commander') and world.reached('robot')


def test_an_action_on_a_held_resource_is_not_postponed(world, run):
    # he already holds mk1 when the interval starts: dropping it is not delayed
    human = HumanModel.for_world(world, 'commander')
    human.answer(NegotiationRequest('mk1', (StepInterval(8, 30),)))
    records = run(world, 13, humans={'commander': human})
    assert labels(records)[11] == '(drop_off commander mk1 room1)'
    assert world.reached('commander')


def test_the_acceptance_policy_is_seeded(world):
    def answers(seed: int, p: str = '0.5') -> list[bool]:
        human = HumanModel.for_world(World(world.scenario), 'commander', accept=p, seed=seed)
        return [human.answer(NegotiationRequest('mk1', (StepInterval(t, t),))).accepted
                for t in range(1, 41)]

    assert answers(3) == answers(3)
    assert answers(3) != answers(4)
    assert 5 < sum(answers(3)) < 35
    assert all(answers(1, 'yes')) and not any(answers(1, 'no'))
    assert AcceptPolicy.parse('0.25').probability == 0.25
    for bad in ('maybe', '1.5', '-0.1'):
        with pytest.raises(SimulationError):
            AcceptPolicy.parse(bad)


def test_a_scripted_human_does_his_list_and_waits_when_asked(world, run):
    script = ['(move commander room8 room5)', 'noop', '(move commander room5 hall5)']
    human = HumanModel.for_world(world, 'commander', script=script)
    records = run(world, 4, humans={'commander': human})
    assert labels(records) == [*(s if s == 'noop' else s for s in script), 'noop']
    assert human.reason == 'script done'
    with pytest.raises(SimulationError, match='script'):
        HumanModel.for_world(world, 'commander', script=['(move robot room1 hall1)'])
    # a pick-up in an accepted interval is postponed, the script shifts
    w2 = World(world.scenario)
    walk = [op.label for op in astar(w2.planning_task('commander'),
                                     w2.goal('commander')).plans[0]][:7]
    human = HumanModel.for_world(w2, 'commander', script=walk)
    human.answer(NegotiationRequest('mk1', (StepInterval(7, 8),)))
    records = run(w2, 9, humans={'commander': human})
    assert labels(records)[6:] == ['noop', 'noop', '(pick_up_medkit commander mk1 room2)']


def test_a_taken_medkit_makes_him_re_plan_after_the_failed_pick_up(usar_scenario, run):
    world = World(usar_scenario, faults=[Fault('mk1', 'thief', step=3)])
    human = HumanModel.for_world(world, 'commander')
    records = run(world, 24, humans={'commander': human})
    step7 = records[6].outcome('commander')
    assert step7.label == '(pick_up_medkit commander mk1 room2)' and not step7.succeeded
    assert '(pick_up_medkit commander mk2 room3)' in labels(records)
    assert world.reached('commander')


def test_only_humans_of_the_world(world):
    with pytest.raises(SimulationError, match='not a human'):
        HumanModel.for_world(world, 'robot')
