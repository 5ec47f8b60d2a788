import shutil

import pytest
from cohab_core.errors import CohabError, SimulationError
from cohab_core.search import astar
from cohab_core.task import Fact, Literal
from cohab_core.world_step import Conflict, Fault
from cohab_sim.world import World, parse_action, parse_fault, parse_goal_text


@pytest.fixture
def world(usar_scenario) -> World:
    return World(usar_scenario)


def optimal(world: World, agent: str) -> list[str]:
    task = world.planning_task(agent)
    found = astar(task, task.goal)
    assert found.solved
    return [op.label for op in found.plans[0]]


def test_the_world_is_the_union_of_the_agents_problems(world):
    assert world.agents == ('commander', 'robot')
    assert world.humans == ('commander',) and world.robot == 'robot'
    for fact in ('(at commander room8)', '(at robot room1)', '(at mk1 room2)',
                 '(at mk2 room3)', '(connected room8 room5)'):
        assert world.holds(fact), fact
    assert world.holders() == {'mk1': '', 'mk2': ''}
    assert world.current_step == 0 and not world.history
    # the robot's own view: facts of the robot's task only (no commander in it)
    assert set(world.view('robot')) == {Fact.parse(f) for f in (
        '(at robot room1)', '(at mk1 room2)', '(at mk2 room3)')}
    own = world.agent_task('robot')
    assert world.view_state('robot') == own.init
    assert not world.reached('robot') and not world.reached('commander')


def test_agents_only_do_their_own_actions(world):
    ops = world.operators_of('robot')
    assert ops and all('robot' in op.args and 'commander' not in op.args for op in ops)
    record = world.step({'robot': ('move', ['commander', 'room8', 'room5'])})
    out = record.outcome('robot')
    assert not out.succeeded and 'not an action of robot' in out.reason
    assert record.outcome('commander').noop and record.outcome('commander').succeeded
    assert world.holds('(at commander room8)')


def test_an_unknown_or_impossible_action_fails_with_a_reason(world):
    record = world.step({'robot': '(move robot room1 room3)', 'commander': ('fly', ['x'])})
    for agent in ('robot', 'commander'):
        out = record.outcome(agent)
        assert not out.succeeded and 'no action' in out.reason, out
    with pytest.raises(SimulationError, match='unknown agent'):
        world.step({'medic': None})


def test_a_failed_precondition_is_reported_with_the_literal(world):
    before = world.state
    record = world.step({'robot': ('pick_up_medkit', ('robot', 'mk1', 'room1'))})
    out = record.outcome('robot')
    assert not out.succeeded
    assert out.unmet == (Literal(Fact('at', ('mk1', 'room1'))),)
    assert out.reason == 'unmet (at mk1 room1)'
    assert world.state == before and record.step == 1 == world.current_step
    assert record.conflicts == ()
    assert record.demands == {'mk1': ('robot',)}  # a failed attempt is still a demand


@pytest.mark.parametrize('behaviour, steps', [('compromise', 12), ('opportunism', 19)])
def test_the_section_3_plans_run_beside_the_commander_without_conflicts(
        world, run, robot_plans, behaviour, steps):
    commander = optimal(world, 'commander')
    assert len(commander) == 12
    records = run(world, steps, {'commander': commander, 'robot': robot_plans[behaviour]})
    assert all(o.succeeded for r in records for o in r.outcomes)
    assert world.conflicts == ()
    assert world.reached('commander') and world.reached('robot')
    # the commander dropped mk1 where he did triage; the opportunist took it on to hall3
    assert world.holds('(at mk1 room1)' if behaviour == 'compromise' else '(at mk1 hall3)')
    held = [r.holders['mk1'] for r in records]
    assert held[6:11] == ['commander'] * 5 and held[11] == ''  # steps 7-11 in hand, 12 dropped


def test_both_optimal_plans_conflict_when_the_commander_reaches_for_mk1(world, run):
    commander, robot = optimal(world, 'commander'), optimal(world, 'robot')
    assert robot[3] == '(pick_up_medkit robot mk1 room2)'  # the robot takes mk1 at step 4
    records = run(world, 12, {'commander': commander, 'robot': robot})
    assert world.conflicts == (Conflict(7, 'mk1', ('commander', 'robot')),)
    step7 = records[6].outcome('commander')
    assert step7.label == '(pick_up_medkit commander mk1 room2)' and not step7.succeeded
    assert step7.reason == 'unmet (at mk1 room2)'
    assert records[6].holders['mk1'] == 'robot'
    assert world.reached('robot') and not world.reached('commander')


