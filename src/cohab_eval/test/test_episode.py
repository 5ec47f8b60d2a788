"""The in-process closed loop on the lockstep clock: quality against the clairvoyant robot.

The episodes ``sim usar --clock lockstep`` runs, in-process (``cohab_eval.episode``): for each
behaviour the robot reaches its goal within the default 30 steps without an actual conflict
and at most 2 steps after the clairvoyant robot, which knew what the commander would do.
"""

from __future__ import annotations

import pytest
from cohab_core.names import load_agent_task
from cohab_core.scenario import load_scenario
from cohab_eval.episode import run_episode, scenario_episode
from cohab_planner.clairvoyant import clairvoyant
from cohab_sim.actual import actual_profiles, human_timeline
from cohab_sim.world import World

BEHAVIOURS = [('compromise', 'yes'), ('opportunism', 'yes'), ('negotiation', 'yes'),
              ('negotiation', 'no')]


@pytest.fixture(scope='module')
def usar():
    return load_scenario('usar')


@pytest.fixture(scope='module')
def episodes(usar):
    return {(b, a): run_episode(scenario_episode(usar, behaviour=b, accept=a))
            for b, a in BEHAVIOURS}


def timeline(result, robot='robot') -> str:
    return '\n'.join(f'{r.step:2d} ' + ' | '.join(o.label + ('' if o.succeeded else ' FAILED')
                                                  for o in r.outcomes) for r in result.records)


@pytest.mark.parametrize('behaviour, accept', BEHAVIOURS)
def test_robot_reaches_its_goal_near_the_clairvoyant_robot(episodes, behaviour, accept):
    result = episodes[behaviour, accept]
    shown = timeline(result)
    assert result.robot_goal_step is not None and result.robot_goal_step <= 30, shown
    assert result.conflicts == [], shown
    assert result.best is not None
    assert result.regret.steps is not None and result.regret.steps <= 2, shown


def test_negotiation_accepted_asks_once_and_is_answered(episodes):
    result = episodes['negotiation', 'yes']
    asked = [r for plans in result.plans.values() for p in plans for r in p.asked]
    assert [r.sentence for r in asked] == ['Can you please not use mk1 from step 7 to 9?']
    assert result.robot_goal_step == result.best.goal_step  # it uses the grant at once


def test_clairvoyant_robot_knows_the_commanders_plan(usar, episodes):
    """Compromise at T = 12: mk2 from room3 (the paper's listing); T = 20: wait for mk1."""
    world = World(usar)
    result = episodes['compromise', 'yes']
    done = [{o.agent: o.submitted if o.succeeded else None for o in r.outcomes
             if o.agent in world.humans} for r in result.records]
    profiles = actual_profiles(world, human_timeline(world, done), 0, 31)
    robot = load_agent_task(usar, usar.robot)
    short = clairvoyant(robot, usar.resources, 'robot', profiles, 12, max_horizon=30)
    long = clairvoyant(robot, usar.resources, 'robot', profiles, 20, max_horizon=30)
    assert (short.cost, short.goal_step) == (12, 12)
    assert (long.cost, long.goal_step) == (6, 18)
    assert 'mk2' in ' '.join(op.label for op in short.result.steps if op)
    assert 'mk1' in ' '.join(op.label for op in long.result.steps if op)


def test_clairvoyant_plan_meets_no_conflict_in_the_world(usar, episodes):
    world = World(usar)
    result = episodes['opportunism', 'yes']
    humans = [{o.agent: o.submitted for o in r.outcomes if o.agent in world.humans}
              for r in result.records]
    best = result.best.result.steps
    world.reset()
    for t in range(max(len(humans), result.best.goal_step)):
        actions = dict(humans[t]) if t < len(humans) else {}
        if t < len(best):
            actions['robot'] = best[t]
        record = world.step(actions)
        assert not record.conflicts and all(o.succeeded for o in record.outcomes), record
    assert world.reached('robot')
