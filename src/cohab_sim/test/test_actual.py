"""What the humans did as 0/1 profiles: demands one step either side, fluents as they held."""

from __future__ import annotations

from cohab_core.profile import ProfileKind
from cohab_core.task import Fact
from cohab_sim.actual import actual_profiles, human_timeline
from cohab_sim.world import World

PLAN = ['(move commander room8 room5)', '(move commander room5 hall5)',
        '(move_reverse commander hall5 hall4)', '(move_reverse commander hall4 hall3)',
        '(move_reverse commander hall3 hall2)', '(move_reverse commander hall2 room2)',
        '(pick_up_medkit commander mk1 room2)', '(move commander room2 hall2)',
        '(move_reverse commander hall2 hall1)', '(move_reverse commander hall1 room1)',
        '(conduct_triage commander room1)', '(drop_off commander mk1 room1)']


def commander(world: World):
    return [{'commander': world.resolve('commander', a)[0]} for a in PLAN]


def test_replay_without_the_robot():
    world = World.load('usar')
    timeline = human_timeline(world, commander(world))
    assert timeline.consistent and timeline.steps == 12
    assert timeline.demands[7] == {'mk1'} and timeline.demands[6] == frozenset()
    assert Fact('at', ('mk1', 'room1')) in timeline.states[12]
    assert Fact('at', ('mk1', 'room2')) not in timeline.states[7]
    assert world.current_step == 0  # reset after


def test_profiles_forbid_the_step_before_a_demand_and_read_the_state():
    world = World.load('usar')
    profiles = actual_profiles(world, human_timeline(world, commander(world)), 0, 20)
    mk1 = next(p for p in profiles.profiles if p.resource == 'mk1' and
               p.kind is ProfileKind.USAGE)
    assert mk1.zero_conflict
    assert [t for t, v in enumerate(mk1.values) if v] == list(range(6, 13))
    room1 = next(p for p in profiles.profiles if p.fluent == Fact('at', ('mk1', 'room1')))
    assert [t for t, v in enumerate(room1.values) if v] == list(range(12, 20))


def test_a_failed_human_action_is_inconsistent():
    world = World.load('usar')
    actions = commander(world)
    world.reset()
    assert not human_timeline(world, actions[6:7]).consistent  # pick-up far from mk1