def test_a_simultaneous_pick_up_is_a_conflict_and_the_first_agent_by_name_wins(world, run):
    commander = optimal(world, 'commander')[:7]  # six moves to room2, pick-up at step 7
    robot = ['noop'] * 3 + ['move robot room1 hall1', 'move robot hall1 hall2',
                            'move_reverse robot hall2 room2', 'pick_up_medkit robot mk1 room2']
    records = run(world, 7, {'commander': commander, 'robot': robot})
    step7 = records[6]
    assert step7.conflicts == (Conflict(7, 'mk1', ('commander', 'robot')),)
    assert step7.outcome('commander').succeeded  # commander < robot: applied first
    assert not step7.outcome('robot').succeeded
    assert step7.outcome('robot').reason == 'unmet (at mk1 room2)'
    assert step7.holders == {'mk1': 'commander', 'mk2': ''}
    assert all(not r.conflicts for r in records[:6])


def test_a_later_agent_may_use_what_an_earlier_one_dropped_in_the_same_step(world, run):
    # the commander drops mk1 in room1 at step 12 while the robot, in room1, picks it up
    commander = optimal(world, 'commander')
    robot = ['noop'] * 11 + ['pick_up_medkit robot mk1 room1']
    records = run(world, 12, {'commander': commander, 'robot': robot})
    assert records[11].outcome('robot').succeeded
    assert records[11].conflicts == (Conflict(12, 'mk1', ('commander', 'robot')),)
    assert world.holder('mk1') == 'robot'


def test_the_fault_hook_makes_the_robots_pick_up_fail(usar_scenario, run):
    world = World(usar_scenario, faults=[Fault('mk1', 'intruder', step=4)])
    robot = optimal(world, 'robot')
    records = run(world, 4, {'robot': robot})
    step4 = records[3]
    assert step4.faults and step4.faults[0].applied
    out = step4.outcome('robot')
    assert out.label == '(pick_up_medkit robot mk1 room2)' and not out.succeeded
    assert out.reason == 'unmet (at mk1 room2)'
    assert step4.holders['mk1'] == 'intruder'
    assert not any(f.predicate == 'at' and f.args[0] == 'mk1' for f in world.facts())
    assert all(o.succeeded for r in records[:3] for o in r.outcomes)


def test_take_refuses_a_held_resource_and_an_agent_as_taker(world):
    world.take('mk2', by='thief')
    assert world.holder('mk2') == 'thief' and not world.holds('(at mk2 room3)')
    with pytest.raises(SimulationError, match='held by thief'):
        world.take('mk2')
    with pytest.raises(SimulationError, match='outside the world'):
        world.take('mk1', by='commander')
    with pytest.raises(SimulationError, match='unknown resource'):
        world.take('mk9')
    for _ in range(3):
        world.step({'robot': None})
    world.step({'robot': 'move_reverse robot hall2 room2'})  # not there yet: fails
    # a fault on a resource an agent holds is reported, not applied
    w2 = World(world.scenario, faults=[Fault('mk1', step=5)])
    for action in ('move robot room1 hall1', 'move robot hall1 hall2',
                   'move_reverse robot hall2 room2', 'pick_up_medkit robot mk1 room2', None):
        record = w2.step({'robot': action})
    assert record.faults[0].applied is False and 'held by robot' in record.faults[0].reason
    assert w2.holder('mk1') == 'robot'


def test_same_seed_same_records(usar_scenario, run):
    faults = [Fault('mk1', 'x', probability=0.2), Fault('mk2', 'y', probability=0.2)]

    def history(seed: int) -> list:
        world = World(usar_scenario, faults=faults, seed=seed)
        commander = optimal(world, 'commander')
        run(world, 14, {'commander': commander, 'robot': optimal(world, 'robot')})
        return world.history

    assert history(7) == history(7)
    fired = {seed: tuple((r.step, e.fault.resource) for r in history(seed) for e in r.faults)
             for seed in range(8)}
    assert len(set(fired.values())) > 1, fired  # the seed matters


