"""The world's steps through WorldStep messages: a replica replays what the messages say."""

from cohab_core.world_step import ActionOutcome
from cohab_ros.convert.world import observation_msgs, step_from_msg, step_to_msg
from cohab_sim.world import World


def test_a_world_step_survives_the_message_round_trip(usar_scenario):
    world = World(usar_scenario)
    world.step({'robot': 'move robot room1 hall1', 'commander': 'pick_up_medkit commander mk1 '
                                                                'room2'})
    record = world.history[-1]
    msg = step_to_msg(record, ['robot'])
    assert [o.action.agent for o in msg.outcomes] == ['commander', 'robot']
    assert msg.outcomes[0].reason.startswith('unmet') and not msg.outcomes[0].succeeded
    assert msg.outcomes[1].action.step == 1 and list(msg.goals_reached) == ['robot']
    back, reached = step_from_msg(msg)
    assert back.outcomes == tuple(ActionOutcome(o.agent, o.action, o.args, o.succeeded, (),
                                                o.reason) for o in record.outcomes)
    assert back.holders == record.holders and back.conflicts == record.conflicts
    assert reached == ('robot',)
    replica = World(usar_scenario)
    replica.replay(back)
    assert replica.state == world.state


def test_the_observations_of_a_step_are_the_humans_successful_actions(usar_scenario):
    world = World(usar_scenario)
    record = world.step({'robot': 'move robot room1 hall1',
                         'commander': 'move commander room8 room5'})
    [obs] = observation_msgs(record, world.humans)
    assert (obs.agent, obs.action, list(obs.arguments), obs.step) == (
        'commander', 'move', ['commander', 'room8', 'room5'], 1)
    failed = world.step({'commander': 'pick_up_medkit commander mk1 room2'})
    assert observation_msgs(failed, world.humans) == []