def test_a_replica_replaying_the_records_stays_in_sync_through_a_fault(usar_scenario, run):
    world = World(usar_scenario, faults=[Fault('mk2', 'thief', step=2)])
    replica = World(usar_scenario)
    commander, robot = optimal(world, 'commander'), optimal(world, 'robot')
    for step in range(1, 13):
        record = run(world, 1, {'commander': commander, 'robot': robot})[0]
        mine = replica.replay(record)
        assert replica.state == world.state, step
        assert mine.outcomes == record.outcomes and mine.conflicts == record.conflicts
    assert replica.holder('mk2') == 'thief'
    with pytest.raises(SimulationError, match='gap'):
        replica.replay(world.history[0])


def test_disagreeing_problems_are_an_error_naming_both_files(tmp_path, usar_scenario):
    for name in ('domain.pddl', 'commander.pddl', 'robot.pddl', 'scenario.yaml'):
        shutil.copy(usar_scenario.folder / name, tmp_path / name)
    robot = tmp_path / 'robot.pddl'
    robot.write_text(robot.read_text().replace('(at mk1 room2)', '(at mk1 room3)'))
    with pytest.raises(SimulationError) as err:
        World.load(tmp_path)
    text = str(err.value)
    assert 'init facts disagree' in text and '(at mk1 room2)' in text
    assert 'commander.pddl:' in text and str(robot) in text and '(at mk1 room3)' in text
    assert isinstance(err.value, CohabError)


def test_objects_of_different_types_are_an_error(tmp_path, usar_scenario):
    for name in ('domain.pddl', 'commander.pddl', 'robot.pddl', 'scenario.yaml'):
        shutil.copy(usar_scenario.folder / name, tmp_path / name)
    robot = tmp_path / 'robot.pddl'
    robot.write_text(robot.read_text().replace('mk1 mk2 - medkit', 'mk2 - medkit\n    mk1 - '
                                               'location').replace('(at mk1 room2)', ''))
    with pytest.raises(SimulationError, match="object 'mk1' is a"):
        World.load(tmp_path)


def test_goals_can_be_set_and_are_checked(world):
    world.set_goal('commander', '(conducted_triage commander room4) & (not (has_medkit '
                                'commander))')
    assert world.goal('commander')[0] == Literal(Fact('conducted_triage',
                                                      ('commander', 'room4')))
    with pytest.raises(SimulationError, match='unknown object'):
        world.set_goal('commander', '(conducted_triage commander room9)')
    with pytest.raises(SimulationError, match='unknown predicate'):
        world.set_goal('commander', '(triaged commander)')


def test_texts():
    assert parse_action('(move robot room1 hall1)') == ('move', ('robot', 'room1', 'hall1'))
    assert parse_action('NOOP') is None
    assert parse_fault('take mk1 by intruder at 4') == Fault('mk1', 'intruder', 4)
    assert parse_fault('take mk2 at step 3') == Fault('mk2', 'someone', 3)
    assert parse_fault('take mk2 with probability 0.25') == Fault('mk2', probability=0.25)
    for bad in ('take mk1', 'take mk1 at 0', 'steal mk1 at 3', 'take mk1 with probability 2'):
        with pytest.raises(SimulationError):
            parse_fault(bad)
    goal = parse_goal_text('(a x) & (not (b y)), (c)')
    assert [str(lit) for lit in goal] == ['(a x)', '(not (b y))', '(c)']
    with pytest.raises(SimulationError):
        parse_goal_text(' & ')


def test_usar2_three_agents_in_one_world(run):
    world = World.load('usar2')
    assert world.agents == ('commander', 'medic', 'robot')
    assert world.humans == ('commander', 'medic')
    plans = {a: optimal(world, a) for a in world.agents}
    records = run(world, 12, plans)
    assert [o.agent for o in records[0].outcomes] == ['commander', 'medic', 'robot']
    # the medic's mk2 trip never meets anyone; the robot's mk1 meets the commander at 7
    assert world.conflicts == (Conflict(7, 'mk1', ('commander', 'robot')),)
    assert world.reached('medic') and world.reached('robot') and not world.reached('commander')


def test_reset_replays_the_same_episode():
    """reset() restores step 0: the same actions and seed give the same records again."""
    world = World.load('usar', faults=[parse_fault('take mk2 with probability 0.3')], seed=4)
    actions = [{'commander': '(move commander room8 room5)', 'robot': '(move robot room1 hall1)'},
               {'commander': '(move commander room5 hall5)', 'robot': '(move robot hall1 hall2)'},
               {}, {}, {}]
    first = [world.step(a) for a in actions]
    assert world.current_step == 5
    world.reset()
    assert world.current_step == 0 and world.history == [] and world.state == world.task.init
    again = [world.step(a) for a in actions]
    assert again == first
